"""Shared part of the atheris targets fuzz/fuzz_<name>.py.

Each target module defines check(data): it feeds the bytes to a reader. A finding is any
exception other than the documented ones (ValueError, which includes ModelFileError, OSError and
MeshsegError), or a native crash. The corpus replay test (tests/python/test_fuzz_corpus.py)
imports the same modules without atheris."""

import contextlib
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))

SCRATCH = os.path.join("/dev/shm" if os.access("/dev/shm", os.W_OK) else "/tmp",
                       f"meshseg_pyfuzz_{os.getpid()}")


def instrumented():
    """atheris coverage for the meshseg modules imported inside, when run as a fuzzer."""
    if os.path.basename(sys.argv[0]).startswith("fuzz_"):
        import atheris
        return atheris.instrument_imports(include=["meshseg"])
    return contextlib.nullcontext()


def scratch(name, data=None):
    """A file (or, with data=None, a fresh empty folder) in memory for one input."""
    os.makedirs(SCRATCH, exist_ok=True)
    path = os.path.join(SCRATCH, name)
    if data is None:
        import shutil
        shutil.rmtree(path, ignore_errors=True)
        os.makedirs(path)
    else:
        with open(path, "wb") as f:
            f.write(data)
    return path


def documented_errors():
    # Imported late: meshseg must first be imported inside instrumented() to get coverage.
    from meshseg.errors import MeshsegError
    return (ValueError, OSError, MeshsegError)


def run_one(check, data, documented=None):
    """check(data), the documented errors swallowed; anything else escapes."""
    try:
        check(data)
    except documented or documented_errors():
        pass


def main(check):
    import atheris
    documented = documented_errors()
    atheris.Setup(sys.argv, lambda data: run_one(check, data, documented))
    atheris.Fuzz()

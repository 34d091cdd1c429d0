"""Run pytest inside Blender: blender -b --factory-startup --python-exit-code 1 --python
tests/blender/run_in_blender.py -- [pytest args]. Exits Blender with pytest's status."""

import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "addon"))

import pytest  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [os.path.join(ROOT, "tests", "blender")]
os.chdir(ROOT)
# No cache dir: Blender's tests must not write into the checkout.
status = pytest.main(["-p", "no:cacheprovider", *args])
sys.exit(int(status))

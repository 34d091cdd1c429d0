"""Files whose header claims more than they can hold (issue 18): every reader refuses them with a
ValueError naming the count and the file size, before allocating, and the command line prints one
line and exits 1, also when memory does run out."""

import json
import os
import struct
import subprocess
import sys

import pytest

import meshseg
import meshseg.__main__ as cli
from meshseg.animation_io import read_frames, read_mdd, read_pc2
from meshseg.learning import read_labels
from meshseg.model import ModelFileError, load_model

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ENV = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "addon"))


def binary_ply(num_vertices, endian):
    header = (f"ply\nformat binary_{endian}_endian 1.0\nelement vertex {num_vertices}\n"
              "property float x\nproperty float y\nproperty float z\nelement face 1\n"
              "property list uchar int vertex_indices\nend_header\n").encode()
    return header + bytes(3 * 12 + 1 + 12)


def test_off_claiming_a_trillion_vertices_names_the_count_and_the_file_size(tmp_path):
    path = tmp_path / "bad.off"
    path.write_text("OFF\n999999999999 1 0\n0 0 0\n")
    with pytest.raises(ValueError, match=rf"999999999999 vertices.* {path.stat().st_size} bytes"):
        meshseg.load_mesh(path)


@pytest.mark.parametrize("endian", ["little", "big"])
def test_binary_ply_claiming_four_billion_vertices_is_refused(tmp_path, endian):
    path = tmp_path / "bad.ply"
    path.write_bytes(binary_ply(4000000000, endian))
    with pytest.raises(ValueError, match=rf"4000000000 vertex elements, more than the limit of "
                                         rf"2147483647 \(the file has {path.stat().st_size} bytes\)"):
        meshseg.load_mesh(path)
    path.write_bytes(binary_ply(100000000, endian))
    with pytest.raises(ValueError, match=rf"100000000 vertex elements, more than a file of "
                                         rf"{path.stat().st_size} bytes can hold"):
        meshseg.load_mesh(path)


def test_pc2_with_absurd_frame_and_point_counts(tmp_path):
    path = tmp_path / "bad.pc2"
    header = struct.pack("<12siiffi", b"POINTCACHE2\0", 1, 2**31 - 1, 0.0, 1.0, 2**31 - 1)
    path.write_bytes(header + bytes(12))
    with pytest.raises(ValueError, match=rf"{2**31 - 1} samples of {2**31 - 1} points .* the file "
                                         rf"has {path.stat().st_size} bytes"):
        read_pc2(path)
    with pytest.raises(ValueError, match="2147483647 points"):
        read_frames(path, num_vertices=3)


def test_mdd_with_absurd_frame_and_point_counts(tmp_path):
    path = tmp_path / "bad.mdd"
    path.write_bytes(struct.pack(">ii", 2**31 - 1, 1000000000) + bytes(16))
    with pytest.raises(ValueError, match=rf"{2**31 - 1} frames of 1000000000 points .* the file "
                                         rf"has {path.stat().st_size} bytes"):
        read_mdd(path)


def test_a_frame_folder_with_an_absurd_frame_is_refused(tmp_path):
    folder = tmp_path / "frames"
    folder.mkdir()
    (folder / "frame1.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    (folder / "frame2.off").write_text("OFF\n999999999999 1 0\n0 0 0\n")
    with pytest.raises(ValueError, match=r"frame2.off: the header claims 999999999999 vertices"):
        read_frames(folder)


def test_label_files_with_out_of_range_labels_are_refused(tmp_path):
    path = tmp_path / "bad.seg"
    path.write_text("0\n99999999999999999999\n")
    with pytest.raises(ValueError, match="line 2 is not an integer label"):
        read_labels(path)


def test_model_files_too_large_or_nested_too_deeply_are_refused(tmp_path, monkeypatch):
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100000 + "]" * 100000)
    with pytest.raises(ModelFileError, match="nested too deeply"):
        load_model(deep)
    big = tmp_path / "big.json"
    big.write_text(json.dumps({"format": "meshseg-boundary-model", "pad": "x" * 2000}))
    monkeypatch.setattr("meshseg.model.MAX_MODEL_FILE_BYTES", 1000)
    with pytest.raises(ModelFileError, match=rf"model file of {big.stat().st_size} bytes, more "
                                             rf"than the limit of 1000 bytes"):
        load_model(big)


def test_segment_command_on_an_absurd_header_prints_one_line_and_exits_1(tmp_path):
    bad = tmp_path / "bad.off"
    bad.write_text("OFF\n999999999999 1 0\n0 0 0\n")
    run = subprocess.run([sys.executable, "-m", "meshseg", "segment", str(bad), "-o",
                          str(tmp_path / "x.seg")], env=ENV, capture_output=True, text=True)
    assert run.returncode == 1
    lines = run.stderr.splitlines()
    assert len(lines) == 1, run.stderr
    assert lines[0].startswith("meshseg segment: error: ") and "999999999999 vertices" in lines[0]
    assert not (tmp_path / "x.seg").exists()


@pytest.mark.parametrize("error", [MemoryError("std::bad_alloc"), MemoryError(),
                                   ValueError("two\nlines")])
def test_command_line_turns_any_error_into_one_line_and_exit_1(monkeypatch, capsys, error):
    def fail(args):
        raise error
    monkeypatch.setattr(cli, "_cmd_segment", fail)
    assert cli.main(["segment", "any.off", "-o", "x.seg"]) == 1
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("meshseg segment: error: ")
    if isinstance(error, MemoryError):
        assert "out of memory" in err


"""Batch work over a folder (meshseg.batch): a process pool, and a Dask cluster on loopback,
give the same files as one process."""

import os
import shutil

import numpy as np
import pytest

from meshseg import batch
from meshseg.__main__ import main
from shapes import grid_box, icosphere, waisted_tube

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def write_off(path, V, F):
    with open(path, "w") as out:
        out.write(f"OFF\n{len(V)} {len(F)} 0\n")
        np.savetxt(out, V, fmt="%.17g")
        np.savetxt(out, np.column_stack([np.full(len(F), 3), F]), fmt="%d")


@pytest.fixture(scope="module")
def mesh_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("meshes")
    V, F, _ = waisted_tube()
    write_off(folder / "tube.off", V, F)
    write_off(folder / "sphere.off", *icosphere(subdivisions=3))
    write_off(folder / "box.off", *grid_box(n=6))
    (folder / "notes.txt").write_text("not a mesh\n")
    return folder


def seg_files(folder):
    return {n: (folder / n).read_text() for n in sorted(os.listdir(folder)) if n.endswith(".seg")}


@pytest.fixture(scope="module")
def serial_result(mesh_folder, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    calls = [(str(p), str(out), None, {}) for p in batch.mesh_files(str(mesh_folder))]
    rows = batch.run_jobs(batch.segment_job, calls, jobs=1)
    return out, rows


def test_mesh_files_lists_meshes_in_natural_order(mesh_folder):
    names = [os.path.basename(p) for p in batch.mesh_files(str(mesh_folder))]
    assert names == ["box.off", "sphere.off", "tube.off"]


def test_empty_folder_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match="no .obj/.off/.ply"):
        batch.mesh_files(str(tmp_path))
    with pytest.raises(ValueError, match="no animated mesh"):
        batch.sequences(str(tmp_path))
    with pytest.raises(ValueError, match="not a directory"):
        batch.mesh_files(str(tmp_path / "missing"))


def test_sequences_pair_meshes_with_caches(tmp_path):
    (tmp_path / "a.obj").write_text("")
    (tmp_path / "a.pc2").write_text("")
    (tmp_path / "lonely.obj").write_text("")
    sub = tmp_path / "walk"
    sub.mkdir()
    (sub / "walk.off").write_text("")
    (sub / "walk.mdd").write_text("")
    found = [(os.path.basename(m), os.path.basename(c)) for m, c in batch.sequences(str(tmp_path))]
    assert found == [("a.obj", "a.pc2"), ("walk.off", "walk.mdd")]


def test_process_pool_gives_the_serial_files(mesh_folder, serial_result, tmp_path):
    serial_out, serial_rows = serial_result
    assert [os.path.basename(r["input"]) for r in serial_rows] == ["box.off", "sphere.off",
                                                                   "tube.off"]
    assert main(["batch", "segment", str(mesh_folder), "-o", str(tmp_path), "--jobs", "2",
                 "--quiet"]) == 0
    expected = seg_files(serial_out)
    assert len(expected) == 3
    assert seg_files(tmp_path) == expected
    tube = np.loadtxt(tmp_path / "tube.seg")
    assert len(np.unique(tube)) == 2  # the tube is cut at its waist, as by `segment`


def test_a_failing_job_raises_in_the_caller(tmp_path):
    bad = tmp_path / "bad.off"
    bad.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    with pytest.raises(ValueError, match="out of range"):
        batch.run_jobs(batch.segment_job, [(str(bad), str(tmp_path), None, {})], jobs=2)
    assert main(["batch", "segment", str(tmp_path), "-o", str(tmp_path / "out"), "--quiet"]) == 1


def test_dask_cluster_on_loopback_gives_the_serial_files(mesh_folder, serial_result, tmp_path,
                                                          monkeypatch):
    distributed = pytest.importorskip("distributed", reason="Dask distributed is not installed "
                                      "(Debian: python3-distributed)")
    serial_out, _ = serial_result
    # The workers are separate processes: they import meshseg from this worktree.
    monkeypatch.setenv("PYTHONPATH", os.path.join(ROOT, "addon"))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None,
                                  silence_logs=40) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://127.0.0.1:")
        calls = [(p, str(tmp_path), None, {}) for p in batch.mesh_files(str(mesh_folder))]
        rows = batch.run_jobs(batch.segment_job, calls, scheduler=address)
        with distributed.Client(address) as client:
            workers = client.scheduler_info()["workers"]
            assert len(workers) == 2
    assert [os.path.basename(r["output"]) for r in rows] == ["box.seg", "sphere.seg", "tube.seg"]
    assert seg_files(tmp_path) == seg_files(serial_out)

"""Segmentation through the Python package and the command line (thesis 4.3.2, SPEC 4, 5)."""

import os
import subprocess
import sys

import numpy as np
import pytest

import meshseg
from meshseg import _native
from meshseg.segmentation import (Segmenter, level_thresholds, segment, segmentation_option_defaults,
                                  segmentation_option_help, write_colored_ply, write_seg)
from shapes import waisted_tube

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ENV = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "addon"))


@pytest.fixture(scope="module")
def tube():
    V, F, waist = waisted_tube()
    return V, F, waist, Segmenter(V, F)


def test_waisted_tube_splits_at_the_waist(tube):
    V, F, waist, segmenter = tube
    result = segmenter.segment()
    assert result.num_segments == 2
    assert len(result.boundary_loops) == 1
    loop_z = V[result.boundary_loops[0], 2]
    assert np.all(np.abs(loop_z) < 0.25)
    centres = V[F].mean(axis=1)[:, 2]
    labels = result.face_labels
    agree = np.mean((centres > 0) == (labels == labels[np.argmax(centres)]))
    assert agree > 0.95
    assert set(result.seconds) >= {"features", "boundary_function", "regions", "snake", "labels"}


def test_threshold_reuses_features_and_controls_segments(tube):
    V, F, waist, segmenter = tube
    H_before = segmenter.H
    none = segmenter.segment(threshold=1.5)
    assert none.num_segments == 1 and not none.boundary_loops
    assert segmenter.H is H_before
    more = segmenter.segment(threshold=-0.2)
    assert more.num_segments >= 2


def best_single_level(segmenter, **options):
    """The segmentation of most boundary evidence (the lowest level on a tie) among the levels
    segment() tries, each segmented alone: what segment() keeps before adding loops."""
    levels = [segmenter.segment(threshold=t, levels=1, **options) for t in level_thresholds(**options)]
    return max(levels, key=lambda r: r.boundary_evidence)


def test_level_selection_keeps_the_level_of_most_boundary_evidence(tube):
    V, F, waist, segmenter = tube
    tried = level_thresholds()
    assert len(tried) == segmentation_option_defaults()["levels"]
    assert tried[0] == pytest.approx(-0.1) and tried[1] - tried[0] == pytest.approx(0.05)
    assert level_thresholds(threshold=0.3, levels=1) == [0.3]
    assert level_thresholds(thesis_pipeline=True) == [0.0]
    chosen = best_single_level(segmenter)
    # With added loops the kept level is the same and its loops are all still there.
    default = segmenter.segment()
    assert default.threshold == pytest.approx(chosen.threshold)
    kept = {tuple(l) for l in chosen.boundary_loops}
    assert kept <= {tuple(l) for l in default.boundary_loops}
    assert len(default.boundary_loops) == len(kept) + default.added_loops
    with pytest.raises(ValueError, match="levels"):
        segmenter.segment(levels=0)


def test_user_edges_paintbrush(tube):
    V, F, waist, segmenter = tube
    ring = np.isclose(V[:, 2], V[:, 2][np.argmin(np.abs(V[:, 2] - 1.2))]) & (np.hypot(V[:, 0], V[:, 1]) > 0.1)
    ids = np.flatnonzero(ring)
    ids = ids[np.argsort(np.arctan2(V[ids, 1], V[ids, 0]))]
    pairs = np.column_stack([ids, np.roll(ids, -1)])
    result = segmenter.segment(user_edges=[pairs])
    assert result.num_segments == 3
    with pytest.raises(ValueError, match="is not an edge of the mesh"):
        segmenter.segment(user_edges=[[(0, len(V) - 1)]])


def test_options_and_bad_input(tube):
    V, F, waist, segmenter = tube
    defaults = segmentation_option_defaults()
    assert defaults["threshold"] == 0.0 and defaults["snake_alpha"] == 0.2 and defaults["snake_beta"] == 0.8
    assert defaults["levels"] == 10 and defaults["use_snake"] and not defaults["thesis_pipeline"]
    help_of = segmentation_option_help()
    assert set(help_of) == set(defaults)
    for name, text in help_of.items():  # one line each, with its default
        assert "\n" not in text and "default" in text, name
    with pytest.raises(ValueError, match="unknown segmentation option 'treshold'"):
        segmenter.segment(treshold=0.1)
    with pytest.raises(ValueError, match="wrong type"):
        segmenter.segment(threshold="low")
    with pytest.raises(ValueError, match="one value per edge"):
        Segmenter(V, F, H=np.zeros(5))
    H = segmenter.H.copy()
    H[3] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        segment(V, F, H=H)


def test_thesis_pipeline_is_one_level_without_the_added_steps(tube):
    V, F, waist, segmenter = tube
    thesis = segmenter.segment(thesis_pipeline=True)
    assert thesis.threshold == 0.0 and thesis.added_loops == 0
    assert thesis.num_segments >= 2
    assert thesis.num_segments == len(np.unique(thesis.face_labels))
    shifted = segmenter.segment(thesis_pipeline=True, threshold=0.2)
    assert shifted.threshold == 0.2


def test_seg_and_ply_outputs(tube, tmp_path):
    V, F, waist, segmenter = tube
    result = segmenter.segment()
    write_seg(tmp_path / "t.seg", result.face_labels)
    np.testing.assert_array_equal(np.loadtxt(tmp_path / "t.seg", dtype=int), result.face_labels)
    write_colored_ply(tmp_path / "t.ply", V, F, result.face_labels)
    back = meshseg.load_mesh(tmp_path / "t.ply")
    np.testing.assert_array_equal(back.F, F)
    np.testing.assert_allclose(back.V, V, atol=1e-8)


def test_metrics_of_identical_and_degenerate_segmentations(tube):
    V, F, waist, segmenter = tube
    labels = segmenter.segment().face_labels
    same = _native.evaluate_segmentation(V, F, labels, [labels])
    assert same["rand_index_error"] == 0.0 and same["gce"] == 0.0 and same["cut_discrepancy"] == 0.0
    one = np.zeros(len(F), dtype=np.int32)
    degenerate = _native.evaluate_segmentation(V, F, one, [labels])
    # Two halves of about equal area: about half the face pairs are split by the human.
    assert 0.4 < degenerate["rand_index_error"] < 0.6
    assert degenerate["gce"] == 0.0 and degenerate["lce"] == 0.0  # one segment refines nothing
    assert degenerate["cut_discrepancy_infinite_pairs"] == 1


def test_segment_command_line(tmp_path):
    out = tmp_path / "arm.seg"
    run = subprocess.run([sys.executable, "-m", "meshseg", "segment", os.path.join(ROOT, "blend_samples", "arm.off"),
                          "-o", str(out), "--ply", str(tmp_path / "arm.ply")], env=ENV, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "segments" in run.stdout
    labels = np.loadtxt(out, dtype=int)
    assert len(labels) == 11520 and labels.max() >= 1
    fixed = subprocess.run([sys.executable, "-m", "meshseg", "segment", os.path.join(ROOT, "blend_samples", "arm.off"),
                            "-o", str(out), "--threshold", "0.15"], env=ENV, capture_output=True, text=True)
    assert fixed.returncode == 0, fixed.stderr
    assert "at threshold 0.15 " in fixed.stdout  # a given threshold is used as it is


def test_evaluate_command_line(shared_data, tmp_path):
    run = subprocess.run([sys.executable, "-m", "meshseg", "evaluate", "--data",
                          os.path.join(shared_data, "princeton-seg"), "--ids", "1,21", "--jobs", "2",
                          "--quiet", "--out", str(tmp_path / "pred")], env=ENV, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "pred" / "1.seg").exists() and (tmp_path / "pred" / "21.seg").exists()
    lines = run.stdout.splitlines()
    assert lines[0].split()[:4] == ["category", "n", "1-RI", "CD"]
    assert any(line.startswith("Human") for line in lines) and any(line.startswith("Cup") for line in lines)
    overall = next(line for line in lines if line.startswith("all "))
    ri_error = float(overall.split()[2])
    assert 0.0 < ri_error < 0.5


def princeton_segmenter(shared_data, model_id):
    """The shipped model's Segmenter on a Princeton model of ../shared, and a function giving a
    result's 1 - Rand Index against that model's humans."""
    from meshseg.learning import princeton_models, read_labels
    [model] = princeton_models(os.path.join(shared_data, "princeton-seg"), ids=[model_id])
    mesh = meshseg.load_mesh(model.mesh_path)
    truths = [read_labels(path, mesh.num_faces) for path in model.seg_paths]

    def error(result):
        scores = dict(_native.evaluate_segmentation(mesh.V, mesh.F, result.face_labels, truths))
        return scores["rand_index_error"]
    return Segmenter(mesh.V, mesh.F), error


def test_added_loops_join_what_the_kept_level_misses_on_a_plier(shared_data):
    # Princeton plier 202 with the shipped model: the kept level (0.15) misses loops that other
    # levels close (1 - RI 15.7% without the added loops, 4.9% with them).
    segmenter, error = princeton_segmenter(shared_data, 202)
    single = best_single_level(segmenter)
    default = segmenter.segment()
    assert default.added_loops >= 1
    assert error(default) < 0.08
    assert error(default) < error(single) - 0.08


def test_the_convex_rim_of_a_cup_is_no_boundary(shared_data):
    # Princeton cup 25 with the shipped model: a loop closes along the cup's convex rim and cuts
    # the inside from the outside, which no human does (1 - RI 48% with it). The minima rule
    # drops it (unless keep_convex_loops), leaving the one segment most humans draw (16.6%).
    segmenter, error = princeton_segmenter(shared_data, 25)
    with_rim = segmenter.segment(keep_convex_loops=True)
    assert len(with_rim.boundary_loops) == 1 and error(with_rim) > 0.4
    default = segmenter.segment()
    assert default.boundary_loops == [] and error(default) < 0.2

"""bench/run_learning_cv.py's per-category segment counts (issue 16 item 2's criterion)."""
import os
import sys

import pytest

from conftest import ROOT

sys.path.insert(0, os.path.join(ROOT, "bench"))
import run_learning_cv as cv  # noqa: E402


def row(model_id, category, segments, humans):
    """A score row as segment_and_score returns it: id, category, 1 - RI, segments, seconds,
    the humans' segment counts."""
    return (model_id, category, 0.1, segments, 0.0, humans)


def test_counts_average_a_model_over_seeds_before_its_category():
    # model 1 is in two seed rows (4 and 8 segments: 6 once), model 2 in one; humans 5 and 6
    rows = [row(1, "Fish", 4, [4, 6]), row(1, "Fish", 8, [4, 6]), row(2, "Fish", 9, [6])]
    ours, humans, ratio = cv.category_counts(rows)["Fish"]
    assert ours == pytest.approx(7.5)  # (6 + 9) / 2, not (4 + 8 + 9) / 3
    assert humans == pytest.approx(5.5)
    assert ratio == pytest.approx(7.5 / 5.5)


def test_outside_is_the_ratios_beyond_the_bound_on_either_side():
    bound = cv.COUNT_BOUND
    counts = {"Low": (1.0, 1.0 * bound + 0.01, 0), "High": (1.0 * bound + 0.01, 1.0, 0),
              "In": (1.0, 1.0, 0), "Edge": (bound, 1.0, 0)}
    counts = {c: (o, h, o / h) for c, (o, h, _) in counts.items()}
    assert cv.outside(counts) == ["High", "Low"]


def test_count_table_marks_the_outside_cells_and_counts_them(capsys):
    chosen = [row(1, "Cup", 3, [2]), row(2, "Fish", 6, [7])]
    untouched = [row(9, "Cup", 2, [2, 2]), row(10, "Fish", 3, [7])]
    cv.count_table([("chosen-on", chosen), ("untouched", untouched),
                    ("all 4", chosen + untouched)])
    lines = capsys.readouterr().out.splitlines()
    cup = next(l for l in lines if l.strip().startswith("Cup"))
    fish = next(l for l in lines if l.strip().startswith("Fish"))
    assert "3.0/2.0 = 1.50*" in cup and "2.0/2.0 = 1.00 " in cup + " "
    assert "2.5/2.0 = 1.25" in cup and "1.25*" not in cup
    assert "6.0/7.0 = 0.86" in fish and "3.0/7.0 = 0.43*" in fish
    assert "4.5/7.0 = 0.64*" in fish
    assert lines[-1].split()[1:] == ["1", "1", "1"]

"""Inputs found while fuzzing (issue 18; fuzz/, scripts/fuzz.sh), each the smallest that showed
the bug, with the behaviour the fix gives."""

import json
import os

import numpy as np
import pytest

from meshseg.model import ModelFileError, load_model

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SMALL_MODEL = os.path.join(ROOT, "fuzz", "corpus", "model", "small.json")


def model_with(tmp_path, key, value):
    with open(SMALL_MODEL) as f:
        model = json.load(f)
    for stump in model["stumps"]:
        stump[key] = value
    path = tmp_path / "model.json"
    path.write_text(json.dumps(model))
    return path


def test_the_unchanged_small_model_loads_and_evaluates(tmp_path):
    model = load_model(SMALL_MODEL)
    H = model.evaluate(np.zeros((2, len(model.feature_names))))
    assert H.shape == (2,)


# A list as a stump's threshold or alpha was accepted (numpy made a 2-D array of it) and
# evaluate then failed with a TypeError: a traceback instead of ModelFileError.
@pytest.mark.parametrize("key, value", [("threshold", [0.5, 0.7]), ("alpha", [1.0, 2.0]),
                                        ("threshold", [[0.5]]), ("threshold", "0.5"),
                                        ("alpha", True)])
def test_a_stump_value_that_is_not_a_json_number_is_refused(tmp_path, key, value):
    with pytest.raises(ModelFileError, match="malformed stump"):
        load_model(model_with(tmp_path, key, value))

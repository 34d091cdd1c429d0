"""The boundary-edge function H as a file (SPEC 3): versioned JSON with the feature names and
order, the stumps, T and how it was trained."""

import json
import os
from dataclasses import dataclass, field

import numpy as np

from . import _native
from .features import edge_feature_names, feature_option_defaults

FORMAT = "meshseg-boundary-model"
VERSION = 1
DEFAULT_MODEL_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "models",
                                  "default_boundary_model.json")
# Larger model files are refused before reading: the shipped one (300 stumps) is about 40 kB.
MAX_MODEL_FILE_BYTES = 64 * 1024 * 1024


class ModelFileError(ValueError):
    """A model file that cannot be used: the message says why."""


@dataclass
class BoundaryModel:
    """Discrete AdaBoost over decision stumps. Stump t votes +polarity[t] when
    x[feature[t]] > threshold[t], else -polarity[t]; H = sum alpha h / sum alpha in [-1, 1]."""

    feature: np.ndarray
    threshold: np.ndarray
    polarity: np.ndarray
    alpha: np.ndarray
    feature_names: list
    training: dict = field(default_factory=dict)

    @property
    def rounds(self):
        return len(self.feature)

    @property
    def feature_options(self):
        """The feature parameters the model was trained with (training.feature_options; the
        defaults for a model that does not record them)."""
        return dict(feature_option_defaults(), **self.training.get("feature_options", {}))

    def evaluate(self, X):
        """H for every row of X (#E by 33), in [-1, 1], positive = boundary."""
        return _native.evaluate_boundary_function(
            self.feature, self.threshold, self.polarity, self.alpha, len(self.feature_names),
            np.ascontiguousarray(X, dtype=np.float64))

    def truncated(self, rounds):
        """The model of the first `rounds` stumps (AdaBoost is greedy: what T = rounds gives)."""
        if not 1 <= rounds <= self.rounds:
            raise ValueError(f"rounds must be in [1, {self.rounds}], got {rounds}")
        return BoundaryModel(self.feature[:rounds], self.threshold[:rounds],
                             self.polarity[:rounds], self.alpha[:rounds],
                             list(self.feature_names), dict(self.training, rounds=rounds))

    def to_json(self):
        return {
            "format": FORMAT,
            "version": VERSION,
            "feature_names": list(self.feature_names),
            "rounds": self.rounds,
            "stumps": [
                {"feature": int(f), "feature_name": self.feature_names[int(f)],
                 "threshold": float(t), "polarity": int(p), "alpha": float(a)}
                for f, t, p, a in zip(self.feature, self.threshold, self.polarity, self.alpha)
            ],
            "training": self.training,
        }


def save_model(model, path):
    """Write the model as JSON (floats with full precision, so a reload gives identical H)."""
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    tmp = f"{path}.tmp"
    with open(tmp, "w") as out:
        json.dump(model.to_json(), out, indent=1)
        out.write("\n")
    os.replace(tmp, path)


def load_model(path=None, feature_options=None):
    """Read a model file (the shipped default when path is None).

    feature_options: the feature parameters the caller computes features with (default:
    feature_option_defaults(), what every meshseg pipeline uses); a model trained with others,
    or on features of another FEATURE_VERSION, is refused, since its H would be meaningless.
    Raises ModelFileError (a ValueError) for a file that is missing, larger than
    MAX_MODEL_FILE_BYTES, not JSON, not a meshseg model, of another version, of another
    feature set or feature parameters, or with malformed stumps."""
    path = DEFAULT_MODEL_PATH if path is None else os.fspath(path)
    try:
        size = os.path.getsize(path)
        if size > MAX_MODEL_FILE_BYTES:
            raise ModelFileError(f"{path}: model file of {size} bytes, more than the limit of "
                                 f"{MAX_MODEL_FILE_BYTES} bytes (not a meshseg model)")
        with open(path) as f:
            data = json.load(f)
    except FileNotFoundError:
        raise ModelFileError(f"{path}: no such model file") from None
    except IsADirectoryError:
        raise ModelFileError(f"{path}: is a directory, not a model file") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ModelFileError(f"{path}: corrupt model file (not valid JSON: {e})") from None
    except RecursionError:
        raise ModelFileError(f"{path}: corrupt model file (JSON nested too deeply)") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ModelFileError(f"{path}: not a meshseg boundary model (no \"format\": \"{FORMAT}\")")
    if data.get("version") != VERSION:
        raise ModelFileError(f"{path}: model file version {data.get('version')!r}; this meshseg "
                             f"reads version {VERSION} (retrain with `python3 -m meshseg train`)")
    names = data.get("feature_names")
    expected = edge_feature_names()
    if names != expected:
        if not isinstance(names, list):
            detail = "it lists no feature names"
        elif len(names) != len(expected):
            detail = f"it has {len(names)} features, this meshseg computes {len(expected)}"
        else:
            i = next(i for i, (a, b) in enumerate(zip(names, expected)) if a != b)
            detail = f"feature {i} is {names[i]!r} there and {expected[i]!r} here"
        raise ModelFileError(f"{path}: model was trained on another feature set ({detail})")
    stumps = data.get("stumps")
    if not isinstance(stumps, list) or not stumps:
        raise ModelFileError(f"{path}: model has no stumps")
    try:
        feature = _int32_array([s["feature"] for s in stumps])
        threshold = _float_array([s["threshold"] for s in stumps])
        polarity = _int32_array([s["polarity"] for s in stumps])
        alpha = _float_array([s["alpha"] for s in stumps])
    except (KeyError, TypeError, ValueError, OverflowError) as e:
        raise ModelFileError(f"{path}: malformed stump ({e!r})") from None
    if data.get("rounds") != len(stumps):
        raise ModelFileError(f"{path}: says {data.get('rounds')} rounds but holds {len(stumps)} stumps")
    if np.any((feature < 0) | (feature >= len(expected))) or np.any(np.abs(polarity) != 1) \
            or not np.all(np.isfinite(threshold)) or not np.all(np.isfinite(alpha)) or np.any(alpha <= 0):
        raise ModelFileError(f"{path}: malformed stump (feature index, polarity, threshold or alpha out of range)")
    training = data.get("training", {})
    if not isinstance(training, dict):
        raise ModelFileError(f"{path}: \"training\" must be an object")
    _check_features(path, training, feature_options)
    return BoundaryModel(feature, threshold, polarity, alpha, names, training)


def _int32_array(values):
    """The JSON integers as int32; a float, a bool or an integer beyond int32 is a ValueError
    (numpy would truncate or wrap it into a valid-looking index)."""
    if not all(type(v) is int and -2**31 <= v < 2**31 for v in values):
        raise ValueError("a feature index or polarity is not a 32-bit integer")
    return np.array(values, dtype=np.int32)


def _float_array(values):
    """The JSON numbers as float64; a list, a string or a bool is a ValueError (numpy would read
    [0.5, 0.7] as a row, which then fails in evaluate, and "0.5" or true as numbers)."""
    if not all(type(v) in (int, float) for v in values):
        raise ValueError("a threshold or alpha is not a JSON number")
    return np.array(values, dtype=np.float64)


def _check_features(path, training, feature_options):
    """Refuse a model whose recorded feature version or parameters differ from the caller's."""
    version = training.get("feature_version", _native.FEATURE_VERSION)
    if version != _native.FEATURE_VERSION:
        raise ModelFileError(f"{path}: model was trained on features of version {version!r}, this "
                             f"meshseg computes version {_native.FEATURE_VERSION} (retrain with "
                             f"`python3 -m meshseg train`)")
    recorded = training.get("feature_options", {})
    if not isinstance(recorded, dict):
        raise ModelFileError(f"{path}: \"feature_options\" must be an object")
    defaults = feature_option_defaults()
    unknown = sorted(set(recorded) - set(defaults))
    if unknown:
        raise ModelFileError(f"{path}: unknown feature option(s) {', '.join(unknown)} (known: "
                             f"{', '.join(defaults)})")
    trained = dict(defaults, **recorded)
    wanted = dict(defaults, **(feature_options or {}))
    differ = [f"{k} {trained[k]!r} there, {wanted[k]!r} here" for k in defaults
              if trained[k] != wanted.get(k)]
    if differ:
        raise ModelFileError(f"{path}: model was trained with other feature parameters ("
                             f"{'; '.join(differ)})")

"""The 33 geometric edge features of thesis section 4.3.1 (SPEC section 2)."""

from dataclasses import dataclass, field

import numpy as np

from . import _native
from ._arrays import as_faces, as_vertices
from .errors import Cancelled


def criterion_names():
    """Names of the 8 per-vertex criteria, in column order."""
    return list(_native.criterion_names())


def edge_feature_names():
    """Names of the 33 edge features, in column order."""
    return list(_native.edge_feature_names())


def feature_option_defaults():
    """The features' parameters (curvature smoothing, global-curvature radius, SDF rays), read
    from the C++ FeatureOptions struct: the paper's values. They are a model parameter, not a
    user setting: a model file records those it was trained with and is only applied to
    features computed with them (model.load_model), so change them only to train a new model."""
    return dict(_native.feature_option_defaults())


def feature_option_help():
    """One line of help per feature parameter, with its default and unit."""
    return dict(_native.feature_option_help())


@dataclass
class EdgeFeatureResult:
    """edges: #E by 2 int32 (a < b); features: #E by 33; names: the 33 column names;
    vertex_criteria: #V by 8; criterion_names: its 8 column names; seconds: time per stage."""

    edges: np.ndarray
    features: np.ndarray
    names: list
    vertex_criteria: np.ndarray
    criterion_names: list
    seconds: dict = field(default_factory=dict)

    def __iter__(self):
        # Lets callers write `E, X, names, C = edge_features(V, F)`.
        return iter((self.edges, self.features, self.names, self.vertex_criteria))


def edge_features(V, F, progress=None, **options):
    """Per-edge features of the triangle mesh (V #V by 3, F #F by 3).

    Options: the features' parameters (feature_option_defaults(), feature_option_help()); a
    model only fits features computed with the parameters it was trained with.
    The computation runs in C++ on all cores with the GIL released. progress: a
    segmentation.Progress to watch or cancel it from another thread (raises errors.Cancelled).
    """
    try:
        E, X, C, seconds = _native.edge_features(as_vertices(V), as_faces(F), dict(options),
                                                 progress)
    except _native.Cancelled:
        raise Cancelled("edge_features cancelled") from None
    return EdgeFeatureResult(
        edges=E,
        features=X,
        names=edge_feature_names(),
        vertex_criteria=C,
        criterion_names=criterion_names(),
        seconds=dict(seconds),
    )


def boundary_function(V, F, model, progress=None, **options):
    """(edges #E by 2, H #E, seconds per stage): model.evaluate(edge_features(V, F).features),
    the same values, computed block by block in C++ so that the #E by 33 feature matrix (1.3 GB
    at 1.6M vertices) is never held. model: a model.BoundaryModel; options and progress as
    edge_features()."""
    try:
        E, H, _, seconds = _native.boundary_function(
            as_vertices(V), as_faces(F), model.feature, model.threshold, model.polarity,
            model.alpha, len(model.feature_names), dict(options), progress)
    except _native.Cancelled:
        raise Cancelled("edge_features cancelled") from None
    return E, H, dict(seconds)

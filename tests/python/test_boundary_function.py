"""boundary_function: H from features assembled block by block equals model.evaluate(features)."""

import numpy as np
import pytest

from meshseg.features import boundary_function, edge_features
from meshseg.model import BoundaryModel, load_model
from meshseg.segmentation import Segmenter
from shapes import grid_box, waisted_tube


@pytest.mark.parametrize("options", [{}, {"edge_radius": 0.05}])
def test_the_same_values_as_features_then_evaluate(options):
    # 18,816 edges: five blocks of 4096, the last one partial.
    V, F, _ = waisted_tube(segments=64, stations=98)
    model = load_model(None)
    features = edge_features(V, F, **options)
    E, H, seconds = boundary_function(V, F, model, **options)
    assert (E == features.edges).all()
    assert H.tobytes() == model.evaluate(features.features).tobytes()
    assert list(seconds) == ["curvature", "global_curvature", "shape_diameter", "edge_assembly"]


def test_segmenter_uses_it():
    V, F = grid_box(n=6)
    model = load_model(None)
    expected = model.evaluate(edge_features(V, F).features)
    assert Segmenter(V, F, model=model).H.tobytes() == expected.tobytes()


def test_a_model_of_other_features_is_refused():
    V, F = grid_box(n=4)
    model = load_model(None)
    other = BoundaryModel(model.feature % 10, model.threshold, model.polarity, model.alpha,
                          list(model.feature_names)[:10], dict(model.training))
    with pytest.raises(ValueError, match="33 feature columns but the model expects 10"):
        boundary_function(V, F, other)

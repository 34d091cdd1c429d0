"""atheris target: load_model (model JSON), then the model evaluated on a few feature rows."""
import numpy as np

import pyfuzz

with pyfuzz.instrumented():
    from meshseg.model import load_model


def check(data):
    model = load_model(pyfuzz.scratch("model.json", data))
    X = np.linspace(-1.0, 1.0, 3 * len(model.feature_names)).reshape(3, -1)
    H = model.evaluate(X)
    assert H.shape == (3,) and np.isfinite(H).all()


if __name__ == "__main__":
    pyfuzz.main(check)

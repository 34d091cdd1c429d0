"""atheris target: read_labels on a vertex label file, then the edge boundary probability of a
tetrahedron from it."""
import numpy as np

import pyfuzz

with pyfuzz.instrumented():
    from meshseg.learning import edge_boundary_probability, read_labels

V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64)
F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.int32)


def check(data):
    labels = read_labels(pyfuzz.scratch("labels.txt", data))
    assert labels.ndim == 1
    p = edge_boundary_probability(V, F, vertex_labelings=[labels])
    assert len(labels) == len(V)  # any other count must have been refused
    assert p.shape == (6,) and ((p >= 0) & (p <= 1)).all()


if __name__ == "__main__":
    pyfuzz.main(check)

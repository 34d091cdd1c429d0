"""The OFF reader's fast number path reads what a stream reads: values and errors."""

import numpy as np
import pytest

import meshseg

TETRA_FACES = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"


def write(tmp_path, vertex_lines, faces=TETRA_FACES):
    path = tmp_path / "t.off"
    path.write_text("OFF\n4 4 0\n" + "\n".join(vertex_lines) + "\n" + faces)
    return path


def test_numbers_the_fast_path_hands_to_the_stream(tmp_path):
    # '+' signs, a subnormal, negative zero, trailing colours, comments, CRLF.
    path = write(tmp_path, ["+.5 -0 5e-324 # comment", "1.25E+2 0 0 255 0 0", "0 +1 0\r",
                            "0 0 1"], faces="3 +0 2 1\n3 0 1 3 7\n3 0 3 2\n3 1 2 3")
    mesh = meshseg.load_mesh(path)
    assert mesh.V[0].tolist() == [0.5, 0.0, 5e-324]
    assert np.signbit(mesh.V[0, 1])
    assert mesh.V[1, 0] == 125.0 and mesh.V[2, 1] == 1.0
    assert mesh.F.tolist() == [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]


@pytest.mark.parametrize("bad", ["1e 0 0", "inf 0 0", "0 nan 0", "0 0 1e999", "0 . 0", "+-1 0 0"])
def test_what_a_stream_refuses_is_refused(tmp_path, bad):
    path = write(tmp_path, [bad, "1 0 0", "0 1 0", "0 0 1"])
    with pytest.raises(ValueError, match="line 3: vertex 0 needs three numbers"):
        meshseg.load_mesh(path)


def test_a_face_index_out_of_int64_is_refused(tmp_path):
    path = write(tmp_path, ["0 0 0", "1 0 0", "0 1 0", "0 0 1"],
                 faces="3 0 2 99999999999999999999\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
    with pytest.raises(ValueError, match="face 0 lists fewer than 3 integer vertex indices"):
        meshseg.load_mesh(path)

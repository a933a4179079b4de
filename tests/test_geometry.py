"""Transformations (mm, degrees) against hand-computed matrices, through the plan evaluator."""
import math

import numpy as np
import pytest

from somass.lang.evaluate import evaluate
from somass.lang.parser import parse
from somass.geometry import Transform

C, S = math.cos(math.radians(30)), math.sin(math.radians(30))

HAND = {
    "RX(30)": [[1, 0, 0, 0], [0, C, -S, 0], [0, S, C, 0], [0, 0, 0, 1]],
    "RY(30)": [[C, 0, S, 0], [0, 1, 0, 0], [-S, 0, C, 0], [0, 0, 0, 1]],
    "RZ(30)": [[C, -S, 0, 0], [S, C, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
    "RZ(90)": [[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
    "TRANS(1, 2, 3)": [[1, 0, 0, 1], [0, 1, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]],
    "NULL": np.eye(4).tolist(),
    # a:b is a then b in a's frame: translate, then rotate about the new origin
    "TRANS(10, 0, 0):RZ(90)": [[0, -1, 0, 10], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
    # rotate first: the translation is along the rotated x (= base y)
    "RZ(90):TRANS(10, 0, 0)": [[0, -1, 0, 0], [1, 0, 0, 10], [0, 0, 1, 0], [0, 0, 0, 1]],
    # SHIFT moves in the base frame and keeps the rotation
    "SHIFT(RZ(90), 1, 2, 3)": [[0, -1, 0, 1], [1, 0, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]],
    "INVERSE(TRANS(1, 2, 3))": [[1, 0, 0, -1], [0, 1, 0, -2], [0, 0, 1, -3], [0, 0, 0, 1]],
    "INVERSE(RZ(90))": [[0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
    "INVERSE(RZ(90):TRANS(10, 0, 0))": [[0, 1, 0, -10], [-1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
    "RZ(-180):RY(-90)": [[0, 0, 1, 0], [0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 1]],
    # ':' is left-associative; with rotations about one axis the angles add
    "RZ(-90):RZ(0):RZ(30)": Transform.rz(-60).matrix.tolist(),
}


def value(src):
    prog = parse(f"x = {src}")
    return evaluate(prog.body[0].value, lambda n, s: {"a": 2.0}[n])


@pytest.mark.parametrize("src,matrix", list(HAND.items()))
def test_transforms_match_hand_computed_matrices(src, matrix):
    v = value(src)
    assert isinstance(v, Transform)
    np.testing.assert_allclose(v.matrix, np.array(matrix, dtype=float), atol=1e-12)


@pytest.mark.parametrize("src,expected", [("2-1", 1.0), ("-a*3", -6.0), ("1+2*3", 7.0), ("(1+2)*3", 9.0),
                                          ("8/4/2", 1.0), ("-(-(2))", 2.0)])
def test_reals(src, expected):
    assert value(src) == expected


@pytest.mark.parametrize("src", ["RZ(30)", "TRANS(1,2,3):RY(20)", "RX(10):RZ(-70):TRANS(4,5,6)"])
def test_inverse_composes_to_identity(src):
    t = value(src)
    assert (t @ t.inverse()).isclose(Transform.identity())
    assert value(f"INVERSE({src}):{src}").isclose(Transform.identity())

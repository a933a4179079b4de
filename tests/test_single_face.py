"""hand-face-camera's fit: the turn that shows the fingertips head-on, from their spans at trial turns.

Beyond the thesis (§4.4 assumes the camera within ±15° of head-on): on the
default cell the RTX stays put and sees far parts up to 90° off head-on.
"""
import math

import pytest

from somass.modules.single.face import FACE_MAX, _face_turn


def _span(alpha: float, elevation: float, phi: float, full: float = 60.0) -> float:
    """The image span of the fingertips turned by *phi*, the camera *alpha* off head-on, *elevation* down."""
    a = math.radians(alpha - phi)
    return full * math.sqrt(math.cos(a) ** 2 + math.sin(math.radians(elevation)) ** 2 * math.sin(a) ** 2)


@pytest.mark.parametrize("alpha, elevation", [(0, 30), (50, 30), (-70, 20), (55, 20), (-60, 30)])
def test_the_fit_finds_the_head_on_turn(alpha, elevation):
    phis = (0.0, 30.0, -30.0)
    turn = _face_turn(phis, [_span(alpha, elevation, f) for f in phis])
    assert turn == pytest.approx(alpha, abs=0.01) or (abs(alpha) < 8.0 and turn == 0.0)


def test_a_hand_nearly_head_on_is_left_alone():
    """6° off: the turn is not worth making (within §4.4's ±15°)."""
    phis = (0.0, 30.0, -30.0)
    assert _face_turn(phis, [_span(6.0, 45.0, f) for f in phis]) == 0.0


@pytest.mark.parametrize("alpha, elevation", [(35.0, 45.0), (72.0, 52.0), (-72.0, 50.0)])
def test_a_span_that_is_most_of_head_on_is_still_turned(alpha, elevation):
    """From 50° above a hand 72° off head-on shows 80 % of its span, but one fingertip stands in front of
    the other in the picture (it hid b1's corner on the default cell, seed 13): the turn is made."""
    phis = (0.0, 30.0, -30.0)
    assert _face_turn(phis, [_span(alpha, elevation, f) for f in phis]) == pytest.approx(alpha, abs=0.01)


def test_a_camera_side_on_wants_a_quarter_turn():
    """The two ±30° trials look alike; a cosine fit of the span said "no turn" here."""
    phis = (0.0, 30.0, -30.0)
    turn = _face_turn(phis, [_span(90.0, 30.0, f) for f in phis])
    assert abs(turn) == pytest.approx(90.0, abs=0.01)
    assert abs(turn) <= FACE_MAX


def test_from_overhead_the_span_says_little_and_no_turn_is_made():
    phis = (0.0, 30.0, -30.0)
    assert _face_turn(phis, [_span(60.0, 80.0, f) for f in phis]) == 0.0


@pytest.mark.parametrize("phis, spans, want", [
    ((0.0, 30.0, -30.0, 60.0, -60.0, 90.0), [0.0, 103.0, 0.0, 105.0, 0.0, 104.0], None),   # fit on the three seen
    ((0.0, 30.0, -30.0, 60.0, -60.0, 90.0), [0.0, 0.0, 0.0, 0.0, 0.0, 80.0], 90.0),        # the only one seen
    ((0.0, 30.0, -30.0, 60.0, -60.0, 90.0), [0.0, 50.0, 0.0, 0.0, 0.0, 0.0], 30.0),
])
def test_trials_that_lost_the_fingertips_are_left_out(phis, spans, want):
    turn = _face_turn(phis, spans)
    if want is None:
        seen = [f for f, s in zip(phis, spans) if s > 0]
        assert min(seen) - 30.0 <= turn <= max(seen) + 30.0 and turn != 0.0
    else:
        assert turn == pytest.approx(want)

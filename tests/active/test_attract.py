"""The held block's servo above the other (thesis §6.6): the vertical taken out through J's z column, with and
without the perspective correction, and the rectified yaw of a cube's bottom edges (figure 6-6)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from somass.modules.active.attract import horizontal
from somass.modules.active.rotate_block import _wrap90, foreshortening, rectified_yaw
from somass.modules.active.seeing import Shape

#: A side view's J (x_L, x_R, y_L rows; m1, m2, m3 columns): m3 up moves the image up and, the vertical
#: leaning in the image (perspective, the column's lean), a little sideways.
J = np.array([[7.2, 1.0, -0.25],
              [8.4, 3.3, 0.20],
              [1.3, 2.2, -1.41]])


@pytest.mark.parametrize("move, drop", [((1.5, -0.8), 80.0), ((0.0, 0.0), 120.0), ((-2.0, 1.0), 40.0)])
def test_the_z_column_takes_out_exactly_the_vertical(move, drop):
    """x is the image vector from the held block to the table block: a horizontal offset plus a drop."""
    x = J @ np.array([move[0], move[1], -drop])
    v = horizontal(J, x, perspective=True)
    assert v[:2] == pytest.approx(move, abs=1e-9) and v[2] == 0.0


@pytest.mark.parametrize("drop", [40.0, 80.0, 120.0])
def test_without_the_correction_the_lean_of_the_vertical_is_left_in_the_move(drop):
    """Taking the vertical as the image vertical (orthographic) leaves an error growing with the drop."""
    x = J @ np.array([0.0, 0.0, -drop])
    v = horizontal(J, x, perspective=False)
    err = float(np.hypot(*v[:2]))
    assert err > 0.5 * drop / 120.0                         # degrees of motor: millimetres of hand motion
    expected = np.linalg.solve(J[:2, :2], -drop * J[:2, 2])
    assert v[:2] == pytest.approx(expected, rel=1e-6)


def cube_bottom(yaw: float, k: float, side: float = 60.0, at=(200.0, 200.0)) -> Shape:
    """The outline of a cube's lower half under the affine view (a, b) -> (a, -k b): its lowest corner and
    the two bottom edges from it, closed above by the vertical edges."""
    c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    u1, u2 = np.array([c, -k * s]) * side, np.array([-s, -k * c]) * side
    low = np.array(at)
    # the near corner is the lowest: the two bottom edges run up from it
    if u1[1] > 0:
        u1 = -u1
    if u2[1] > 0:
        u2 = -u2
    p1, p2 = low + u1, low + u2
    up = np.array([0.0, -side])
    poly = np.array([low, p1, p1 + up, p2 + up, p2])
    cx, cy = poly.mean(axis=0)
    return Shape((float(cx), float(cy - 10.0)), 1000.0, (0, 0, 1, 1), poly, (1.0, 1.0, 0.0))


@pytest.mark.parametrize("yaw, k", [(y, k) for k in (0.3, 0.6) for y in (10.0, 25.0, 40.0, 60.0, 80.0)]
                         + [(y, 0.8) for y in (25.0, 40.0, 60.0)])
def test_a_cubes_yaw_is_recovered_from_its_two_bottom_edges(yaw, k):
    """k = sin of the look down: 0.3-0.8 is 17-53°, the views align-blocks works in.  Looking 53° down at a
    cube turned 10° from square, one bottom edge looks vertical (next test)."""
    got, kk = rectified_yaw(cube_bottom(yaw, k))
    assert kk == pytest.approx(k, abs=0.02)
    assert abs(_wrap90(got - yaw)) < 0.5 or abs(_wrap90(got + yaw)) < 0.5      # the image's sense of turn


def test_equal_image_slopes_are_not_equal_yaws_but_rectified_ones_are():
    """A held block seen less foreshortened than the table block (it is higher): same yaw, different slopes."""
    table, held = cube_bottom(30.0, 0.5), cube_bottom(30.0, 0.35)
    (a0, a1), (b0, b1) = table.outline[:2], held.outline[:2]
    slope = lambda a, b: math.degrees(math.atan2(b[1] - a[1], b[0] - a[0]))  # noqa: E731
    assert abs(slope(a0, a1) - slope(b0, b1)) > 4.0
    assert abs(_wrap90(rectified_yaw(table)[0] - rectified_yaw(held)[0])) < 0.5


def test_a_bottom_edge_that_looks_vertical_is_not_taken_for_one():
    """From high above a bottom edge running towards the camera looks like a vertical edge (within 15°): the
    cube then shows one bottom edge, which is rectified by the other block's k, or fails by name."""
    shape = cube_bottom(10.0, 0.9)
    with pytest.raises(ValueError, match="only one bottom edge"):
        rectified_yaw(shape)
    got, k = rectified_yaw(shape, 0.9)
    assert k == 0.9 and abs(_wrap90(abs(got) - 10.0)) < 0.5


def test_the_foreshortening_of_a_square_seen_straight_down_is_one():
    assert foreshortening(np.array([50.0, 0.0]), np.array([0.0, 50.0])) == pytest.approx(1.0)


def _level_edge_broken_at(x_break: float, slope_deg: float = -3.0, k: float = 0.6) -> Shape:
    """A cube turned square to the camera whose one level bottom edge the outline's polygon broke in two at
    its lowest point (what seed 108 showed): two nearly parallel pieces, and the vertical edges above."""
    t = math.tan(math.radians(slope_deg))
    a, b = np.array([140.0, 220.0 + 60 * t]), np.array([200.0 + x_break, 220.0 + (60 + x_break) * t + 1.5])
    c = np.array([260.0, 220.0 + 120 * t])
    up = np.array([0.0, -60.0])
    poly = np.array([b, c, c + up, a + up, a])
    cx, cy = poly.mean(axis=0)
    return Shape((float(cx), float(cy - 10.0)), 1000.0, (0, 0, 1, 1), poly, (1.0, 1.0, 0.0))


@pytest.mark.parametrize("x_break", [-30.0, 0.0, 25.0])
def test_a_level_edge_broken_in_two_is_one_edge_not_a_flat_view(x_break):
    """Two nearly parallel pieces are not the images of perpendicular edges (those meet at 2·atan(k) or more):
    taken as a pair they gave k ≈ 0 and a yaw near 45° (seed 108).  Merged, the block reads as one level edge."""
    shape = _level_edge_broken_at(x_break)
    with pytest.raises(ValueError, match="only one bottom edge"):
        rectified_yaw(shape)
    got, k = rectified_yaw(shape, 0.6)
    assert k == 0.6 and abs(got) < 6.0


def test_two_blocks_showing_one_edge_each_are_compared_with_a_k_seen_before():
    """Neither block shows two bottom edges: without a k the module cannot rectify (it turns the held block
    to show two); with the k a look from this view measured, the misalignment is read."""
    from somass.modules.active.rotate_block import misalignment
    table, held = cube_bottom(5.0, 0.9), cube_bottom(12.0, 0.9)
    with pytest.raises(ValueError, match="only one bottom edge"):
        misalignment(held, table)
    d = misalignment(held, table, 0.9)
    assert abs(abs(d) - 7.0) < 0.5


# --- hand-move-above-precise's edges, read from the frame (edge_line, contact_offset) ---------------------

CLOTH_BGR = (22, 22, 24)
WOOD_BGR = (60, 110, 170)


def _frame(polys, dark=()):
    """A colour frame with wooden quadrilaterals (anti-aliased, to 1/16 px) and black boxes drawn over them."""
    import cv2
    img = np.full((400, 400, 3), CLOTH_BGR, np.uint8)
    for p in polys:
        cv2.fillConvexPoly(img, np.round(np.array(p) * 16).astype(np.int32), WOOD_BGR, cv2.LINE_AA, 4)
    for p in dark:
        cv2.fillConvexPoly(img, np.round(np.array(p) * 16).astype(np.int32), (10, 10, 10), cv2.LINE_AA, 4)
    return img


def _block(x0, x1, y0, y1, lean=0.0):
    """A block's image: vertical edges at x0 and x1 (at y0), leaning by *lean* px per row."""
    return [(x0, y0), (x1, y0), (x1 + lean * (y1 - y0), y1), (x0 + lean * (y1 - y0), y1)]


def _two(held, table, dark=()):
    from somass.modules.active.seeing import shapes
    img = _frame([held, table], dark)
    hi, lo = sorted(shapes(img), key=lambda s: s.centroid[1])
    return img, hi, lo


@pytest.mark.parametrize("shift", [0.0, 0.3, 0.5, 0.8, 2.25, -1.6])
@pytest.mark.parametrize("side", ["left", "right"])
def test_the_edges_offset_is_read_to_a_fraction_of_a_pixel(shift, side):
    """The held block drawn *shift* px to the right of the table block, a plumb descent: the contact offset
    is -shift to 0.15 px on either side, where the outline's polygon is good to a pixel or two."""
    from somass.modules.active.attract import contact_offset, edge_line
    img, held, table = _two(_block(150 + shift, 220 + shift, 100, 170), _block(150, 220, 230, 300))
    hl, tl = edge_line(img, held, side), edge_line(img, table, side)
    assert hl is not None and tl is not None
    got = contact_offset(hl, tl, held.bottom, table.top, (0.0, -1.0))
    assert got == pytest.approx(-shift, abs=0.15)


def test_the_offset_is_carried_down_the_line_of_descent():
    """Edges leaning 0.05 px a row (a vertical seen off-plumb), the descent along them: aligned blocks read 0;
    the same picture with a plumb descent reads the lean carried over the gap."""
    from somass.modules.active.attract import contact_offset, edge_line
    lean = 0.05
    held = _block(150, 220, 100, 170, lean)
    table = _block(150 + lean * 130, 220 + lean * 130, 230, 300, lean)
    img, h, t = _two(held, table)
    hl, tl = edge_line(img, h, "right"), edge_line(img, t, "right")
    assert hl is not None and tl is not None and hl[1] == pytest.approx(lean, abs=0.01)
    assert contact_offset(hl, tl, h.bottom, t.top, (lean, 1.0)) == pytest.approx(0.0, abs=0.2)
    plumb = contact_offset(hl, tl, h.bottom, t.top, (0.0, 1.0))
    assert plumb == pytest.approx(lean * (t.top - h.bottom), abs=0.3)


@pytest.mark.parametrize("finger", [
    [(195, 95), (230, 95), (230, 132), (195, 132)],          # square below (diagnosis seed 206)
    [(190, 95), (230, 95), (230, 142), (205, 132)],          # its lower edge slanting
    [(180, 95), (230, 95), (230, 145), (205, 140)],          # down to 60 %, its inner side slanting (seed 204)
])
def test_a_finger_in_front_of_the_edge_does_not_move_it(finger):
    """A fingertip hides the held block's right edge down to 45-60 % of its height (diagnosis seeds 204 and
    206's side views): the fitted edge is the silhouette's envelope below it, not a line leaning into it."""
    from somass.modules.active.attract import edge_line
    img, held, _ = _two(_block(150, 220, 100, 170), _block(150, 220, 230, 300), dark=[finger])
    line = edge_line(img, held, "right")
    img2, held2, _ = _two(_block(150, 220, 100, 170), _block(150, 220, 230, 300))
    ref = edge_line(img2, held2, "right")
    assert line is not None and ref is not None
    y = held.bottom
    assert line[0] + line[1] * y == pytest.approx(ref[0] + ref[1] * y, abs=0.2)
    assert abs(line[1]) < 0.01

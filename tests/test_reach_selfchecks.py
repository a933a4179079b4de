"""reach's self-checks by touch, each set up in the cell and shown recovering or failing by name (issue 12).

The camera's edge can be wrong in two ways that nothing after ``reach``
could tell (thesis §3.3, §7.2: a module checks its own result against what
it senses): turned (the top corner of the outline was a junction with a cube
behind, default cell seed 1's fork2: the hand 53° from the part, and zget's
snap turned the part a quarter, so zput stopped a cube high), or a cube off
along the edge (the ell seen end-on, whose lower cubes make the top of the
outline, default seeds 1, 2 and 5).  Each test builds the part alone on the
table (``sim.reach_setup``), puts the hand where the camera's mistake would
have put it (the truth is read only to set that up and to score) and calls
the module through the devices.
"""
import math

import numpy as np
import pytest

from sim.reach_setup import trial, truth
from somass.context import Context
from somass.data import default_cell
from somass.geometry import Transform
from somass.modules.single import feel as F
from somass.modules.single import servo as sv
from somass.modules.single.design import SPEED
from somass.registry import ModuleFailure


def _quarter(a: float) -> float:
    """An angle's distance from the nearest multiple of 90° (a cube's top face looks the same turned so)."""
    return abs((a + 45.0) % 90.0 - 45.0)


def _hand_over(sc, part: str, xy, yaw: float) -> float:
    """The hand at *xy*, turned to *yaw*, 20 mm above the part's top; returns the top's height (the plan's)."""
    top = sc.devices.locations[f"{part}.get"].position[2]
    sc.devices.hand.move_to(Transform.xyz_rz(float(xy[0]), float(xy[1]), top + 20.0, yaw))   # nothing watches
    sc.devices.hand.wait()
    sc.devices.hand.speed = SPEED
    return top


def _off_edge(point, centre, yaw: float, half: float) -> float:
    """How far *point* is from the line of the top face's edge nearest to it (mm; scoring only)."""
    ax, ay = sv.hand_axes(yaw)
    d = np.asarray(point, float) - np.asarray(centre, float)
    return min(abs(abs(float(d @ ax)) - half), abs(abs(float(d @ ay)) - half))


@pytest.mark.parametrize("seed, part, turn", [(5, "b3", 25.0), (5, "b3", -35.0), (8, "b4", 40.0), (9, "b7", -15.0)])
def test_a_hand_turned_from_the_part_is_turned_parallel_by_touch(seed, part, turn):
    """The camera's edge left the hand *turn* degrees from the part: hand-feel-parallel feels the far edge
    either side of the face's middle, turns by what it feels, and returns a point of the real edge."""
    sc, _ = trial(default_cell(), seed, part)
    ctx = Context(sc.devices)
    x, y, yaw = truth(sc, part)
    half = 0.5 * sc.world.parts[part].cube
    hand_yaw = yaw + turn
    ax = sv.hand_axes(hand_yaw)[0]
    seen = np.array([x, y]) + half * sv.hand_axes(yaw)[0]        # the far edge's middle, where the camera put it
    top = _hand_over(sc, part, np.array([x, y]) + 5.0 * ax, hand_yaw)
    edge, turned = ctx.call("hand-feel-parallel", top, ax, seen)
    final = sc.world.hand_pose.yaw
    assert _quarter(final - yaw) < 3.0, (final, yaw)
    assert abs(turned) > abs(turn) - 5.0                          # it did turn, by about the error
    assert _off_edge(edge, (x, y), yaw, half) < 1.0, (edge, (x, y))
    assert not sc.devices.gripper.holding and sc.world.hand_pose.position[2] > top + 8.0    # left open, above


def test_a_hand_already_parallel_is_not_turned():
    sc, _ = trial(default_cell(), 5, "b3")
    ctx = Context(sc.devices)
    x, y, yaw = truth(sc, "b3")
    ax = sv.hand_axes(yaw)[0]
    far = np.array([x, y]) + 15.0 * ax
    top = _hand_over(sc, "b3", (x, y), yaw)
    edge, turned = ctx.call("hand-feel-parallel", top, ax, far + 3.0 * ax)   # the camera 3 mm out
    assert turned == 0.0
    assert abs(sc.world.hand_pose.yaw - yaw) < 0.5
    assert abs(float((edge - far) @ ax)) < 1.0


def test_a_hand_it_cannot_turn_parallel_fails_by_name(monkeypatch):
    """No turns allowed: a hand 30° off is a named failure of hand-feel-parallel, not a location passed on."""
    monkeypatch.setattr(F, "TURNS", 0)
    sc, _ = trial(default_cell(), 5, "b3")
    ctx = Context(sc.devices)
    x, y, yaw = truth(sc, "b3")
    ax = sv.hand_axes(yaw + 30.0)[0]
    top = _hand_over(sc, "b3", (x, y), yaw + 30.0)
    with pytest.raises(ModuleFailure) as exc:
        ctx.call("hand-feel-parallel", top, ax, np.array([x, y]) + 15.0 * sv.hand_axes(yaw)[0])
    assert exc.value.module == "hand-feel-parallel" and "still turned" in str(exc.value)


def _lower_cube(sc, part: str):
    """A cube of *part* on the table, two cubes along the part from its top cube (the ell's far end)."""
    p = sc.world.parts[part]
    c = p.cube_centres()
    top = c[int(np.argmax(c[:, 2]))]
    low = [q for q in c if q[2] < top[2] - 0.5 * p.cube]
    far = max(low, key=lambda q: math.hypot(q[0] - top[0], q[1] - top[1]))
    return top, far


@pytest.mark.parametrize("seed", [5, 6])
def test_a_location_a_cube_off_along_the_edge_is_found_by_touch(seed):
    """The camera took a lower cube's edge, two cubes along the ell from its top cube (default seeds 1, 2, 5):
    stepping towards the camera runs off the ell's side, so hand-move-down-close looks along the edge and
    lands on the top face."""
    sc, _ = trial(default_cell(), seed, "b2")
    ctx = Context(sc.devices)
    top_cube, low = _lower_cube(sc, "b2")
    along = np.asarray(top_cube[:2] - low[:2], float)
    along /= np.linalg.norm(along)
    yaw = math.degrees(math.atan2(along[0], -along[1]))           # the hand's y along the ell: its x across
    inward = -sv.hand_axes(yaw)[0]
    top = _hand_over(sc, "b2", low[:2], yaw)
    landing = ctx.call("hand-move-down-close", top, inward)
    assert landing.sideways != 0.0
    hx, hy = sc.world.hand_pose.position[:2]
    assert math.hypot(hx - top_cube[0], hy - top_cube[1]) < 0.5 * sc.world.parts["b2"].cube + 10.0   # over the top face
    assert not sc.devices.gripper.holding


def test_no_top_face_near_the_hand_fails_by_name():
    """The hand two and a half cubes from any part: hand-move-down-close says so, it does not pretend."""
    sc, _ = trial(default_cell(), 5, "b3")
    ctx = Context(sc.devices)
    x, y, yaw = truth(sc, "b3")
    ax = sv.hand_axes(yaw)[0]
    top = _hand_over(sc, "b3", np.array([x, y]) - 200.0 * ax, yaw)
    with pytest.raises(ModuleFailure) as exc:
        ctx.call("hand-move-down-close", top, -ax)
    assert exc.value.module == "hand-move-down-close" and "along the edge" in str(exc.value)


def _find_part_behind(seed: int, part: str, behind: float):
    """The hand 2h above a point *behind* mm in front of the part (towards the camera): the part then lies
    up past the fingertips in the picture, as a long part lying away from a steep camera does."""
    sc, _ = trial(default_cell(), seed, part, pitch=(40.0, 40.0))
    ctx = Context(sc.devices)
    ctx.call("meeting")
    sc.devices.hand.speed = SPEED
    ctx.call("head-follow-hand-to", sc.devices.locations[f"{part}.get"] @ Transform.trans(-behind, 0.0, 0.0))
    return sc, ctx


def test_find_part_looks_higher_when_every_object_is_cut_by_its_window():
    """Default seeds 2 and 17 (the ell, the zed): the part reached up past the window's top, so every
    outline was cut and find-part failed 'no object below the hand'; it now looks higher once, and the
    edge it returns is the top face's far edge (where the hand does not hide it)."""
    from somass.modules.single import find_part as FP

    sc, ctx = _find_part_behind(5, "b4", 150.0)
    tried = []
    original = FP._search_window
    def spy(*args):
        tried.append(args[4] if len(args) > 4 else FP.ABOVE_TIPS)
        return original(*args)
    FP._search_window, saved = spy, FP._search_window
    try:
        view = ctx.call("find-part")
    finally:
        FP._search_window = saved
    assert any(a > FP.ABOVE_TIPS for a in tried)                  # it did look higher
    lens = sc.devices.camera_named().lens
    p = sc.world.parts["b4"]
    c, s = math.cos(math.radians(p.yaw)), math.sin(math.radians(p.yaw))
    h = p.cube / 2
    corners = lens.project([(p.x + c * dx - s * dy, p.y + s * dx + c * dy, p.top)
                            for dx, dy in ((h, -h), (h, h), (-h, h), (-h, -h))])
    far = corners[np.argsort(corners[:, 1])[:2]]
    ends = np.array([view.edge.start, view.edge.end])
    # the part's far edge, within a third of a cube's image: the hand may hide its last few mm (the touch
    # that follows, hand-feel-parallel, finds it within 24 mm)
    cube_px = float(np.linalg.norm(far[0] - far[1]))
    assert min(np.abs(ends - far).max(), np.abs(ends - far[::-1]).max()) < cube_px / 3.0, (ends, far)


def test_find_part_that_may_not_look_higher_fails_by_name(monkeypatch):
    from somass.modules.single import find_part as FP

    monkeypatch.setattr(FP, "RAISE", 0)
    sc, ctx = _find_part_behind(5, "b4", 150.0)
    with pytest.raises(ModuleFailure) as exc:
        ctx.call("find-part")
    assert exc.value.module == "find-part" and "cut by the window's top" in str(exc.value)


def test_find_part_passes_over_a_top_corner_whose_edges_are_no_good(monkeypatch):
    """A spike on the outline's top (where the hand cuts it: default seed 17's zed from nearly overhead)
    made a top corner with two 3-pixel edges, and find-part failed 'no good edge' three times.  With that
    spike put on the top corner, it takes the next corner down, a corner of the same top face."""
    from somass.modules.single import find_part as FP
    from somass.modules.single.views import ImageEdge

    original, spiked = FP.top_edges, []
    def spike(outline, i, *args):
        if i == int(np.argmin(outline.corners[:, 1])):
            x, y = (float(v) for v in outline.corners[i])
            spiked.append((x, y))
            return ImageEdge((x, y), (x + 0.5, y + 3.0)), ImageEdge((x, y), (x - 0.5, y + 3.0))
        return original(outline, i, *args)
    monkeypatch.setattr(FP, "top_edges", spike)
    sc, _ = trial(default_cell(), 31, "b7")
    ctx = Context(sc.devices)
    ctx.call("meeting")
    sc.devices.hand.speed = SPEED
    ctx.call("head-follow-hand-to", sc.devices.locations["b7.get"])
    view = ctx.call("find-part")
    assert spiked and view.corner not in spiked
    lens = sc.devices.camera_named().lens
    p = sc.world.parts["b7"]
    c, s = math.cos(math.radians(p.yaw)), math.sin(math.radians(p.yaw))
    h = p.cube / 2
    corners = lens.project([(p.x + c * dx - s * dy, p.y + s * dx + c * dy, p.top)
                            for dx, dy in ((h, -h), (h, h), (-h, h), (-h, -h))])
    assert min(float(np.linalg.norm(corners[k] - np.asarray(view.corner))) for k in range(4)) < 5.0


def _reach_to_find_part(seed: int, part: str):
    """The default cell as the seed has it (every part on the table), reach's first two modules done."""
    from sim.cell import build
    from somass.data import default_cell as cell

    sc = build(cell(), seed)
    ctx = Context(sc.devices)
    ctx.call("meeting")
    sc.devices.hand.speed = SPEED
    ctx.call("head-follow-hand-to", sc.devices.locations[f"{part}.get"])
    return sc, ctx


def _top_corners(sc, part: str) -> np.ndarray:
    """The image of every cube's top-face corners of *part* (scoring only)."""
    p = sc.world.parts[part]
    lens = sc.devices.camera_named().lens
    pts = [(x, y, z + p.cube / 2) for k, (_, _, z) in enumerate(p.cube_centres())
           for x, y in p.footprint(k)]
    return np.asarray(lens.project(pts))


@pytest.mark.parametrize("seed", [2, 300])
def test_find_part_passes_over_an_object_lower_than_the_part_can_lie(seed):
    """Default seeds 2 and 300, b2 (the ell) reached first: its outline just touched the window's top by the
    fingertips, and find-part took another part ~130 px below them (hand-move-above then failed 'more than
    120 mm away').  An object lower in the picture than ±30 mm allows is passed over, the window looks
    higher, and the corner returned lies on an edge of b2's top faces (where the hand does not hide it)."""
    sc, ctx = _reach_to_find_part(seed, "b2")
    view = ctx.call("find-part")
    q = np.asarray(view.corner, float)
    faces = _top_corners(sc, "b2").reshape(-1, 4, 2)
    def off(a, b):
        t = float(np.clip((q - a) @ (b - a) / float((b - a) @ (b - a)), 0.0, 1.0))
        return float(np.linalg.norm(q - (a + t * (b - a))))
    d = min(off(f[k], f[(k + 1) % 4]) for f in faces for k in range(4))
    assert d < 3.0, (view.corner, d)


def test_find_part_with_only_an_object_too_low_fails_by_name(monkeypatch):
    """Not allowed to look higher, find-part has only the part nearer the camera than b2 can lie: it says so."""
    from somass.modules.single import find_part as FP

    monkeypatch.setattr(FP, "RAISE", 0)
    sc, ctx = _reach_to_find_part(300, "b2")
    with pytest.raises(ModuleFailure) as exc:
        ctx.call("find-part")
    assert exc.value.module == "find-part" and "nearer the camera than the part can" in str(exc.value)


def test_the_lowest_top_bound_is_the_disturbance_not_a_fit():
    """The bound in mm at the hand: (30·√2 + c/√2) for the offset, times the perspective factor from a
    camera 50 cm away (about 80 mm for a 30 mm cube); it scales with the image, s px/mm."""
    from somass.modules.single import find_part as FP

    reach = 30.0 * math.sqrt(2.0) + 30.0 / math.sqrt(2.0)
    factor = 500.0 / (500.0 - math.hypot(80.0, reach))
    assert FP._lowest_top(30.0, 1.0) == pytest.approx(reach * factor)
    assert FP._lowest_top(30.0, 2.0) == pytest.approx(2 * FP._lowest_top(30.0, 1.0))
    assert 75.0 < FP._lowest_top(30.0, 1.0) < 85.0


def test_find_part_takes_the_other_edge_when_a_step_cuts_the_parallel_one_short():
    """Default seed 7, b6 (the zed) reached first, 42° down: its lower far cube's far edge is nearly level
    with the top's in the picture, so the far boundary has a 3 px notch and every corner's edge most
    parallel to the fingertips is 6-8 px, under a cube's third (find-part failed 'no good edge (length
    6 px)' three times).  It now takes the most parallel good edge at those corners, one of b6's top
    faces' edges, and reach ends over the grasped cube."""
    from somass.modules.single import find_part as FP

    sc, ctx = _reach_to_find_part(7, "b6")
    view = ctx.call("find-part")
    s = view.tips.span / (sc.devices.gripper.width + ctx.hand_shape.finger_thickness)
    assert view.edge.length >= FP.MIN_EDGE * ctx.cube * s
    faces = _top_corners(sc, "b6").reshape(-1, 4, 2)
    ends = [np.asarray(view.edge.start, float), np.asarray(view.edge.end, float)]
    def off(q, a, b):
        t = float(np.clip((q - a) @ (b - a) / float((b - a) @ (b - a)), 0.0, 1.0))
        return float(np.linalg.norm(q - (a + t * (b - a))))
    assert max(min(off(q, f[k], f[(k + 1) % 4]) for f in faces for k in range(4)) for q in ends) < 3.0
    r = ctx.call("hand-approach", view)
    p = sc.world.parts["b6"]
    assert math.hypot(r.x - p.x, r.y - p.y) < 2.0, (r.x - p.x, r.y - p.y)


def _felt_along(seed: int, part: str, off: float, turn: float = 0.0):
    """hand-feel-parallel with the hand parallel to the part (or a quarter *turn* from it: the face's other
    edge) and the camera's place *off* mm along the felt edge from the grasped cube's middle.  Returns the
    returned point's error along the edge and across it (mm, scoring from the truth), and the cell."""
    sc, _ = trial(default_cell(), seed, part)
    ctx = Context(sc.devices)
    x, y, yaw = truth(sc, part)
    half = 0.5 * sc.world.parts[part].cube
    ax, ay = sv.hand_axes(yaw + turn)
    top = _hand_over(sc, part, np.array([x, y]) + off * ay, yaw + turn)
    edge, turned = ctx.call("hand-feel-parallel", top, ax, np.array([x, y]) + half * ax + off * ay)
    assert turned == 0.0
    d = np.asarray(edge, float) - (x, y)
    return float(d @ ay), float(d @ ax) - half, sc


# (seed, part, turn): b3 (fork2) shows a one-cube face; turned a quarter, the zed's (b6) two-cube bar runs
# along the felt edge, the end with a lower neighbour one side of the grasped cube (bathtub seeds 13, 45)
FACES = [(5, "b3", 0.0), (13, "b6", 90.0), (13, "b6", 0.0)]


@pytest.mark.parametrize("seed, part, turn", FACES)
@pytest.mark.parametrize("off", [1.6, -2.2, 3.5])
def test_the_place_along_the_felt_edge_is_corrected_by_touch(seed, part, turn, off):
    """The camera put the grasped cube 1.5-3.5 mm off along the edge the fingers felt (bathtub diagnosis
    seeds 13, 45: the zed 1.5-2.2 mm off, put so that the next part landed on it): the face's end, felt by
    bisection, puts it back within the touch's resolution."""
    along, across, sc = _felt_along(seed, part, off, turn)
    assert abs(along) < 0.5, along
    assert abs(across) < 1.0, across
    assert not sc.devices.gripper.holding


@pytest.mark.parametrize("seed, part, turn", FACES)
def test_a_place_within_the_touchs_resolution_is_left_as_the_camera_put_it(seed, part, turn):
    """0.3 mm off: within what the touch can tell (ALONG_TOL), so the camera's place stands, to the bit."""
    off = 0.6 * F.ALONG_TOL
    along, _, _ = _felt_along(seed, part, off, turn)
    assert along == pytest.approx(off, abs=1e-9)


@pytest.mark.parametrize("seed, part, turn, off", [(5, "b3", 0.0, 17.9), (5, "b3", 0.0, -12.0),
                                                   (13, "b6", 90.0, 10.0), (13, "b6", 90.0, -12.0)])
def test_a_place_far_off_along_the_edge_is_bounded_by_the_faces_sides(seed, part, turn, off):
    """Further off than the end is looked for (chair diagnosis seed 446: the l1ell 17.9 mm off, the closed
    fingers still partly on the face): the face's sides, felt coarsely, say which of its cubes the camera
    meant, and the end then makes it fine; on the zed's bar 10-12 mm off is still its nearer cube."""
    along, _, _ = _felt_along(seed, part, off, turn)
    assert abs(along) < 0.5, along


def test_on_a_longer_face_the_camera_says_which_cube():
    """17.9 mm along the zed's bar from the grasped cube is nearer its other cube: the touch cannot tell
    which cube the plan grasps, so it takes the camera's nearest (a cube off, in the face's grid)."""
    along, _, sc = _felt_along(13, "b6", 17.9, 90.0)
    assert abs(abs(along) - sc.world.parts["b6"].cube) < 0.5, along


def test_a_hand_turned_near_45_degrees_looks_further_for_the_edge():
    """Diagnosis seed 348 (the pyramid's ell, b2): the camera's edge left the hand 42° from the part, and
    along the hand's x the face and the footprint's corner reach past the modelled 24 mm (half the cube's
    diagonal, the corner of the 20 x 16 mm footprint): the fingers were still on the face there.  It looks
    that much further, turns parallel and returns a point of the real edge."""
    sc, _ = trial(default_cell(), 348, "b2")
    ctx = Context(sc.devices)
    x, y, yaw = truth(sc, "b2")
    half = 0.5 * sc.world.parts["b2"].cube
    px, py = sv.hand_axes(yaw)
    seen = np.array([x, y]) - 3.0 * px - 2.3 * py          # where that run's camera put the far edge
    ax = sv.hand_axes(yaw + 42.1)[0]
    top = _hand_over(sc, "b2", seen - 5.0 * ax, yaw + 42.1)
    edge, turned = ctx.call("hand-feel-parallel", top, ax, seen)
    assert _quarter(sc.world.hand_pose.yaw - yaw) < 3.0
    assert abs(turned) > 30.0
    assert _off_edge(edge, (x, y), yaw, half) < 1.0, (edge, (x, y))


def _felt_turned(seed: int, part: str, seen_at: tuple[float, float], off: float):
    """hand-feel-parallel on the default cell's *seed*, the hand *off* degrees from *part* and the camera's
    edge point *seen_at* (mm along the part's x, y from its middle); checks the hand ends square to the part
    and the edge returned is the part's, and returns the edge's offset from the part's middle and its axes."""
    sc, _ = trial(default_cell(), seed, part)
    ctx = Context(sc.devices)
    x, y, yaw = truth(sc, part)
    half = 0.5 * sc.world.parts[part].cube
    px, py = sv.hand_axes(yaw)
    seen = np.array([x, y]) + seen_at[0] * px + seen_at[1] * py
    ax = sv.hand_axes(yaw + off)[0]
    top = _hand_over(sc, part, seen - 10.0 * ax, yaw + off)
    edge, _ = ctx.call("hand-feel-parallel", top, ax, seen)
    assert _quarter(sc.world.hand_pose.yaw - yaw) < 3.0
    assert _off_edge(edge, (x, y), yaw, half) < 1.0, (edge, (x, y))
    return np.asarray(edge, float) - (x, y), (px, py)


def test_a_hand_felt_parallel_at_a_corner_is_found_turned_by_the_faces_length():
    """Sofa diagnosis seed 379's zed (b6): the hand 39° from the part, its two touches both read the top
    bar's corner, so it felt parallel; the face's sides felt along the hand's y were 48 mm apart, not a whole
    number of cubes.  It turns an eighth, feels again, and returns the real edge and the part's place."""
    d, (px, py) = _felt_turned(379, "b6", (15.5, 15.5), 39.0)      # the bar's corner, where that run's camera put it
    assert min(abs(float(d @ px)), abs(float(d @ py))) < 1.0, d     # across from the grasped cube's middle


def test_a_face_that_is_not_a_row_of_cubes_fails_by_name(monkeypatch):
    """Still not a whole number of cubes after the eighth turn: a named failure, not a place passed on (no
    face end near the cube's sides, and no length passes: the check made to fail every time)."""
    monkeypatch.setattr(F, "ROW_TOL", -1.0)
    monkeypatch.setattr(F, "_end", lambda *args: None)
    sc, _ = trial(default_cell(), 5, "b3")
    ctx = Context(sc.devices)
    x, y, yaw = truth(sc, "b3")
    ax = sv.hand_axes(yaw)[0]
    top = _hand_over(sc, "b3", (x, y), yaw)
    with pytest.raises(ModuleFailure) as exc:
        ctx.call("hand-feel-parallel", top, ax, np.array([x, y]) + 15.0 * ax + 9.0 * sv.hand_axes(yaw)[1])
    assert exc.value.module == "hand-feel-parallel" and "whole number of cubes" in str(exc.value)


def test_touches_centred_off_the_grasped_cube_are_made_again_on_it():
    """Sofa diagnosis seed 421's zed (b6): the camera's point near the bar's end, the hand 9° off; the touch
    beyond the end read the bar's corner, so the pair felt parallel.  The face's end puts the cube's middle
    14 mm along from where the pair was centred: it feels the pair again there, turns, and returns the place."""
    d, (px, py) = _felt_turned(421, "b6", (12.3, 3.9), 80.9)       # where that run's camera put the far edge
    assert abs(float(d @ px)) < 1.0, d                      # across from the grasped cube's middle

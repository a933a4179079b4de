"""Frame differencing (§4.5), the hand marker's colour class (§4.5) and fingertip blobs and tracking (§4.6)."""
import cv2
import numpy as np
import pytest

from somass.vision.blobs import Blob, find_blobs
from somass.vision.fingertips import find_fingertips, find_tip, tip_threshold, track_fingertips, track_tip, window_around
from somass.vision.marker import colour, find_hand_marker
from somass.vision.motion import find_moving, subtract_pictures


def cloth(rng, shape=(120, 160)):
    return np.clip(rng.normal(30, 4, shape), 0, 255).astype(np.uint8)


@pytest.mark.parametrize("dx,dy", [(6, 0), (0, 8), (-5, 5), (10, -3)])
def test_find_moving_locates_what_moved(dx, dy):
    rng = np.random.default_rng(abs(dx * 10 + dy))
    a, b = cloth(rng), cloth(rng)
    cv2.rectangle(a, (60, 40), (90, 70), 150, -1)
    cv2.rectangle(b, (60 + dx, 40 + dy), (90 + dx, 70 + dy), 150, -1)
    m = find_moving(a, b)
    assert m is not None
    x, y, w, h = m.bbox
    assert x <= 60 + min(dx, 0) + 1 and x + w >= 91 + max(dx, 0) - 1
    assert y <= 40 + min(dy, 0) + 1 and y + h >= 71 + max(dy, 0) - 1
    assert abs(m.centroid[0] - (75 + dx / 2)) < 2.5 and abs(m.centroid[1] - (55 + dy / 2)) < 2.5


def test_nothing_moved_is_none_and_noise_is_not_motion():
    rng = np.random.default_rng(1)
    a = cloth(rng)
    b = np.clip(a.astype(int) + rng.normal(0, 4, a.shape), 0, 255).astype(np.uint8)
    assert find_moving(a, a) is None
    assert find_moving(a, b) is None


def test_subtract_pictures_is_absolute_difference():
    a = np.array([[10, 200]], np.uint8)
    b = np.array([[30, 100]], np.uint8)
    np.testing.assert_array_equal(subtract_pictures(a, b), [[20, 100]])
    with pytest.raises(ValueError, match="differ in size"):
        subtract_pictures(a, np.zeros((2, 2), np.uint8))


def scene_with_marker(rng, name="red", at=(100, 50), radius=6):
    img = np.dstack([cloth(rng)] * 3).copy()
    cv2.rectangle(img, (20, 60), (70, 100), (150, 150, 150), -1)        # grey wood
    cv2.rectangle(img, (85, 30), (130, 90), (20, 20, 20), -1)            # the black hand
    cv2.rectangle(img, (88, 80), (95, 90), (245, 245, 245), -1)          # white fingertips
    bgr = {"red": (30, 30, 220), "green": (40, 200, 40), "yellow": (30, 210, 220)}[name]
    cv2.circle(img, at, radius, bgr, -1)
    noise = rng.normal(0, 5, img.shape)
    return np.clip(img + noise, 0, 255).astype(np.uint8)


@pytest.mark.parametrize("name,at", [("red", (100, 50)), ("red", (120, 40)), ("green", (110, 60)), ("yellow", (95, 45))])
def test_find_hand_marker(name, at):
    rng = np.random.default_rng(len(name))
    img = scene_with_marker(rng, name, at)
    m = find_hand_marker(img, name)
    assert m is not None
    assert abs(m.centroid[0] - at[0]) < 1.0 and abs(m.centroid[1] - at[1]) < 1.0
    assert m.area == pytest.approx(np.pi * 36, rel=0.25)


def test_marker_of_another_colour_or_none_is_not_found():
    rng = np.random.default_rng(3)
    assert find_hand_marker(scene_with_marker(rng, "green"), "red") is None
    grey = np.dstack([cloth(rng)] * 3)
    assert find_hand_marker(grey, "red") is None
    with pytest.raises(ValueError, match="unknown marker colour"):
        colour("octarine")
    with pytest.raises(ValueError, match="colour"):
        find_hand_marker(cloth(rng), "red")


def hand_image(rng, tips=((60, 80), (100, 80)), tip_size=(8, 10)):
    img = cloth(rng)
    cv2.rectangle(img, (50, 20), (110, 78), 15, -1)                    # black hand and fingers
    for x, y in tips:
        cv2.rectangle(img, (x - tip_size[0] // 2, y - tip_size[1] // 2), (x + tip_size[0] // 2, y + tip_size[1] // 2), 240, -1)
    cv2.rectangle(img, (40, 95), (120, 118), 140, -1)                  # a wooden part below
    return np.clip(img + rng.normal(0, 3, img.shape), 0, 255).astype(np.uint8)


def test_find_fingertips_in_two_windows():
    rng = np.random.default_rng(4)
    img = hand_image(rng)
    tips = find_fingertips(img, ((40, 60, 40, 40), (80, 60, 40, 40)))
    assert tips is not None
    (l, r) = tips
    assert abs(l.centroid[0] - 60) < 1 and abs(l.centroid[1] - 80) < 1
    assert abs(r.centroid[0] - 100) < 1 and abs(r.centroid[1] - 80) < 1
    assert find_fingertips(img, ((0, 0, 30, 30), (80, 60, 40, 40))) is None


def test_fingertip_is_the_brightest_blob_not_the_wood():
    rng = np.random.default_rng(5)
    img = hand_image(rng, tips=((60, 88),), tip_size=(8, 8))
    tip = find_tip(img, (40, 70, 40, 50))       # the window holds the tip and some wood
    assert tip is not None and abs(tip.centroid[1] - 88) < 1
    assert tip.mean > 200


def test_tracking_keeps_the_most_similar_blob():
    rng = np.random.default_rng(6)
    img0 = hand_image(rng)
    tips0 = find_fingertips(img0, ((40, 60, 40, 40), (80, 60, 40, 40)))
    t = tip_threshold(img0, (40, 60, 40, 40))
    # the hand moves 5 px right and 3 down; a bigger bright distractor appears near the left tip
    img1 = hand_image(rng, tips=((65, 83), (105, 83)))
    cv2.rectangle(img1, (70, 60), (86, 74), 235, -1)
    tips1 = track_fingertips(img1, tips0, t)
    assert tips1 is not None
    assert abs(tips1[0].centroid[0] - 65) < 1 and abs(tips1[0].centroid[1] - 83) < 1
    assert abs(tips1[1].centroid[0] - 105) < 1
    # the tips have gone: the track is lost, not replaced by something unlike them
    empty = cloth(rng)
    assert track_tip(empty, tips0[0], t) is None


def test_window_around_stays_in_frame():
    assert window_around((5, 5), (40, 40), (160, 120)) == (0, 0, 40, 40)
    assert window_around((158, 118), (40, 40), (160, 120)) == (120, 80, 40, 40)
    assert window_around((80, 60), (40, 40), (160, 120)) == (60, 40, 40, 40)


def test_blobs_and_similarity():
    m = np.zeros((30, 30), np.uint8)
    m[2:6, 2:6] = 1
    m[10:20, 10:14] = 1
    bl = find_blobs(m)
    assert [b.area for b in bl] == [40, 16]
    assert bl[1].centroid == pytest.approx((3.5, 3.5))
    a = Blob((0, 0), 20, (0, 0, 4, 5), 240)
    assert a.similarity(a) == pytest.approx(1.0)
    assert a.similarity(Blob((0, 0), 80, (0, 0, 16, 5), 240)) < 0.3

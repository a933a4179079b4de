"""The renderer: what a camera sees of the cell (thesis §4.3, §4.5, §4.6, §8.2; docs/architecture.md §6).

The scene is a black cloth under a white lamp, unpainted wooden parts, and a
black hand with white fingertips and a brightly coloured marker (§4.3, §4.5).
It must look the way the thesis's images did, because the visual routines
depend on it: the histogram of a view of a part "is composed of three
distributions; from the part, which has low peak and large variance, from the
background which has high peak and small variance and from the shadow which is
darker than the background" (§4.6, figure 4-13, §8.2).

How a frame is made, cheapest first (most of it is cached):

1. the cloth background (lamp fall-off over the table plane, a faint weave),
   cached per camera pose;
2. cast shadows: every box projected onto the table from the lamp, filled
   darker than the cloth (shadows fall on the table only, not on other parts);
3. the solids' faces, back-faces culled, faces shared by touching cubes of one
   part dropped, and the rest filled in depth order (painter's algorithm per
   face) with Lambert shading from the lamp, anti-aliased (8-bit only);
4. wood grain added where wood was drawn (a seeded streaky texture, fixed to
   the sensor, modulated per part by a seeded tone);
5. the sensor: vignetting and automatic gain (one multiply), then noise from a
   seeded bank cropped at a seeded offset per frame.

Every random number comes from the generator given to :class:`Renderer`, so a
camera built from the same seed produces the same bytes frame after frame.
"""
from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import cv2
import numpy as np

from sim.camera import NEAR, PinholeCamera
from sim.depth_order import repair as repair_order
from sim.outline import MIN_SHARE, fill, inset
from sim.plate import Plate, draw as draw_plates

#: Albedo of each material, BGR 0–255 (what a face squarely facing the lamp at
#: the reference distance reflects).  Wood is a pale natural hardwood; the
#: cloth is black; the hand black, the fingertips white and the marker a
#: saturated green, which the spectrum classification of §4.5 separates from
#: wood (reddish) and cloth (dark) alike.
ALBEDO: dict[str, tuple[int, int, int]] = {
    "wood": (110, 150, 185),
    "hand": (30, 30, 32),
    "finger": (38, 38, 40),
    "fingertip": (245, 245, 245),
    "marker": (50, 215, 35),
    "edge": (95, 85, 75),
    "regrasp": (120, 120, 125),
    "robot": (85, 90, 95),
    "white": (245, 245, 245),
}
CLOTH = (36, 34, 34)
WALL = (25, 25, 25)          # what a ray that misses the table sees (the room, far and dim)

# A box's corners (sim.solid.Solid.corners order: bit 0 +x, bit 1 +y, bit 2 +z) and faces.
_SIGNS = np.array([[(i >> 0) & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=float) * 2.0 - 1.0
_FACES = np.array([[0, 2, 6, 4], [1, 5, 7, 3], [0, 4, 5, 1], [2, 3, 7, 6], [0, 1, 3, 2], [4, 6, 7, 5]])
_FACE_AXIS = np.array([0, 0, 1, 1, 2, 2])
_FACE_SIGN = np.array([-1.0, 1.0, -1.0, 1.0, -1.0, 1.0])
_SHIFT = 4                    # fixed-point bits for sub-pixel polygon vertices
_CONTACT = 1.0                # mm: a face this close against another box is hidden by it
_ONE = float(1 << _SHIFT)
#: entries a renderer's small caches hold before they are emptied (a scene has a handful of make-ups)
_CACHE_LIMIT = 64
#: the cloth's lighting is computed on this many rays a side and interpolated (it varies slowly)
_CLOTH_GRID = 17
_UP = np.tile([0.0, 0.0, 1.0], (_CLOTH_GRID * _CLOTH_GRID, 1))   # the table's normal at every sample
_UP.setflags(write=False)
#: mm: slack on the pressed-face bound, far above rounding, far below a box
_SLACK = 1e-3
#: mm: boxes whose half-diagonal is above this get the tight pressed-face bound (see _pressing_candidates)
_TINY = 2.0 * _CONTACT
#: px: an anti-aliased polygon touches no pixel further than this outside its vertices' bounding box
_AA_REACH = 2
_MATERIAL_INDEX = {m: i for i, m in enumerate(ALBEDO)}
_WOOD = _MATERIAL_INDEX["wood"]
_ALBEDO_BGR = np.array(list(ALBEDO.values()), dtype=float)
_ALBEDO_GREY = _ALBEDO_BGR @ np.array([[0.114], [0.587], [0.299]])   # as grey() weighs them


def _extremes(polys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each polygon's (m×k×2) least and greatest x and y (m×2 each).

    A quadrilateral's by three elementwise minima and maxima: numpy's reduction
    over the middle axis sets up a buffered iterator that costs more than the
    work, twice a frame (the values are the same, min and max being exact).
    """
    if polys.shape[1] != 4:
        return polys.min(axis=1), polys.max(axis=1)
    a, b, c, d = polys[:, 0], polys[:, 1], polys[:, 2], polys[:, 3]
    return np.minimum(np.minimum(a, b), np.minimum(c, d)), np.maximum(np.maximum(a, b), np.maximum(c, d))


def _inside(polys: np.ndarray, w: int, h: int) -> np.ndarray:
    """Which polygons (m×k×2, px) overlap the w×h image at all (their bounding box does)."""
    lo, hi = _extremes(polys)
    return (hi[:, 0] >= -1) & (hi[:, 1] >= -1) & (lo[:, 0] <= w) & (lo[:, 1] <= h)


def _touching(polys: np.ndarray, bounds: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Which polygons (m×k×2, fixed-point px) may touch a pixel of a clip, given as :func:`_clip_bounds` of it."""
    lo, hi = _extremes(polys)
    return ((hi >= bounds[0]) & (lo < bounds[1])).all(axis=1)


def _clip_bounds(clip: tuple[int, int, int, int]) -> tuple[np.ndarray, np.ndarray]:
    """For a clip (x0, y0, x1, y1; x1, y1 excluded): the fixed-point bounds a polygon's corners must reach to touch it.

    A polygon may touch the clip when its vertices' pixel box, grown by
    ``_AA_REACH``, meets it: ``max >> _SHIFT >= x0 - reach`` and ``min >>
    _SHIFT < x1 + reach``, which for integers is ``max >= (x0 - reach) <<
    _SHIFT`` and ``min < (x1 + reach) << _SHIFT``.
    """
    x0, y0, x1, y1 = clip
    return (np.array([(x0 - _AA_REACH) << _SHIFT, (y0 - _AA_REACH) << _SHIFT]),
            np.array([(x1 + _AA_REACH) << _SHIFT, (y1 + _AA_REACH) << _SHIFT]))


def _pressing_reach(half: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Per box (half sizes n×3): its bounding radius, and the squared pressed-face bound when every box is
    more than ``_TINY`` across (else None: the bounding spheres are used; see ``_pressing_candidates``)."""
    radius = np.linalg.norm(half, axis=1)
    if radius.min() > _TINY:
        bound = np.linalg.norm(half + _CONTACT / 2, axis=1) + (_CONTACT + _SLACK)
        return radius, bound * bound
    return radius, None


def grey(bgr) -> float:
    """The luminance a grey camera reads for a BGR value (ITU-R 601 weights)."""
    b, g, r = bgr
    return 0.114 * b + 0.587 * g + 0.299 * r


@dataclass(frozen=True)
class Lamp:
    """The white lamp over the cell (§4.3): a point source with an ambient share.

    Radiance of a surface = albedo × (ambient + diffuse × cos θ × (h / r)²),
    where h is the lamp's height above the table; a shadow gets the ambient
    share only, so it is darker than the lit cloth (§4.6).
    """

    position: tuple[float, float, float] = (-800.0, -600.0, 1800.0)
    ambient: float = 0.35
    diffuse: float = 0.65

    def light(self, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """The lighting factor (albedo multiplier) at world *points* with unit *normals* (both N×3)."""
        lamp = np.asarray(self.position, dtype=float)
        d = lamp - points
        r = np.linalg.norm(d, axis=-1)
        cos = np.einsum("ij,ij->i", d, normals) / np.maximum(r, 1e-9)
        fall = (lamp[2] / np.maximum(r, 1e-9)) ** 2
        return self.ambient + self.diffuse * np.clip(cos, 0.0, None) * fall

    def shadow_of(self, points: np.ndarray) -> np.ndarray:
        """Where the lamp casts world *points* (N×3, below the lamp) onto the table plane z = 0."""
        lamp = np.asarray(self.position, dtype=float)
        z = np.minimum(points[:, 2], lamp[2] - 1.0)
        t = lamp[2] / (lamp[2] - z)
        out = lamp + (points - lamp) * t[:, None]
        out[:, 2] = 0.0
        return out


@dataclass(frozen=True)
class Sensor:
    """The CCD camera with automatic gain control (the Sony DXC-101P of §4.3).

    ``noise``: sd of the sensor noise in grey levels; ``vignetting``: the
    fraction of light lost at the image corners; ``agc_target``: the mean
    grey level the automatic gain steers to, within ``gain`` limits, with time
    constant ``agc_tau`` seconds; ``grain``: sd of the wood grain (grey
    levels at mid-grey: it multiplies, so dark faces vary less); ``weave``: sd of the cloth's texture; ``tone``: the ± spread of a
    part's wood tone.
    """

    noise: float = 2.0
    vignetting: float = 0.12
    agc_target: float = 40.0
    gain: tuple[float, float] = (0.7, 1.3)
    agc_tau: float = 0.3
    grain: float = 16.0
    weave: float = 1.2
    tone: float = 0.12
    #: close-range fidelity: every face drawn no bigger than it is (``sim.outline``: anti-aliased filling
    #: spreads edges 0.7 px outwards) and never before a face it may hide (``sim.depth_order``: the
    #: face-centre order fails for a small box in front of a big face); false keeps the bits of older runs
    exact: bool = False


class Renderer:
    """Renders solids for one camera device, with its own seeded sensor state.

    One renderer per camera: the automatic gain is a state that evolves with
    the frames it sees, and the noise is drawn frame after frame from its own
    generator.  Sizes are fixed at construction (the sensor's size).
    """

    PAD = 64  # the noise bank is this much larger than the frame; offsets are drawn in [0, PAD)
    GAIN_STEP = 1.0 / 64.0  # the gain is applied in steps (≈ 0.13 dB), as a camera's AGC is

    def __init__(self, size: tuple[int, int], lamp: Lamp, sensor: Sensor, rng: np.random.Generator, seed: int = 0):
        self.size = (int(size[0]), int(size[1]))
        self.lamp = lamp
        self.sensor = sensor
        self._rng = rng
        self._seed = int(seed)
        w, h = self.size
        p = self.PAD
        noise = np.rint(rng.normal(0.0, sensor.noise, (h + p, w + p, 3))).astype(np.int16)
        self._noise_pos = {3: np.clip(noise, 0, 255).astype(np.uint8)}
        self._noise_neg = {3: np.clip(-noise, 0, 255).astype(np.uint8)}
        self._noise_pos[1] = np.ascontiguousarray(self._noise_pos[3][:, :, 0])
        self._noise_neg[1] = np.ascontiguousarray(self._noise_neg[3][:, :, 0])
        # streaky wood grain: noise smeared along rows, plus a little fine texture
        g = rng.normal(0.0, 1.0, (h, w)).astype(np.float32)
        streaks = cv2.GaussianBlur(g, (0, 0), sigmaX=12.0, sigmaY=0.7)
        g = streaks / max(float(streaks.std()), 1e-6) + 0.4 * g
        g *= sensor.grain / max(float(g.std()), 1e-6)
        # multiplicative: 128 is ×1, so the grain is ``grain`` levels at mid-grey and less on dark faces
        mul = np.clip(np.rint(128.0 + g), 0, 255).astype(np.uint8)
        self._grain = {1: mul, 3: cv2.merge([mul] * 3)}
        self._weave = rng.normal(0.0, sensor.weave, (h, w)).astype(np.float32)
        yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
        r2 = ((xx - (w - 1) / 2) ** 2 + (yy - (h - 1) / 2) ** 2) / (((w - 1) / 2) ** 2 + ((h - 1) / 2) ** 2)
        #: vignetting: the share of light reaching each pixel (smooth, so a face takes its centroid's value)
        self._vig = np.clip(1.0 - sensor.vignetting * r2, 0.0, 1.0).astype(np.float32)
        self._mask = np.zeros((h, w), np.uint8)
        #: per channel count, the full-frame canvas and wood mask windows are drawn on (only the
        #: window's pixels are ever read, and they are put back to the cloth before each window)
        self._canvas: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._bg_key: tuple | None = None
        self._radiance: dict[int, np.ndarray] = {}
        self._bg: dict[tuple[int, int], np.ndarray] = {}
        self._tones: dict[str, float] = {}
        self._ray_cache: dict[tuple, np.ndarray] = {}
        self._cloth_buf: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._mat_cache: dict[tuple, tuple] = {}
        cloth_shadow = np.array(CLOTH, dtype=float) * lamp.ambient
        self._shadow_albedo = {1: np.array([grey(cloth_shadow)]), 3: cloth_shadow}
        #: the automatic gain's state (None until the first frame)
        self.gain: float | None = None
        self.frames = 0
        self.faces_drawn = 0   #: faces filled in the last frame (a diagnostic)
        self._plates: list[Plate] = []

    # --- caches -------------------------------------------------------------
    def _tone(self, owner: str) -> float:
        """A part's own wood tone, fixed per seed and owner (no two parts are the same piece of wood)."""
        t = self._tones.get(owner)
        if t is None:
            u = zlib.crc32(f"{self._seed}/{owner}".encode()) / 0xFFFFFFFF
            t = 1.0 + self.sensor.tone * (2.0 * u - 1.0)
            self._tones[owner] = t
        return t

    def _materials(self, solids) -> tuple:
        """Per solid: material index, whether it is wood, wood tone (1 if not), half size, and corners in its own frame.

        Cached per list of (material, owner, size): the scene's make-up
        changes far more rarely than its poses.
        """
        key = tuple((s.material, s.owner, s.size) for s in solids)
        got = self._mat_cache.get(key)
        if got is None:
            mat = np.array([_MATERIAL_INDEX[m] for m, _, _ in key])
            is_wood = mat == _WOOD
            tone = np.array([self._tone(o) if w else 1.0 for (_, o, _), w in zip(key, is_wood)])
            half = np.array([s for _, _, s in key], dtype=float) / 2.0
            local = _SIGNS[None] * half[:, None, :]
            if len(self._mat_cache) > _CACHE_LIMIT:
                self._mat_cache.clear()
            got = self._mat_cache[key] = (mat, is_wood, tone, half, local, _pressing_reach(half))
        return got

    def _background(self, camera: PinholeCamera, channels: int, step: int) -> np.ndarray:
        """The lit, vignetted cloth as this camera sees it (full frame) at gain ``step·GAIN_STEP``.

        The radiance is cached per camera pose, the 8-bit picture per gain step
        (the automatic gain settles, so the step rarely changes).
        """
        key = (camera.pose.matrix.tobytes(), camera.focal, camera.centre)
        if key != self._bg_key:
            self._bg_key, self._radiance, self._bg = key, {}, {}
        bg = self._bg.get((channels, step))
        if bg is None:
            rad = self._radiance.get(channels)
            if rad is None:
                rad = self._radiance[channels] = self._cloth(camera, channels)
            if len(self._bg) > 8:
                self._bg.clear()
            bg = self._bg[(channels, step)] = cv2.convertScaleAbs(rad, alpha=step * self.GAIN_STEP)
        return bg

    def _rays(self, camera: PinholeCamera) -> np.ndarray:
        """The camera-frame rays through the cloth's sample grid (_CLOTH_GRID² × 3), per focal length and centre."""
        key = (camera.focal, camera.centre)
        rays = self._ray_cache.get(key)
        if rays is None:
            w, h = self.size
            n = _CLOTH_GRID
            us, vs = np.meshgrid(np.linspace(0, w - 1, n), np.linspace(0, h - 1, n))
            cx, cy = camera.centre
            rays = np.stack([(us - cx) / camera.focal, (vs - cy) / camera.focal, np.ones_like(us)], -1).reshape(-1, 3)
            if len(self._ray_cache) > _CACHE_LIMIT:
                self._ray_cache.clear()
            self._ray_cache[key] = rays
        return rays

    def _cloth(self, camera: PinholeCamera, channels: int) -> np.ndarray:
        """The cloth's radiance, vignetted, with its weave (float32, full frame): lit on a coarse grid of rays."""
        n = _CLOTH_GRID
        d = self._rays(camera) @ camera.pose.matrix[:3, :3].T
        c = camera.position
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -c[2] / d[:, 2]
        hit = (d[:, 2] < -1e-9) & (t > 0)
        pts = c + np.where(hit, t, 0.0)[:, None] * d
        lit = np.where(hit, self.lamp.light(pts, _UP[: len(pts)]), 1.0).reshape(n, n).astype(np.float32)
        return self._shade_cloth(lit, (~hit).reshape(n, n), channels)

    def _shade_cloth(self, lit: np.ndarray, wall: np.ndarray, channels: int, general: bool = False) -> np.ndarray:
        """The cloth's picture from its lighting *lit* and where rays miss the table (*wall*) on the sample grid.

        *general* takes the general expression even when no ray misses (for
        the test that the short way gives the same bits).
        """
        w, h = self.size
        vig = self._vig
        if not wall.any() and not general:
            # the table fills the view (the usual case): the expressions below with wall = 0, term
            # for term in float32 (1 - 0 = 1, x·1 = x, x + 0 = x), so the same bits for a third of the
            # work, in buffers kept from the last pose (a moving camera makes a new cloth every frame)
            buf = self._cloth_buf.get(channels)
            if buf is None:
                buf = self._cloth_buf[channels] = (np.empty((channels + 1, h, w), np.float32),
                                                   np.empty((h, w, channels), np.float32))
            planes, merged = buf
            lit = cv2.resize(lit, (w, h), dst=planes[channels], interpolation=cv2.INTER_LINEAR)
            for k, a in enumerate([grey(CLOTH)] if channels == 1 else CLOTH):
                plane = np.multiply(lit, np.float32(a), out=planes[k])
                plane += self._weave
                plane *= vig
            if channels == 1:
                return planes[0]
            return cv2.merge(list(planes[:3]), dst=merged)
        lit = cv2.resize(lit, (w, h), interpolation=cv2.INTER_LINEAR)
        wall = cv2.resize(wall.astype(np.float32), (w, h), interpolation=cv2.INTER_LINEAR)
        if channels == 1:
            return ((1.0 - wall) * grey(CLOTH) * lit + wall * grey(WALL) + self._weave) * vig
        planes = [((1.0 - wall) * CLOTH[k] * lit + wall * WALL[k] + self._weave) * vig for k in range(3)]
        return cv2.merge(planes)

    # --- the frame ----------------------------------------------------------
    def render(self, camera: PinholeCamera, solids, colour: bool = False,
               window: tuple[int, int, int, int] | None = None, dt: float | None = None) -> np.ndarray:
        """One frame (or the *window* x, y, w, h of one) of *solids* seen by *camera*.

        *dt* is the time since the last frame, for the automatic gain, which
        acts on the next frame from what it measured on this one (a camera's
        AGC loop).  None lets the gain settle at once (a first frame, or a
        still observer): the frame is then measured and drawn again.
        """
        if tuple(camera.size) != self.size:
            raise ValueError(f"renderer is {self.size}, camera is {camera.size}")
        ch = 3 if colour else 1
        x0, y0, ww, hh = self._clip(window)
        cam = camera if window is None else camera.window(x0, y0, ww, hh)
        plates: list[Plate] = []        # flat cards, drawn by sim.plate after the boxes
        boxes = []
        for s in solids:
            if isinstance(s, Plate):
                plates.append(s)
            elif s.material in ALBEDO:
                boxes.append(s)
        self._plates, solids = plates, boxes
        settle = self.gain is None or dt is None
        step = self._step(1.0 if self.gain is None else self.gain)
        img = self._frame(camera, cam, solids, x0, y0, ww, hh, ch, step)
        if window is None or self.gain is None:
            level = float(img[::8, ::8].mean()) / (step * self.GAIN_STEP) / (self._vig_mean(x0, y0, ww, hh))
            want = min(max(self.sensor.agc_target / max(level, 1.0), self.sensor.gain[0]), self.sensor.gain[1])
            if settle:
                self.gain = want
                if self._step(want) != step:
                    step = self._step(want)
                    img = self._frame(camera, cam, solids, x0, y0, ww, hh, ch, step)
            else:
                self.gain += (want - self.gain) * (1.0 - math.exp(-max(dt, 0.0) / self.sensor.agc_tau))
        # the sensor's noise, from the seeded bank at a seeded offset
        ox, oy = (int(v) for v in self._rng.integers(0, self.PAD, 2))
        sl = (slice(oy + y0, oy + y0 + hh), slice(ox + x0, ox + x0 + ww))
        cv2.add(img, self._noise_pos[ch][sl], dst=img)
        cv2.subtract(img, self._noise_neg[ch][sl], dst=img)
        self.frames += 1
        return img

    def _step(self, gain: float) -> int:
        return max(1, int(round(gain / self.GAIN_STEP)))

    def _vig_mean(self, x0, y0, ww, hh) -> float:
        key = (x0, y0, ww, hh)
        cache = self.__dict__.setdefault("_vig_means", {})
        v = cache.get(key)
        if v is None:
            v = cache[key] = max(float(self._vig[y0:y0 + hh:8, x0:x0 + ww:8].mean()), 1e-3)
        return v

    def _frame(self, camera, cam, solids, x0, y0, ww, hh, ch, step) -> np.ndarray:
        """Background, shadows, faces and grain at one gain step (no noise yet)."""
        if (ww, hh) != self.size:
            return self._window_frame(camera, solids, x0, y0, ww, hh, ch, step)
        img = self._background(camera, ch, step)[y0:y0 + hh, x0:x0 + ww].copy()
        mask = self._mask[:hh, :ww]
        mask[:] = 0
        box = self._draw(cam, solids, img, mask, ch, step * self.GAIN_STEP, x0, y0)
        if self._plates:
            draw_plates(cam, self._plates, solids, img, mask, ALBEDO, self.lamp, step * self.GAIN_STEP, self._vig, x0, y0)
        if box is not None:          # grain where wood was drawn, inside the wood's bounding box only
            bx0, by0, bx1, by1 = box
            win = (slice(by0, by1), slice(bx0, bx1))
            sl = (slice(y0 + by0, y0 + by1), slice(x0 + bx0, x0 + bx1))
            part, m = img[win], mask[win]
            cv2.copyTo(cv2.multiply(part, self._grain[ch][sl], scale=1.0 / 128.0), m, part)
        return img

    def _window_frame(self, camera, solids, x0, y0, ww, hh, ch, step) -> np.ndarray:
        """The window (x0, y0, ww, hh) of the full frame :meth:`_frame` would draw, to the bit, at a window's cost.

        The window is cut from a full-frame canvas on which only what can
        touch the window is drawn, in the full frame's coordinates and order:
        OpenCV anti-aliases a polygon clipped by the image's border a little
        differently (a whole edge can shift by a grey level), so a polygon
        drawn into a window-sized image is not the full frame's.  Every
        pixel of the window starts as the cloth and gets the same polygons in
        the same order as in the full frame, so it ends with the same value
        (filling a polygon sets each pixel from its own old value alone, so
        what lies outside the window on the canvas does not matter).
        ``tests/test_render_cache.py`` holds the cases.
        """
        w, h = self.size
        kept = self._canvas.get(ch)
        if kept is None:
            shape = (h, w, ch) if ch == 3 else (h, w)
            kept = self._canvas[ch] = (np.empty(shape, np.uint8), np.empty((h, w), np.uint8))
        canvas, mask = kept
        win = (slice(y0, y0 + hh), slice(x0, x0 + ww))
        canvas[win] = self._background(camera, ch, step)[win]
        mask[win] = 0
        gain = step * self.GAIN_STEP
        box = self._draw(camera, solids, canvas, mask, ch, gain, 0, 0, clip=(x0, y0, x0 + ww, y0 + hh))
        if self._plates:
            draw_plates(camera, self._plates, solids, canvas, mask, ALBEDO, self.lamp, gain, self._vig, 0, 0)
        if box is not None:          # the grain, as _frame puts it, on the part of the wood's box in the window
            bx0, by0, bx1, by1 = max(box[0], x0), max(box[1], y0), min(box[2], x0 + ww), min(box[3], y0 + hh)
            if bx1 > bx0 and by1 > by0:
                grain = (slice(by0, by1), slice(bx0, bx1))
                part, m = canvas[grain], mask[grain]
                cv2.copyTo(cv2.multiply(part, self._grain[ch][grain], scale=1.0 / 128.0), m, part)
        return canvas[win].copy()

    def _clip(self, window) -> tuple[int, int, int, int]:
        w, h = self.size
        if window is None:
            return 0, 0, w, h
        try:
            x, y, ww, hh = (int(round(v)) for v in window)
        except (TypeError, ValueError):
            raise ValueError(f"a window is (x, y, w, h), not {window!r}") from None
        x1, y1 = min(max(x + ww, 0), w), min(max(y + hh, 0), h)
        x, y = min(max(x, 0), w), min(max(y, 0), h)
        if x1 - x < 1 or y1 - y < 1:
            raise ValueError(f"window {window!r} lies outside the {w}x{h} image")
        return x, y, x1 - x, y1 - y

    def _vignette_at(self, polys: np.ndarray, x0: int, y0: int) -> np.ndarray:
        """The vignetting factor at each polygon's centroid (polys in fixed-point window pixels)."""
        h, w = self._vig.shape
        # the corners' integer sum over (k · 2**_SHIFT): the mean's value to the bit (both exact, then one rounding)
        c = np.rint(polys.sum(axis=1) / (polys.shape[1] * _ONE)).astype(np.int64)
        c += (x0, y0)
        np.maximum(c, 0, out=c)
        np.minimum(c, (w - 1, h - 1), out=c)
        return self._vig[c[:, 1], c[:, 0]]

    @staticmethod
    def _pressing_candidates(vfc: np.ndarray, vi: np.ndarray, ctr: np.ndarray, half: np.ndarray,
                             reach: tuple[np.ndarray, np.ndarray | None] | None = None):
        """The (face, box) pairs, as index arrays, that the pressed-face test must look at.

        A face of box i is pressed against box j when its corners, pushed
        ``_CONTACT`` out, all lie in j grown by ``_CONTACT / 2``; then the face
        centre lies within ``|half_j + _CONTACT / 2| + _CONTACT`` of j's centre
        (convexity and the triangle inequality), which rules out all but the
        touching neighbours before the exact test.  That bound is tighter than
        the bounding-sphere overlap for every box more than ``2 * _CONTACT``
        across (all the world's boxes), so the faces dropped are the same; a
        scene with a smaller box takes the bounding spheres.  *reach* is
        :func:`_pressing_reach` of *half* (the renderer keeps it per scene make-up).
        """
        radius, bound2 = _pressing_reach(half) if reach is None else reach
        d2 = (vfc ** 2).sum(1)[:, None] + (ctr ** 2).sum(1)[None, :] - 2.0 * vfc @ ctr.T            # m,n
        if bound2 is not None:
            near = d2 < bound2[None, :]
        else:
            near = d2 < (radius[vi][:, None] + radius[None, :]) ** 2
        near[np.arange(len(vi)), vi] = False
        return np.nonzero(near)

    def _draw(self, cam: PinholeCamera, solids, img: np.ndarray, mask: np.ndarray, ch: int,
              gain: float, x0: int, y0: int, clip: tuple[int, int, int, int] | None = None):
        """Shadows, then faces far to near; returns the bounding box (x0, y0, x1, y1) of the wood drawn, or None.

        With *clip* (x0, y0, x1, y1 in *img*'s pixels) only the polygons that
        can touch it are drawn.
        """
        n = len(solids)
        if n == 0:
            return None
        bounds = None if clip is None else _clip_bounds(clip)
        mats = np.array([s.pose.matrix for s in solids])                     # n,4,4
        rot, ctr = mats[:, :3, :3], mats[:, :3, 3]
        mat, is_wood, tone, half, local, reach = self._materials(solids)    # half: n,3; local: n,8,3
        corners = np.matmul(local, rot.transpose(0, 2, 1)) + ctr[:, None, :]
        cpos = cam.position
        lamp = self.lamp
        hh, ww = img.shape[:2]
        below = corners[:, :, 2].max(axis=1) < lamp.position[2] - 1.0
        nb = int(below.sum())
        pts = corners.reshape(-1, 3)
        if nb:
            pts = np.concatenate([pts, lamp.shadow_of(corners[below].reshape(-1, 3))])
        uv_all = cam.project_fast(pts)                                      # one projection for all
        uv = uv_all[: 8 * n].reshape(n, 8, 2)
        # --- cast shadows on the table (only from what stands below the lamp)
        if nb:
            suv = uv_all[8 * n:].reshape(nb, 8, 2)
            seen = np.isfinite(suv).reshape(nb, 16).all(axis=1)        # every coordinate of its 8 corners
            seen[seen] &= _inside(suv[seen], ww, hh)
            if seen.any():
                fixed = (suv[seen] * _ONE).astype(np.int32)
                if bounds is not None:
                    fixed = fixed[_touching(fixed, bounds)]
                cols = (self._shadow_albedo[ch][None, :] * (gain * self._vignette_at(fixed, x0, y0))[:, None]).tolist()
                for poly, col in zip(fixed, cols):
                    cv2.fillConvexPoly(img, cv2.convexHull(poly), col, cv2.LINE_AA, _SHIFT)
        # --- faces
        normals = rot[:, :, _FACE_AXIS].transpose(0, 2, 1) * _FACE_SIGN[None, :, None]     # n,6,3
        fc = ctr[:, None, :] + normals * half[:, _FACE_AXIS, None]                             # n,6,3
        facing = np.einsum("nfk,nfk->nf", cpos - fc, normals) > 1e-9
        ok = np.isfinite(uv).reshape(n, 16).all(axis=1)
        facing &= ok[:, None]
        vi, vf = np.nonzero(facing)
        if len(vi) == 0:
            return None
        # drop faces pressed against another box (inside a part, a fingertip under its finger, a part
        # on the table): every corner, pushed 1 mm out along the normal, lies inside that other box
        r, c = self._pressing_candidates(fc[vi, vf], vi, ctr, half, reach)
        if len(r):
            pushed = corners[vi[r][:, None], _FACES[vf[r]]] + normals[vi[r], vf[r]][:, None, :] * _CONTACT   # p,4,3
            local = np.matmul(pushed - ctr[c][:, None, :], rot[c])                                        # p,4,3
            pressed = (np.abs(local) <= half[c][:, None, :] + _CONTACT / 2).all(axis=(1, 2))
            if pressed.any():
                keep = np.ones(len(vi), bool)
                keep[r[pressed]] = False
                vi, vf = vi[keep], vf[keep]
        d = fc[vi, vf] - cpos
        order = np.argsort(-np.einsum("ik,ik->i", d, d), kind="stable")
        vi, vf = vi[order], vf[order]
        polys = uv[vi[:, None], _FACES[vf]]                                                 # m,4,2
        seen = _inside(polys, ww, hh)
        polys, seen = polys[seen], np.nonzero(seen)[0]
        shares = None
        if self.sensor.exact:
            # a small box in front of a big face (sim.depth_order); faces no bigger than they are (sim.outline)
            perm = repair_order(vi[seen], polys, corners, rot, ctr, half, cpos, uv)
            polys, seen = polys[perm], seen[perm]
            polys, shares = inset(polys)
            keep = shares >= MIN_SHARE
            polys, seen, shares = polys[keep], seen[keep], shares[keep]
        vi, vf, polys = vi[seen], vf[seen], np.rint(polys * _ONE).astype(np.int32)
        if bounds is not None and len(vi):        # a window: only what can touch it (after the order is settled)
            near = _touching(polys, bounds)
            vi, vf, polys = vi[near], vf[near], polys[near]
            if shares is not None:
                shares = shares[near]
        if len(vi) == 0:
            return None
        self.faces_drawn = len(vi)
        light = lamp.light(fc[vi, vf], normals[vi, vf]) * gain * self._vignette_at(polys, x0, y0)
        albedo = (_ALBEDO_GREY if ch == 1 else _ALBEDO_BGR)[mat[vi]]
        cols = (albedo * (light * tone[vi])[:, None]).tolist()
        woods = is_wood[vi]
        sh = shares.tolist() if shares is not None else None    # a thin face's share (sim.outline)
        if not woods.any():
            if sh is None:
                for poly, col in zip(polys, cols):
                    cv2.fillConvexPoly(img, poly, col, cv2.LINE_AA, _SHIFT)
            else:
                for poly, col, a in zip(polys, cols, sh):
                    fill(img, poly, col, a, _SHIFT)
            return None
        first = int(np.argmax(woods))
        wp = polys[woods]
        lo = np.maximum(wp.min(axis=(0, 1)) // (1 << _SHIFT) - 1, 0)
        hi = np.minimum(wp.max(axis=(0, 1)) // (1 << _SHIFT) + 2, (ww, hh))
        flags = np.where(woods, 255, 0).tolist()
        if sh is None:          # the plain fill (sim.outline.fill with a share of 1), without its call
            for poly, col in zip(polys[:first], cols[:first]):
                cv2.fillConvexPoly(img, poly, col, cv2.LINE_AA, _SHIFT)
            for poly, col, flag in zip(polys[first:], cols[first:], flags[first:]):
                cv2.fillConvexPoly(img, poly, col, cv2.LINE_AA, _SHIFT)
                cv2.fillConvexPoly(mask, poly, flag, cv2.LINE_8, _SHIFT)
        else:
            for poly, col, a in zip(polys[:first], cols[:first], sh[:first]):
                fill(img, poly, col, a, _SHIFT)
            for poly, col, flag, a in zip(polys[first:], cols[first:], flags[first:], sh[first:]):
                fill(img, poly, col, a, _SHIFT)
                cv2.fillConvexPoly(mask, poly, flag, cv2.LINE_8, _SHIFT)
        if (hi <= lo).any():
            return None
        return int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1])

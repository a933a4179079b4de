"""One simulated run, as ``somass run`` needs it: the built cell, its recorder, its score.

``somass/run/`` (the plan side) never imports ``sim``; the CLI hands it
:func:`open_session`, which builds the cell for the seed and returns a
:class:`Session`: the devices for the modules, and — for the user, never for
a module — the score against the target, the world's events and the overview
camera's frames.

The video is written to the path it is given, as it is: the caller
(``somass.run``) gives a temporary path beside the user's file and renames
it into place when the run is over (``somass.atomic``), so a run that fails
half-way leaves the user's old video untouched.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sim.cell import SimCell, build
from sim.cellfile import CellError
from sim.score import Target, TargetError, score


class SessionError(ValueError):
    """A cell, target or output that cannot be used; the message names it."""


@dataclass
class Recorder:
    """A world actor that photographs the cell with the overview camera every ``1/fps`` simulated seconds."""

    camera: Any
    fps: float
    frames_dir: Path | None = None
    video_path: Path | None = None
    compose: Any = None   #: overview frame -> the frame recorded (chapter 6: the head's views beside it)
    count: int = 0
    _since: float = field(default=float("inf"))
    _writer: Any = None

    def step(self, dt: float) -> None:
        self._since += dt
        if self._since >= 1.0 / self.fps:
            self._since = 0.0
            self.shoot()

    def shoot(self) -> None:
        import cv2

        frame = self.camera.grab(colour=True)
        if self.compose is not None:
            frame = self.compose(frame)
        if self.frames_dir is not None:
            cv2.imwrite(str(self.frames_dir / f"frame_{self.count:05d}.png"), frame)
        if self.video_path is not None:
            if self._writer is None:
                self._writer = self._open_video(frame.shape[1], frame.shape[0])
            self._writer.write(frame)
        self.count += 1

    def _open_video(self, w: int, h: int):
        """H.264 (``avc1``, what every browser plays) where this OpenCV build can encode it, else MPEG-4
        Part 2 (``mp4v``), saying so on stderr: a video that silently will not play in a browser is a trap."""
        import os
        import sys

        import cv2

        # a failed avc1 probe is not an error: OpenCV and FFmpeg both print one to fd 2, so hush it for the probe
        sys.stderr.flush()
        saved, null = os.dup(2), os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 2)
        try:
            writer = cv2.VideoWriter(str(self.video_path), cv2.VideoWriter_fourcc(*"avc1"), self.fps, (w, h))
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            os.close(null)
        if writer.isOpened():
            return writer
        writer = cv2.VideoWriter(str(self.video_path), cv2.VideoWriter_fourcc(*"mp4v"), self.fps, (w, h))
        if not writer.isOpened():
            raise SessionError(f"{self.video_path}: error: OpenCV cannot write MP4 video here")
        print("warning: --video: this OpenCV build has no H.264 (avc1) encoder; fell back to MPEG-4 Part 2 "
              "(mp4v), which some browsers do not play", file=sys.stderr)
        return writer

    def close(self) -> None:
        if self._writer is not None:
            self._writer.release()
            self._writer = None
        if self.frames_dir is not None and self.count:
            import sys

            size = sum(p.stat().st_size for p in self.frames_dir.glob("frame_*.png"))
            print(f"warning: --frames wrote {self.count} PNG frames ({size / 1e6:.1f} MB) into {self.frames_dir}; "
                  f"--video makes one small file instead; a lower --fps fewer frames", file=sys.stderr)


@dataclass
class Session:
    cell: SimCell
    target: Target | None
    recorder: Recorder | None = None
    gaps: Any = None   #: chapter 6's cell: the reader of the gaps before release (sim.active_score.run_measures)

    @property
    def devices(self):
        return self.cell.devices

    def score(self) -> dict | None:
        """The assembly against the target (truth: for the user, never for a module)."""
        if self.target is None:
            return None
        return score(self.cell.world, self.target).as_dict()

    def measures(self) -> dict[str, float | None]:
        """Truth measured during the run beyond the score (chapter 6: the gap before release), for the user."""
        return self.gaps() if self.gaps is not None else {}

    def pieces(self) -> dict[str, str]:
        return {n: p.piece for n, p in self.cell.world.parts.items()}

    def events(self) -> list[dict]:
        return [{"time_s": round(float(e.time), 4), "kind": e.kind, "part": e.part,
                 "where": [round(float(v), 2) for v in e.where], "detail": e.detail}
                for e in self.cell.world.events]

    def close(self) -> None:
        if self.recorder is not None:
            if self.recorder.count == 0 or self.recorder._since > 0:
                self.recorder.shoot()  # the final state
            self.recorder.close()


def open_session(cell: str | None, seed: int, header: dict | None, shape_cells, frames: str | None,
                 video: str | None, fps: float, disturbance: tuple[float, float] | None = None,
                 faults: tuple[str, ...] | None = None) -> Session:
    """Build the cell for *seed*; the target comes from the plan's header, or *shape_cells* (which win).

    *disturbance* ``(± mm, ± degrees)`` overrides the cell file's ``[disturbance]``;
    *faults* are ``--fault`` specs injected into the built cell (:mod:`sim.faults`).
    """
    try:
        sc = build(cell, seed, disturbance=disturbance)
    except CellError as exc:
        raise SessionError(str(exc)) from None
    if faults:
        from sim.faults import apply, parse_all

        apply(sc, parse_all(faults), seed)  # a bad spec raises FaultError, a ValueError naming it
    target = None
    try:
        if shape_cells is not None:
            # the figure alone, but each part less the padding its plan gave it (a finger gap is 26 mm)
            fig: dict = {"figure": [list(c) for c in shape_cells]}
            if header is not None and "pads" in header:
                fig.update(pads=header["pads"], gap=header.get("gap", 0.0))
            target = Target.from_header(fig, sc.locations, sc.spec.cube)
        elif header is not None:
            target = Target.from_header(header, sc.locations, sc.spec.cube)
    except TargetError as exc:
        raise SessionError(f"error: {exc}") from None
    rec = None
    if frames or video:
        if sc.overview is None:
            raise SessionError("error: --frames/--video need the overview camera (sim.rig), which this cell lacks")
        if fps <= 0:
            raise SessionError("error: --fps must be positive")
        fdir = Path(frames) if frames else None
        if fdir is not None:
            if not fdir.absolute().parent.is_dir():  # as for every output: a missing parent is refused
                raise SessionError(f"{fdir}: error: no such directory: {fdir.absolute().parent}")
            try:
                fdir.mkdir(exist_ok=True)
            except OSError as exc:
                raise SessionError(f"{fdir}: error: cannot make the frames directory ({exc})") from None
        vpath = Path(video) if video else None
        if vpath is not None:
            if vpath.suffix.lower() != ".mp4":
                raise SessionError(f"{vpath}: error: the video must be an .mp4 file")
            if not vpath.resolve().parent.is_dir():
                raise SessionError(f"{vpath}: error: no such directory")
        from sim.active_video import head_views

        rec = Recorder(sc.overview, fps, fdir, vpath, compose=head_views(sc))
        sc.world.add_actor(rec)
    from sim.active_score import run_measures

    return Session(sc, target, rec, run_measures(sc))

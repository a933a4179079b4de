"""The RTX camera arm's landing error against the rotation it made (thesis §5.6).

Prints, over 40 seeds, the mean and largest distance between where the head
believes the camera is and where it really is after one pan, for small,
medium and large rotations.  The thesis: 2-4 mm accuracy, "as much as 10 mm"
after large rotations.  Run: ``python tests/benchmarks/bench_rtx.py``.
"""
from __future__ import annotations

import sys
from pathlib import Path


sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from test_rtx import _mean_error  # noqa: E402  (the test's own measurement, 40 seeds)


def main() -> None:
    print(f"{'rotation':>9} {'mean mm':>8} {'max mm':>7}   (40 seeds; thesis: 2-4 mm, up to 10 mm after large rotations)")
    for turn in (2.0, 45.0, 120.0):
        e = _mean_error(turn)
        print(f"{turn:8.0f}° {e.mean():8.2f} {e.max():7.2f}")


if __name__ == "__main__":
    main()

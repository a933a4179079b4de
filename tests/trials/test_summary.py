"""The summary's numbers: Wilson intervals against published values, quantiles, the failure taxonomy."""
from __future__ import annotations

import pytest

from somass.trials.db import Row
from somass.trials.outcome import PLAN, SCORE, assumption, outcome
from somass.trials.summary import quantile, summarise, taxonomy, wilson


@pytest.mark.parametrize("k, n, lo, hi", [
    # Newcombe (1998), "Two-sided confidence intervals for the single proportion", table I (method 3)
    (81, 263, 0.2553, 0.3662),
    (15, 148, 0.0624, 0.1605),
    (0, 20, 0.0, 0.1611),
    (1, 29, 0.0061, 0.1718),
    # 5 of 10 and 10 of 10, by the closed form (symmetric; the top at 1)
    (5, 10, 0.2366, 0.7634),
    (10, 10, 0.7225, 1.0),
])
def test_wilson_interval_matches_published_values(k, n, lo, hi):
    got = wilson(k, n)
    assert got == pytest.approx((lo, hi), abs=1e-4)


def test_wilson_of_no_trials_is_the_whole_range():
    assert wilson(0, 0) == (0.0, 1.0)


@pytest.mark.parametrize("values, q, expected", [
    ([3.0, 1.0, 2.0], 0.5, 2.0),
    ([1.0, 2.0, 3.0, 4.0], 0.5, 2.5),
    ([float(v) for v in range(1, 21)], 0.95, 19.05),     # numpy.percentile(range(1, 21), 95)
    ([], 0.5, None),
])
def test_quantile(values, q, expected):
    assert quantile(values, q) == (pytest.approx(expected) if expected is not None else None)


@pytest.mark.parametrize("message, expected", [
    ("the part was not under the fingers at the first snap (the jaw closed to 0.0 mm for a 30 mm cube)",
     "the part was not under the fingers at the first snap (the jaw closed to # mm for a # mm cube)"),
    ("did not converge in 12 moves (last 2.5 mm, -3e-1 deg)", "did not converge in # moves (last # mm, # deg)"),
    ("b4.get is 40 mm off", "b4.get is # mm off"),
])
def test_assumption_strips_free_numbers_only(message, expected):
    assert assumption(message) == expected


@pytest.mark.parametrize("result, module, message", [
    ({"verified": False, "failed_line": 12, "error": "plans/chair.txt:12:1: zget: the part slipped", "parts": {}},
     "zget", "the part slipped"),
    ({"verified": False, "failed_line": 3, "error": "C:/x:y/p.txt:3:7: hand-move-above: did not converge", "parts": {}},
     "hand-move-above", "did not converge"),
    ({"verified": False, "failed_line": 4, "error": "p.txt:4:9: unknown variable 'q'", "parts": {}},
     PLAN, "unknown variable 'q'"),
    ({"verified": False, "error": None, "parts": {"b1": {}}, "reasons": ["b4 is 3.1 mm out of place"]},
     SCORE, "b4 is 3.1 mm out of place"),
    ({"verified": True, "error": None, "parts": {"b1": {}}}, None, None),
])
def test_outcome_reads_the_run_summary(result, module, message):
    o = outcome(result)
    assert (o.module, o.message) == (module, message)


def _row(seed, verified, module=None, message=None, sim=10.0):
    return Row("k", seed, "p", None, (), None, verified, None, module, message, sim, 1.0, {}, {}, float(seed))


def test_taxonomy_groups_by_module_and_assumption():
    rows = [_row(0, True), _row(1, False, "zget", "jaw closed to 0.0 mm"), _row(2, False, "zget", "jaw closed to 3.5 mm"),
            _row(3, False, "zput", "jaw closed to 0.0 mm"), _row(4, False, SCORE, "b4 is 3.1 mm out of place"),
            _row(5, False, "zget", "jaw closed to 1 mm"), _row(6, True)]
    groups = [g.as_dict() for g in taxonomy(rows)]
    assert groups == [
        {"module": "zget", "assumption": "jaw closed to # mm", "count": 3, "share": round(3 / 7, 4), "seeds": [1, 2, 5]},
        {"module": SCORE, "assumption": "b4 is # mm out of place",
         "count": 1, "share": round(1 / 7, 4), "seeds": [4]},
        {"module": "zput", "assumption": "jaw closed to # mm", "count": 1, "share": round(1 / 7, 4), "seeds": [3]},
    ]
    s = summarise(rows, db="x.sqlite", elapsed=7.0)
    assert (s["n"], s["verified"], s["rate"]) == (7, 2, round(2 / 7, 4))
    assert s["interval"] == [round(v, 4) for v in wilson(2, 7)]
    assert s["throughput_per_s"] == 1.0
    assert s["failures"] == groups


def test_progress_line_counts_rate_verified_and_eta():
    import io

    from somass.trials.progress import Progress

    p = Progress(10, stream=io.StringIO(), enabled=True)
    for v in (True, False, True, True):
        p.add(v)
    line = p.line(now=p._t0 + 2.0)
    assert "4/10" in line and " 2.00/s" in line and "verified 3/4" in line and "ETA     3 s" in line
    assert "\r" in p.stream.getvalue()
    quiet = Progress(3, stream=io.StringIO())         # not a terminal: draws nothing
    quiet.add(True)
    quiet.close()
    assert quiet.stream.getvalue() == ""

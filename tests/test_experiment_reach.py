"""somass experiment reach-accuracy (thesis §4.7, figure 4-14): table, JSON summary, CSV."""
import csv
import json

from click.testing import CliRunner

from somass.cli import cli
from somass.experiments.reach_accuracy import THESIS, Report, Trial, table

KEYS = {"mean_position_error_mm", "sd_position_error_mm", "mean_orientation_error_deg",
        "sd_orientation_error_deg", "mean_moves", "n", "failures"}


def test_json_last_line_holds_the_summary_and_csv_the_table(tmp_path):
    out = tmp_path / "t.csv"
    res = CliRunner().invoke(cli, ["experiment", "reach-accuracy", "-n", "2", "--seed", "3", "--json", "-o", str(out)])
    assert res.exit_code == 0, res.output
    lines = [ln for ln in res.output.splitlines() if ln.startswith("{")]
    summary = json.loads(lines[-1])
    assert KEYS <= set(summary)
    assert summary["n"] == 2 and summary["failures"] == 0
    # two trials are a smoke test, not the accuracy figure (that is -n 100, docs/reach.md); each is held to
    # 3 mm and 3°, above the thesis's mean + sd (2.10 + 0.91 mm, 2.02 + 1.41°).  Seed 3's second trial (the ell
    # 26° down, 12° off head-on) was 8.9° off while the chord past a gentle bend in its outline was taken
    # for its edge and the fingertips were turned parallel to it 40 mm above it (perspective); now 1.2°.
    assert summary["mean_position_error_mm"] < 3.0 and summary["mean_orientation_error_deg"] < 3.0
    rows = list(csv.DictReader(out.open()))
    assert all(float(r["error_mm"]) < 3.0 and abs(float(r["dr"])) < 3.0 for r in rows), rows
    assert [r["part"] for r in rows] == ["b1", "b2"]
    assert all(float(r["distance"]) >= 540 and float(r["distance"]) <= 600 for r in rows)


def test_bad_option_is_a_usage_error():
    res = CliRunner().invoke(cli, ["experiment", "reach-accuracy", "--max-rotation", "90"])
    assert res.exit_code == 2


def test_table_scores_like_the_thesis():
    """Figure 4-14's first two rows give its errors back (dx = actual - reached; |dr| modulo 90°)."""
    t1 = Trial(0, "b1", (723.46, 9.97, 6.60), (725.67, 9.97, 4.86))
    t2 = Trial(1, "b2", (698.16, 88.28, -9.87), (699.36, 88.68, -9.03))
    t3 = Trial(2, "b3", (0.0, 0.0, 44.0), (0.0, 0.0, -44.0))
    assert round(t1.dx, 2) == -2.21 and round(t1.dr, 2) == 1.74
    assert round(t2.position_error, 2) == round((1.20 ** 2 + 0.40 ** 2) ** 0.5, 2)
    assert round(t3.dr, 2) == -2.0
    rep = Report((t1, t2), 0, 15.0)
    s = rep.summary()
    assert s["n"] == 2 and s["failures"] == 0
    assert s["mean_position_error_mm"] == round((2.21 + (1.2 ** 2 + 0.4 ** 2) ** 0.5) / 2, 3)
    text = table(rep)
    assert f"{THESIS['mean_position_error_mm']:.2f}" in text and "-2.21" in text

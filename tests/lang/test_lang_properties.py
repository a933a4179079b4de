"""Property tests: whatever the text, the front end raises nothing but PlanError."""
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from somass.lang.check import check_bytes, check_text
from somass.lang.errors import Diagnostic, PlanError
from somass.lang.parser import parse

ROOT = Path(__file__).resolve().parents[2]
PLAN56 = (ROOT / "plans" / "plan56.txt").read_text().splitlines()

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

# Pieces of plan text, so random programs get past the lexer often.
TOKENS = st.sampled_from(["CALL", "zget", "zpcalc", "(", ")", ",", ":", "RZ", "RY", "TRANS", "SHIFT", "NULL",
                          "b4.get", "centre", "gap", "drop", "=", "==", "-", "+", "*", "/", "1", "0.5", "-1.5",
                          "IF", "THEN", "ELSE", "END", "WHILE", "DO", "FOR", "TO", "STEP", "SET", ".END",
                          ".PROGRAM", ";", "\n", " ", "\r\n", "\t", "é", "'", "@"])


def only_plan_errors(fn, *args):
    try:
        out = fn(*args)
    except PlanError as e:
        assert e.diagnostics and all(isinstance(d, Diagnostic) for d in e.diagnostics)
        for d in e.diagnostics:
            d.format()
        return
    if isinstance(out, list):
        for d in out:
            assert isinstance(d, Diagnostic) and d.span.line >= 1 and d.span.col >= 1
            d.format()


@SETTINGS
@given(st.text(max_size=300))
def test_random_text(text):
    only_plan_errors(parse, text, "r.txt")
    only_plan_errors(check_text, text, "r.txt")


@SETTINGS
@given(st.binary(max_size=300))
def test_random_bytes(data):
    only_plan_errors(check_bytes, data, "r.txt")


@SETTINGS
@given(st.lists(TOKENS, max_size=60).map(" ".join))
def test_random_token_soup(text):
    only_plan_errors(check_text, text, "r.txt")


@SETTINGS
@given(st.integers(0, len(PLAN56) - 1), st.integers(0, 200), st.sampled_from(["delete", "insert", "replace", "dup"]),
       st.text(min_size=1, max_size=3))
def test_mutated_plan56_lines(index, pos, op, piece):
    lines = list(PLAN56)
    line = lines[index]
    at = pos % (len(line) + 1)
    if op == "delete":
        line = line[:at] + line[at + 1:]
    elif op == "insert":
        line = line[:at] + piece + line[at:]
    elif op == "replace":
        line = line[:at] + piece + line[at + len(piece):]
    else:
        line = line + "\n" + line
    lines[index] = line
    only_plan_errors(check_text, "\n".join(lines), "m.txt")

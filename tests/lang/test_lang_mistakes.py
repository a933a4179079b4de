"""Every row of the known-mistakes table maps its examples to its own message (docs/architecture.md §10)."""
import pytest

from somass.lang.errors import PlanError
from somass.lang.mistakes import KNOWN_MISTAKES
from somass.lang.parser import parse

ROWS = [(msg, ex) for msg, exs in KNOWN_MISTAKES for ex in exs]


@pytest.mark.parametrize("message,example", ROWS, ids=[f"{m[:30]}|{e}" for m, e in ROWS])
def test_each_known_mistake_gets_its_message(message, example):
    with pytest.raises(PlanError) as ei:
        parse(example, "m.txt")
    assert ei.value.first.message == message


def test_messages_are_distinct():
    msgs = [m for m, _ in KNOWN_MISTAKES]
    assert len(msgs) == len(set(msgs))

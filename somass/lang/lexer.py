"""A faster basic lexer for the plan grammar, built from the grammar's own terminal definitions.

Lark's basic lexer spends several microseconds a token in Python; a
10,000-line plan has some 130,000 tokens (the parse benchmark wants
parse + check under 1 s).  This lexer compiles the *same* terminals
(``lexer_conf.terminals``) into one alternation and scans with
:meth:`re.Pattern.match` in a tight loop.  Semantics follow lark's basic
lexer for this grammar: a string terminal that is a keyword (it fully
matches ``NAME``) is not a separate alternative; a ``NAME`` that spells it
(case-insensitively for ``"…"i``) becomes that keyword, so ``call.me`` stays
one name.  Longer punctuation is tried first, regexes before strings.
"""
from __future__ import annotations

import re

from lark import Token
from lark.exceptions import UnexpectedCharacters
from lark.lexer import Lexer


class TooManyTokens(Exception):
    """A line has more tokens than the scan was allowed to collect (the limit, in ``limit``)."""

    def __init__(self, limit: int, column: int):
        super().__init__(f"more than {limit} tokens")
        self.limit, self.column = limit, column


class PlanLexer(Lexer):
    """``Lark(..., lexer=PlanLexer)``: yields lark Tokens with line/column positions."""

    def __init__(self, lexer_conf):
        terms = list(lexer_conf.terminals)
        self.ignore = frozenset(lexer_conf.ignore)
        name_re = next(t for t in terms if t.name == "NAME").pattern.to_regexp()
        name_full = re.compile(f"(?:{name_re})\\Z")
        self.keywords: dict[str, str] = {}
        regexes, strings = [], []
        for t in terms:
            p = t.pattern
            if p.type == "str":
                if name_full.match(p.value):
                    self.keywords[p.value.upper() if "i" in p.flags else p.value] = t.name
                    continue
                strings.append(t)
            else:
                regexes.append(t)
        self.case_insensitive = any("i" in t.pattern.flags for t in terms if t.pattern.type == "str")
        strings.sort(key=lambda t: -len(t.pattern.value))
        order = regexes + strings
        self.names = {f"t{i}": t.name for i, t in enumerate(order)}
        parts = [f"(?P<t{i}>{t.pattern.to_regexp()})" for i, t in enumerate(order)]
        self.scanner = re.compile("|".join(parts))

    def scan(self, text: str, line_no: int = 1, limit: int | None = None) -> list[tuple[str, str, int, int, int]]:
        """The tokens of one line as (type, value, line, column, end column) tuples: the parser's fast path.

        Raises ``UnexpectedCharacters`` (with line 1: positions are relative to the line), and
        :class:`TooManyTokens` as soon as more than *limit* tokens are found, so a hostile line
        costs no more than the limit.
        """
        cap = limit if limit is not None else -1
        match = self.scanner.match
        names, ignore, keywords = self.names, self.ignore, self.keywords
        out = []
        pos, n = 0, len(text)
        while pos < n:
            m = match(text, pos)
            if m is None or m.end() == pos:
                raise UnexpectedCharacters(text, pos, 1, pos + 1, allowed=None)
            kind = names[m.lastgroup]
            end = m.end()
            if kind not in ignore:
                value = m.group()
                if kind == "NAME":
                    kind = keywords.get(value.upper(), "NAME")
                out.append((kind, value, line_no, pos + 1, end + 1))
                if len(out) == cap + 1:
                    raise TooManyTokens(cap, pos + 1)
            pos = end
        return out

    def lex(self, data):
        text = data if isinstance(data, str) else data.text
        match = self.scanner.match
        names, ignore, keywords = self.names, self.ignore, self.keywords
        pos, line, line_start, n = 0, 1, 0, len(text)
        while pos < n:
            m = match(text, pos)
            if m is None or m.end() == pos:
                raise UnexpectedCharacters(text, pos, line, pos - line_start + 1, allowed=None)
            kind = names[m.lastgroup]
            end = m.end()
            if kind not in ignore:
                value = m.group()
                if kind == "NAME":
                    kind = keywords.get(value.upper(), "NAME")
                col = pos - line_start + 1
                if kind == "_NL":  # as lark counts it: a newline ends at column 1 of the next line
                    yield Token(kind, value, pos, line, col, line + 1, 1, end)
                else:
                    yield Token(kind, value, pos, line, col, line, col + end - pos, end)
            if kind == "_NL":
                line += 1
                line_start = end
            pos = end

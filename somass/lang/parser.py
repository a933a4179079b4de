"""Parse plan text into the AST (docs/architecture.md §4; thesis figure 4-5).

Lark with ``parser="lalr"``, the basic lexer and ``propagate_positions``.  The
grammar (``grammar/plan.lark``, shipped as package ``somass.grammar``) reads
single lines; this module pairs ``IF/ELSE/END``, ``WHILE/END`` and
``FOR/END`` into blocks.  The whole text is parsed in one go first (fast);
only when that fails is it re-parsed line by line, so that several syntax
errors are reported at once.  The tree is turned into frozen dataclasses
after parsing, with an explicit depth limit, so a thousand-deep parenthesis
is an error message rather than a ``RecursionError``.
"""
from __future__ import annotations

import bisect
import contextlib
import functools
import gc
import math
import re
from dataclasses import dataclass
from importlib import resources

from lark import Lark, Token
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from somass.lang import ast
from somass.lang.lexer import PlanLexer, TooManyTokens
from somass.lang.errors import Diagnostic, PlanError, Span
from somass.lang.limits import (MAX_ARGS, MAX_BLOCK_DEPTH, MAX_DIAGNOSTICS, MAX_EXPR_DEPTH, MAX_LINE_TOKENS, MAX_NAME_LENGTH,
                                MAX_NUMBER_LENGTH, MAX_PLAN_LINES)
from somass.lang.mistakes import KNOWN_MISTAKES

#: Deepest expression nesting accepted (parentheses, unary signs, operator chains); see limits.
MAX_DEPTH = MAX_EXPR_DEPTH

#: Words the lexer reserves (they cannot be names).
KEYWORDS = ("CALL", "SET", "IF", "THEN", "ELSE", "END", "WHILE", "DO", "FOR", "TO", "STEP", "AND", "OR", "NOT")


@functools.cache
def grammar_text() -> str:
    """The grammar, read from the installed package data (works from a wheel as well as a checkout)."""
    return (resources.files("somass.grammar") / "plan.lark").read_text(encoding="utf-8")


@functools.cache
def _lark() -> Lark:
    return Lark(grammar_text(), parser="lalr", lexer=PlanLexer, propagate_positions=True,
                start=["start", "line"], maybe_placeholders=True)


# --- line items (before blocks are paired) -----------------------------------
@dataclass(frozen=True)
class _IfHead:
    cond: ast.Cond
    span: Span


@dataclass(frozen=True)
class _Else:
    span: Span


@dataclass(frozen=True)
class _End:
    span: Span


@dataclass(frozen=True)
class _WhileHead:
    cond: ast.Cond
    span: Span


@dataclass(frozen=True)
class _ForHead:
    var: ast.Var
    start: ast.Expr
    stop: ast.Expr
    step: ast.Expr | None
    span: Span


@dataclass(frozen=True)
class _ProgramHead:
    name: str
    params: tuple[ast.Var, ...]
    span: Span


@dataclass(frozen=True)
class _EndProgram:
    span: Span


class _Bad(Exception):
    """A problem found while building the AST of one line."""

    def __init__(self, span: Span, message: str):
        super().__init__(message)
        self.span, self.message = span, message


# --- tree → skeleton → AST -------------------------------------------------------
# LALR parsing is deterministic on token *types*: two lines whose tokens have
# the same types get trees of the same shape.  So each distinct shape is
# parsed by lark once and kept as a *skeleton* — the tree with every leaf
# replaced by the index of its token in the line — and the AST of any line of
# that shape is built from the skeleton and the line's own tokens.  A plan
# has few shapes (plan56 has about a dozen), so lark runs a few dozen times
# rather than once per token; this is what brings a 10,000-line plan under
# a second.  Node: (rule, first token index, last token index, children),
# a child being a node, a token index, or None.

def _skeleton(tree, tokens, depth: int = 0):
    """The skeleton of a lark tree over the line's *tokens* (scan tuples; positions relative to the line).

    Token positions are found by bisection in the (sorted) token starts, so
    building the skeleton costs O(n log n) in the line's tokens, not O(n²).
    """
    if depth > MAX_DEPTH + 20:
        raise _Bad(Span.at(tokens[0][2], 1), f"expression nested too deeply (more than {MAX_DEPTH} levels)")
    starts = [t[3] - 1 for t in tokens]
    by_start = {p: i for i, p in enumerate(starts)}
    return _skel(tree, by_start, starts, depth)


def _skel(node, by_start, starts, depth):
    if node is None:
        return None
    if isinstance(node, Token):
        return by_start[node.start_pos]
    if depth > MAX_DEPTH + 20:
        raise _TooDeep()
    kids = tuple(_skel(c, by_start, starts, depth + 1) for c in node.children)
    m = node.meta
    if getattr(m, "empty", True):
        return (node.data, 0, 0, kids)
    first = by_start[m.start_pos]
    last = bisect.bisect_left(starts, m.end_pos) - 1  # the last token starting before the node's end
    return (node.data, first, last, kids)


class _TooDeep(Exception):
    pass


class _Builder:
    """Turns skeletons plus a line's tokens into AST nodes.  Unknown rules fail loudly (docs/architecture.md §4)."""

    def __init__(self, tokens):
        self.toks = tokens  # (type, value, line, col, end_col)

    def span(self, node) -> Span:
        if isinstance(node, int):
            t = self.toks[node]
            return Span(t[2], t[3], t[2], t[4])
        a, b = self.toks[node[1]], self.toks[node[2]]
        return Span(a[2], a[3], b[2], b[4])

    def text(self, i: int) -> str:
        return self.toks[i][1]

    def line(self, node):
        if node[0] != "line":
            raise AssertionError(f"unexpected node {node[0]!r}")
        kids = node[3]
        if not kids or kids[0] is None:
            return None
        return self.stmt(kids[0])

    def stmt(self, t):
        k, c = t[0], t[3]
        sp = self.span(t)
        if k == "call":
            args = self.args(c[1]) if c[1] is not None else ()
            return ast.Call(self.text(c[0]), args, sp, self.span(c[0]))
        if k in ("assign", "set"):
            return ast.Assign(ast.Var(self.text(c[0]), self.span(c[0])), self.expr(c[1], 0), sp, set=(k == "set"))
        if k == "if_head":
            return _IfHead(self.expr(c[0], 0), sp)
        if k == "while_head":
            return _WhileHead(self.expr(c[0], 0), sp)
        if k == "else_line":
            return _Else(sp)
        if k == "end_line":
            return _End(sp)
        if k == "for_head":
            step = self.expr(c[3], 0) if c[3] is not None else None
            return _ForHead(ast.Var(self.text(c[0]), self.span(c[0])), self.expr(c[1], 0), self.expr(c[2], 0), step, sp)
        if k == "program":
            params: tuple[ast.Var, ...] = ()
            if c[1] is not None:
                params = tuple(ast.Var(self.text(p), self.span(p)) for p in c[1][3])
            return _ProgramHead(self.text(c[0]), params, sp)
        if k == "end_program":
            return _EndProgram(sp)
        raise AssertionError(f"unknown statement node {k!r}")

    def args(self, t, depth: int = 1) -> tuple[ast.Expr, ...]:
        if t[0] != "args":
            raise AssertionError(f"unexpected node {t[0]!r}")
        if len(t[3]) > MAX_ARGS:
            raise _Bad(self.span(t[3][MAX_ARGS]), f"too many arguments ({len(t[3])}; a call takes at most {MAX_ARGS})")
        return tuple(self.expr(a, depth) for a in t[3])

    _BIN = {"compose": ":", "add": "+", "sub": "-", "mul": "*", "div": "/"}

    def expr(self, t, depth: int):
        if isinstance(t, int):
            raise AssertionError(f"unexpected token {self.toks[t][0]}")
        if depth > MAX_DEPTH:
            raise _Bad(self.span(t), f"expression nested too deeply (more than {MAX_DEPTH} levels)")
        k, c = t[0], t[3]
        sp = self.span(t)
        if k == "number":
            v = float(self.text(c[0]))
            if not math.isfinite(v):
                raise _Bad(sp, f"number {self.text(c[0])!r} is too large")
            return ast.Num(v, sp)
        if k == "var":
            return ast.Var(self.text(c[0]), sp)
        if k == "func":
            args = self.args(c[1], depth + 1) if c[1] is not None else ()
            return ast.Func(self.text(c[0]), args, sp, self.span(c[0]))
        if k in self._BIN:
            return ast.BinOp(self._BIN[k], self.expr(c[0], depth + 1), self.expr(c[1], depth + 1), sp)
        if k in ("neg", "pos"):
            return ast.Unary("-" if k == "neg" else "+", self.expr(c[0], depth + 1), sp)
        if k == "compare":
            return ast.Compare(self.text(c[1]), self.expr(c[0], depth + 1), self.expr(c[2], depth + 1), sp)
        if k in ("and_", "or_"):
            return ast.BoolOp(k[:-1].upper(), self.expr(c[0], depth + 1), self.expr(c[1], depth + 1), sp)
        if k == "not_":
            return ast.Not(self.expr(c[0], depth + 1), sp)
        raise AssertionError(f"unknown expression node {k!r}")


# --- syntax error messages -------------------------------------------------------
def _describe(tok: Token) -> str:
    if tok.type == "$END" or not tok:
        return "end of line"
    if tok.type == "_NL":
        return "end of line"
    if tok.type == "NAME":
        return f"name '{tok}'"
    if tok.type == "NUMBER":
        return f"number {tok}"
    if tok.type.upper() in KEYWORDS or tok.type in ("__ANON_0",):
        return f"keyword '{tok}'"
    return f"'{tok}'"


def _expected(names) -> str:
    lark = _lark()
    shown = []
    for n in sorted(names):
        if n == "_NL" or n == "$END":
            shown.append("end of line")
            continue
        if n == "NAME":
            shown.append("a name")
            continue
        if n == "NUMBER":
            shown.append("a number")
            continue
        try:
            term = lark.get_terminal(n)
        except KeyError:
            shown.append(n)
            continue
        shown.append(f"'{term.pattern.value}'" if term.pattern.type == "str" else n.lower())
    uniq = sorted(set(shown))
    if len(uniq) > 6:
        return ", ".join(uniq[:6]) + ", …"
    return ", ".join(uniq)


@functools.cache
def _keyword_types() -> frozenset[str]:
    return frozenset(t.name for t in _lark().terminals
                     if t.pattern.type == "str" and t.pattern.value.upper().lstrip(".") in KEYWORDS)


def _syntax_message(e: UnexpectedInput) -> tuple[int, int, int, str]:
    """(line, col, width, message) of a syntax error in a single-line parse."""
    if isinstance(e, UnexpectedCharacters):
        ch = e.char
        if ch in "'\"":
            msg = "strings are not part of the plan language"
        elif ch == "=" :
            msg = "unexpected '='"
        else:
            msg = f"unexpected character {ch!r}"
        return e.line, e.column, 1, msg
    if isinstance(e, UnexpectedEOF):
        return 1, 1, 1, "unexpected end of line"
    assert isinstance(e, UnexpectedToken)
    tok = e.token
    line = tok.line if tok.line is not None else 1
    col = tok.column if tok.column is not None else 1
    width = max(1, len(str(tok))) if tok.type not in ("_NL", "$END") else 1
    if tok.type in _keyword_types() and "NAME" in e.expected:
        return line, col, width, f"'{tok}' is a reserved word and cannot be used as a name"
    label = _match_known_mistake(e)
    if label:
        return line, col, width, label
    return line, col, width, f"unexpected {_describe(tok)}; expected {_expected(e.expected)}"


@functools.cache
def _example_errors() -> tuple:
    """(message, parser state, accepted terminals, token type, token text) of every known mistake, parsed once."""
    out = []
    for msg, exs in KNOWN_MISTAKES:
        for ex in exs:
            try:
                _lark().parse(ex + "\n", start="line")
            except UnexpectedToken as ut:
                out.append((msg, ut.state, ut.accepts, ut.token.type, str(ut.token)))
            except UnexpectedInput:
                continue
    return tuple(out)


def _match_known_mistake(e: UnexpectedToken) -> str | None:
    """The known mistake whose parser state matches *e*'s (lark's ``match_examples`` rule).

    Same state and same accepted terminals; an exact token match wins, then a
    token-type match, then the first state match.  (Written out rather than
    calling ``UnexpectedInput.match_examples``: lark 1.3.1 raises a TypeError
    in its debug logging when two examples share a state but not their
    accepts, and re-parses every example on every error.)
    """
    by_type = by_state = None
    for msg, state, accepts, ttype, text in _example_errors():
        if state != e.state or accepts != e.accepts:
            continue
        if ttype == e.token.type and text == str(e.token):
            return msg
        if ttype == e.token.type and by_type is None:
            by_type = msg
        if by_state is None:
            by_state = msg
    return by_type or by_state


# --- the entry point ---------------------------------------------------------------
_RESERVED_TARGET = re.compile(r"^\s*(SET\s+)?([A-Za-z_]\w*)\s*=(?!=)", re.IGNORECASE)


def _paren_depth(src: str) -> int:
    depth = deepest = 0
    for ch in src.split(";", 1)[0]:
        if ch == "(":
            depth += 1
            deepest = max(deepest, depth)
        elif ch == ")":
            depth -= 1
    return deepest


def split_lines(text: str) -> list[str]:
    """The plan's physical lines: CRLF and lone CR read as newlines, a missing final newline is fine."""
    text = text.replace("\r\n", "\n").replace("\r", "\n")
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return lines


@contextlib.contextmanager
def _no_cycle_collection():
    """Pause Python's cyclic garbage collector while the tree is built.

    A plan's tree is hundreds of thousands of small acyclic objects, and the
    collector's passes over the growing heap made parsing a 1 MiB plan 2.5
    times slower than linear (10 s against 4 s).  Nothing built here forms a
    cycle that must be freed early; the collector resumes afterwards.
    """
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def parse(text: str, path: str = "<plan>") -> ast.Program:
    """Parse a whole plan.  Raises :class:`PlanError` carrying every syntax and block error found."""
    with _no_cycle_collection():
        return _parse(text, path)


def _parse(text: str, path: str) -> ast.Program:
    lines = split_lines(text)
    diags: list[Diagnostic] = []

    def diag(span: Span, msg: str) -> None:
        if len(diags) > MAX_DIAGNOSTICS:
            return
        if len(diags) == MAX_DIAGNOSTICS:
            msg = f"too many problems: parsing stopped after {MAX_DIAGNOSTICS}"
        src = lines[span.line - 1] if 0 < span.line <= len(lines) else ""
        diags.append(Diagnostic(path, span, msg, src))

    items: list = []
    shapes = _shapes()
    scan = _scanner().scan
    if len(lines) > MAX_PLAN_LINES:
        diag(Span.at(MAX_PLAN_LINES + 1, 1), f"too many lines ({len(lines)}; a plan is at most {MAX_PLAN_LINES} lines)")
        raise PlanError(diags)
    for i, src in enumerate(lines, start=1):
        if len(diags) > MAX_DIAGNOSTICS:
            break
        if src.count("(") > MAX_DEPTH and _paren_depth(src) > MAX_DEPTH:
            diag(Span.at(i, 1, len(src)), f"parentheses nested too deeply (more than {MAX_DEPTH} levels)")
            continue
        try:
            tokens = scan(src + "\n", i, MAX_LINE_TOKENS + 1)  # + 1: the line's newline token
        except UnexpectedCharacters as e:
            _report_line(src, i, diag, e)
            continue
        except TooManyTokens as e:
            diag(Span.at(i, e.column), f"too many tokens on one line (a line has at most {MAX_LINE_TOKENS})")
            continue
        long = _too_long(tokens)
        if long is not None:
            diag(*long)
            continue
        sig = tuple(t[0] for t in tokens)
        skel = shapes.get(sig)
        if skel is None:
            try:
                tree = _lark().parse(src + "\n", start="line")
            except UnexpectedInput as e:
                _report_line(src, i, diag, e)
                continue
            try:
                skel = _skeleton(tree, tokens)
            except (_TooDeep, RecursionError):
                diag(Span.at(i, 1, len(src)), f"expression nested too deeply (more than {MAX_DEPTH} levels)")
                continue
            except _Bad as bad:
                diag(bad.span, bad.message)
                continue
            _keep_shape(shapes, sig, skel)
        try:
            item = _Builder(tokens).line(skel)
        except _Bad as bad:
            diag(bad.span, bad.message)
            continue
        if item is not None:
            items.append(item)
    program = _blocks(items, lines, path, diag)
    if diags:
        diags.sort(key=lambda d: (d.span.line, d.span.col))
        raise PlanError(diags)
    return program


#: Shapes kept (bounded, so hostile input cannot grow the cache without limit).
_MAX_SHAPES = 4096
#: Tokens the kept shapes may have in all (each costs a node or so of memory): the cache stays
#: under ~50 MB whatever the input, and a long line that repeats is still parsed by lark once.
_MAX_SHAPE_TOKENS = 250_000


def _keep_shape(shapes: dict, sig: tuple, skel) -> None:
    """Keep *skel* for lines of token types *sig*, while the cache is within its bounds."""
    used = shapes.get(_TOKENS_KEPT, 0)
    if len(shapes) <= _MAX_SHAPES and used + len(sig) <= _MAX_SHAPE_TOKENS:
        shapes[sig] = skel
        shapes[_TOKENS_KEPT] = used + len(sig)


#: The cache's own entry: how many tokens its shapes hold (not a tuple, so no line's signature).
_TOKENS_KEPT = "tokens kept"


def _too_long(tokens) -> tuple[Span, str] | None:
    """A name or number longer than its limit, as (span, message), or None."""
    for kind, value, line, col, end in tokens:
        if kind == "NAME" and len(value) > MAX_NAME_LENGTH:
            return (Span(line, col, line, col + MAX_NAME_LENGTH),
                    f"name too long ({len(value)} characters; a name has at most {MAX_NAME_LENGTH})")
        if kind == "NUMBER" and len(value) > MAX_NUMBER_LENGTH:
            return (Span(line, col, line, col + MAX_NUMBER_LENGTH),
                    f"number too long ({len(value)} characters; a number has at most {MAX_NUMBER_LENGTH})")
    return None


@functools.cache
def _shapes() -> dict:
    return {}


@functools.cache
def _scanner():
    return PlanLexer(_lark().lexer_conf)


def _report_line(src: str, i: int, diag, e: UnexpectedInput) -> None:
    """Report one line's syntax error, with the friendliest message we have."""
    reserved = _RESERVED_TARGET.match(src)
    if reserved and reserved.group(2).upper() in KEYWORDS:
        word = reserved.group(2)
        diag(Span.at(i, reserved.start(2) + 1, len(word)), f"'{word}' is a reserved word and cannot be used as a name")
        return
    ln, col, width, msg = _syntax_message(e)
    diag(Span.at(i + ln - 1, col, width), msg)


def _blocks(items: list, lines: list[str], path: str, diag) -> ast.Program:
    """Pair block openers with END; check the header comes first and ``.END`` comes last."""
    name: str | None = None
    params: tuple[ast.Var, ...] = ()
    end: Span | None = None
    # Each frame: (opener item, statements so far, else-statements or None)
    stack: list[list] = [[None, [], None]]
    seen_stmt = False
    for it in items:
        if end is not None and not isinstance(it, _EndProgram):
            diag(it.span, f"'.END' must come last, but this line follows it (line {end.line})")
            continue
        if isinstance(it, _ProgramHead):
            if seen_stmt or name is not None:
                diag(it.span, "'.PROGRAM' must be the first statement of the plan")
            else:
                name, params = it.name, it.params
            continue
        seen_stmt = True
        frame = stack[-1]
        target = frame[2] if frame[2] is not None else frame[1]
        if isinstance(it, _EndProgram):
            if end is not None:
                diag(it.span, f"a second '.END' (the first is on line {end.line})")
                continue
            while len(stack) > 1:
                opener = stack.pop()[0]
                diag(opener.span, f"{_opener_word(opener)} is never closed with END before '.END' (line {it.span.line})")
            end = it.span
        elif isinstance(it, (_IfHead, _WhileHead, _ForHead)):
            if len(stack) == MAX_BLOCK_DEPTH + 1:  # reported once, at the first opener past the limit
                diag(it.span, f"blocks nested too deeply ({_opener_word(it)} inside {MAX_BLOCK_DEPTH} levels "
                              f"of IF, WHILE and FOR; at most {MAX_BLOCK_DEPTH})")
            stack.append([it, [], None])
        elif isinstance(it, _Else):
            if not isinstance(frame[0], _IfHead):
                diag(it.span, "ELSE without a matching IF")
            elif frame[2] is not None:
                diag(it.span, "a second ELSE in the same IF")
            else:
                frame[2] = []
        elif isinstance(it, _End):
            if len(stack) == 1:
                diag(it.span, "END without a matching IF, WHILE or FOR")
                continue
            opener, body, orelse = stack.pop()
            sp = Span(opener.span.line, opener.span.col, it.span.end_line, it.span.end_col)
            if isinstance(opener, _IfHead):
                node = ast.If(opener.cond, tuple(body), tuple(orelse or ()), sp)
            elif isinstance(opener, _WhileHead):
                node = ast.While(opener.cond, tuple(body), sp)
            else:
                node = ast.For(opener.var, opener.start, opener.stop, opener.step, tuple(body), sp)
            top = stack[-1]
            (top[2] if top[2] is not None else top[1]).append(node)
        else:
            target.append(it)
    while len(stack) > 1:
        opener = stack.pop()[0]
        diag(opener.span, f"{_opener_word(opener)} is never closed with END")
    n = max(len(lines), 1)
    return ast.Program(name, params, tuple(stack[0][1]), Span(1, 1, n, 1), path, end)


def _opener_word(it) -> str:
    return {"_IfHead": "IF", "_WhileHead": "WHILE", "_ForHead": "FOR"}[type(it).__name__]

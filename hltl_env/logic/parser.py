"""Parser for LTL formulas in Spot's syntax (lark, LALR, contextual lexer).

Grammar, lowest precedence first (as in Spot's ``parsetl.yy``)::

    a -> b, a <-> b        right-associative, one level
    a | b, a || b
    a xor b
    a & b, a && b
    a U b, a R b, a W b, a M b      right-associative
    !a  X a  X[!] a  WX a  N a  F a  <> a  G a  [] a      prefix, bind tightest
    true 1 false 0 atom "quoted atom" (formula)

So ``F a U b`` is ``(F a) U b`` and ``!a & b`` is ``(!a) & b``, as in Spot.

Lexing decisions (Spot's lexer, ``scantl.ll``, is the reference):

* Atoms are ``[a-z_][a-zA-Z0-9_]*`` or double-quoted (``\\`` escapes the next character).
  Because an unquoted atom cannot start with an upper-case letter, ``Xa``, ``Fa``, ``GFa``,
  ``F_x`` lex as operators applied to an atom (``X a``, ``F a``, ``G F a``, ``F _x``) -- exactly
  what Spot does. ``aUb`` is one atom (longest match), again as in Spot; write ``a U b``.
* ``true``/``false``/``xor`` are keywords only as whole words: ``trueish`` and ``xorb`` are atoms.
* Spot reads ``F1``, ``G0``, ``X2b`` (operator letter + digit) as an atomic proposition, while
  the grammar above would read ``F 1``. That silent disagreement is refused with a ParseError;
  write ``F 1`` or ``"F1"``.
* ``WX`` and ``N`` (weak next) are our extensions; Spot would read them as atoms. The printer
  never emits them (weak next prints as ``!X !f``).
* Upper-case atoms such as Spot's ``Ua`` are not accepted unquoted (write ``"Ua"``).
"""

from __future__ import annotations

import functools
from typing import Any

import lark
from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from hltl_env.errors import ParseError
from hltl_env.logic import formula as fm
from hltl_env.logic.formula import Formula

#: Longest formula text ``parse`` accepts (characters); a 4000-term conjunction is ~40 000.
MAX_FORMULA_LENGTH = 100_000

_GRAMMAR = r"""
?start: impl

?impl: orx
     | orx _IMPLIES impl      -> implies
     | orx _EQUIV impl        -> equiv

?orx: xorx
    | xorx (_OR xorx)+        -> or_

?xorx: andx
     | xorx _XOR andx         -> xor

?andx: binx
     | binx (_AND binx)+      -> and_

?binx: unary
     | unary _UNTIL binx      -> until
     | unary _RELEASE binx    -> release
     | unary _WUNTIL binx     -> wuntil
     | unary _MRELEASE binx   -> mrelease

?unary: primary
      | _NOT unary            -> not_
      | _NEXT unary           -> next_
      | _SNEXT unary          -> next_
      | _WNEXT unary          -> wnext
      | _EVENTUALLY unary     -> eventually
      | _ALWAYS unary         -> always

?primary: NAME                -> atom
        | QUOTED              -> qatom
        | _TRUE               -> true
        | _ONE                -> true
        | _FALSE              -> false
        | _ZERO               -> false
        | BADATOM             -> badatom
        | _LPAR impl _RPAR

_IMPLIES: "->"
_EQUIV: "<->"
_OR: "||" | "|"
_XOR: "xor"
_AND: "&&" | "&"
_UNTIL: "U"
_RELEASE: "R"
_WUNTIL: "W"
_MRELEASE: "M"
_NOT: "!"
_SNEXT.3: /X[ \t\r\n]*\[![ \t\r\n]*\]/
_NEXT: "X"
_WNEXT: "WX" | "N"
_EVENTUALLY: "F" | "<>"
_ALWAYS: "G" | "[]"
_TRUE: "true"
_ONE: "1"
_FALSE: "false"
_ZERO: "0"
_LPAR: "("
_RPAR: ")"
BADATOM.2: /[FGX][0-9][a-zA-Z0-9_]*/
NAME: /[a-z_][a-zA-Z0-9_]*/
QUOTED: /"(?:[^"\\]|\\.)*"/s

%ignore /[ \t\r\n]+/
"""


class _BadAtom(Exception):
    def __init__(self, token: Token):
        self.token = token


def _unquote(tok: str) -> str:
    body = tok[1:-1]
    out: list[str] = []
    i = 0
    while i < len(body):
        c = body[i]
        if c == "\\" and i + 1 < len(body):
            out.append(body[i + 1])
            i += 2
        else:
            out.append(c)
            i += 1
    return "".join(out)


class _ToFormula(Transformer[Token, Formula]):
    """Builds formulas bottom-up during the LALR parse (no parse tree is kept)."""

    def atom(self, c: list[Token]) -> Formula:
        return fm.atom(str(c[0]))

    def qatom(self, c: list[Token]) -> Formula:
        name = _unquote(str(c[0]))
        if not name:
            raise _BadAtom(c[0])
        return fm.atom(name)

    def badatom(self, c: list[Token]) -> Formula:
        raise _BadAtom(c[0])

    def true(self, c: list[Any]) -> Formula:
        return fm.TRUE

    def false(self, c: list[Any]) -> Formula:
        return fm.FALSE

    def implies(self, c: list[Formula]) -> Formula:
        return fm.Implies(c[0], c[1])

    def equiv(self, c: list[Formula]) -> Formula:
        return fm.Equiv(c[0], c[1])

    def or_(self, c: list[Formula]) -> Formula:
        return fm.Or(*c)  # a whole chain a | b | ... at once: linear, not quadratic

    def xor(self, c: list[Formula]) -> Formula:
        return fm.Xor(c[0], c[1])

    def and_(self, c: list[Formula]) -> Formula:
        return fm.And(*c)

    def until(self, c: list[Formula]) -> Formula:
        return fm.U(c[0], c[1])

    def release(self, c: list[Formula]) -> Formula:
        return fm.R(c[0], c[1])

    def wuntil(self, c: list[Formula]) -> Formula:
        return fm.W(c[0], c[1])

    def mrelease(self, c: list[Formula]) -> Formula:
        return fm.M(c[0], c[1])

    def not_(self, c: list[Formula]) -> Formula:
        return fm.Not(c[0])

    def next_(self, c: list[Formula]) -> Formula:
        return fm.X(c[0])

    def wnext(self, c: list[Formula]) -> Formula:
        return fm.WX(c[0])

    def eventually(self, c: list[Formula]) -> Formula:
        return fm.F(c[0])

    def always(self, c: list[Formula]) -> Formula:
        return fm.G(c[0])


@functools.cache
def _parser(tree: bool) -> Lark:
    return Lark(_GRAMMAR, parser="lalr", lexer="contextual", propagate_positions=False,
                maybe_placeholders=False, transformer=None if tree else _ToFormula())


# ---- error messages -----------------------------------------------------------------------

_FORMULA_START = "a formula (atom, true, false, !, X, F, G, '(')"
_BINOPS = [("_AND", "&"), ("_OR", "|"), ("_IMPLIES", "->"), ("_EQUIV", "<->"), ("_XOR", "xor"),
           ("_UNTIL", "U"), ("_RELEASE", "R"), ("_WUNTIL", "W"), ("_MRELEASE", "M")]
_ATOM_STARTS = {"NAME", "QUOTED", "_TRUE", "_FALSE", "_ONE", "_ZERO", "_NOT", "_NEXT", "_SNEXT", "_WNEXT",
                "_EVENTUALLY", "_ALWAYS", "_LPAR", "BADATOM"}


def _expected(names: set[str]) -> str:
    if names & _ATOM_STARTS:
        return _FORMULA_START
    parts: list[str] = []
    ops = [s for t, s in _BINOPS if t in names]
    if ops:
        parts.append(f"an operator ({', '.join(ops)})")
    if "_RPAR" in names:
        parts.append("')'")
    if "$END" in names:
        parts.append("end of input")
    if not parts:
        return "something else"
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " or " + parts[-1]


def _line_col(text: str, pos: int) -> tuple[int, int]:
    line = text.count("\n", 0, pos) + 1
    col = pos - (text.rfind("\n", 0, pos) + 1) + 1
    return line, col


def _unclosed_paren(text: str) -> int | None:
    """Offset of the innermost '(' left open at the end of ``text`` (quotes skipped)."""
    stack: list[int] = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == '"':
            i += 1
            while i < n and text[i] != '"':
                i += 2 if text[i] == "\\" else 1
        elif c == "(":
            stack.append(i)
        elif c == ")" and stack:
            stack.pop()
        i += 1
    return stack[-1] if stack else None


def _show(tok: str) -> str:
    return "'" + tok.replace("\n", "\\n") + "'"


def _error(text: str, line: int, col: int, what: str, expected: str | None) -> ParseError:
    msg = f"line {line}, column {col}: {what}"
    if expected:
        msg += f"; expected {expected}"
    return ParseError(msg, text=text, line=line, column=col)


def _accepts(e: UnexpectedInput) -> set[str]:
    """The terminals the parser could take at the error (precise, unlike the lexer's view)."""
    try:
        ip = getattr(e, "interactive_parser", None)
        if ip is not None:
            return set(ip.accepts())
    except Exception:  # noqa: BLE001 - only a nicer message is at stake
        pass
    return set(getattr(e, "expected", None) or getattr(e, "allowed", None) or ())


def _convert(text: str, e: UnexpectedInput) -> ParseError:
    if isinstance(e, UnexpectedToken) and e.token.type != "$END":
        tok = e.token
        return _error(text, tok.line or 1, tok.column or 1, f"unexpected {_show(str(tok))}",
                      _expected(_accepts(e)))
    if isinstance(e, (UnexpectedToken, UnexpectedEOF)):
        end = len(text.rstrip())
        line, col = _line_col(text, end)
        exp = _accepts(e)
        what = "unexpected end of input"
        open_at = _unclosed_paren(text)
        if open_at is not None and "_RPAR" in exp:
            ol, oc = _line_col(text, open_at)
            what += f" (the '(' at line {ol}, column {oc} is never closed)"
        return _error(text, line, col, what, _expected(exp))
    assert isinstance(e, UnexpectedCharacters)
    pos = e.pos_in_stream if e.pos_in_stream is not None else len(text)
    line, col = _line_col(text, pos)
    ch = text[pos] if pos < len(text) else ""
    if ch == '"':
        return _error(text, line, col, "unclosed quoted atom (missing '\"')", None)
    allowed = _accepts(e)
    if ch.isalpha() or ch == "_":
        j = pos
        while j < len(text) and (text[j].isalnum() or text[j] == "_"):
            j += 1
        word = text[pos:j]
        if word[0].isupper() and ({"NAME"} & allowed):
            return _error(text, line, col, f"unexpected {_show(word)}",
                          f"{_FORMULA_START}; an atomic proposition starts with a lower-case "
                          f"letter or '_' (or write \"{word}\")")
        return _error(text, line, col, f"unexpected {_show(word)}", _expected(allowed))
    return _error(text, line, col, f"unexpected character {_show(ch)}", _expected(allowed))


def _tokens(tree: lark.Tree[Token], types: tuple[str, ...]) -> list[Token]:
    """The tokens of ``types`` in ``tree``, left to right (iterative: trees can be deep)."""
    out: list[Token] = []
    stack: list[Any] = [tree]
    while stack:
        t = stack.pop()
        if isinstance(t, lark.Tree):
            stack.extend(reversed(t.children))
        elif isinstance(t, Token) and t.type in types:
            out.append(t)
    return out


def _check_text(text: Any) -> None:
    if not isinstance(text, str):
        shown = repr(text)
        shown = shown if len(shown) <= 60 else shown[:57] + "..."
        raise ParseError(f"a formula must be a string, not {type(text).__name__} {shown}",
                         text=shown)
    if len(text) > MAX_FORMULA_LENGTH:
        raise ParseError(f"formula too long: {len(text)} characters (at most "
                         f"{MAX_FORMULA_LENGTH}); split it into several nodes", text=text[:80])


def _run(text: str, tree: bool) -> Any:
    _check_text(text)
    if not text.strip():
        raise _error(text, 1, 1, "empty formula", _FORMULA_START)
    try:
        result = _parser(tree).parse(text)
        if tree:
            for tok in _tokens(result, ("BADATOM", "QUOTED")):
                if tok.type == "BADATOM" or tok == '""':
                    raise _BadAtom(tok)
        return result
    except _BadAtom as b:
        tok = b.token
        if tok.type == "QUOTED":
            raise _error(text, tok.line or 1, tok.column or 1, "empty atomic proposition '\"\"'",
                         None) from None
        raise _error(text, tok.line or 1, tok.column or 1,
                     f"ambiguous {_show(str(tok))}: Spot reads it as one atomic proposition, the "
                     f"operator {tok[0]} applied to {str(tok)[1:]!r} is also possible",
                     f"'{tok[0]} {str(tok)[1:]}' or '\"{tok}\"'") from None
    except UnexpectedInput as e:
        raise _convert(text, e) from None
    except lark.exceptions.LarkError as e:  # pragma: no cover - defensive
        raise ParseError(f"line 1, column 1: cannot parse formula: {e}", text=text,
                         line=1, column=1) from None


@functools.lru_cache(maxsize=4096)
def _parse_cached(text: str) -> Formula:
    f: Formula = _run(text, False)
    return f


def parse(text: str) -> Formula:
    """Parse an LTL formula written in Spot's syntax; raises ParseError with line and column.

    ``text`` must be a string of at most ``MAX_FORMULA_LENGTH`` characters. Nesting depth is
    not limited (the parser and every walk over the result are iterative).
    """
    _check_text(text)
    return _parse_cached(text)


parse.cache_clear = _parse_cached.cache_clear  # type: ignore[attr-defined]
parse.cache_info = _parse_cached.cache_info  # type: ignore[attr-defined]


def atom_positions(text: str) -> dict[str, list[tuple[int, int]]]:
    """1-based ``(line, column)`` of every occurrence of every atomic proposition in ``text``.

    Raises ParseError if ``text`` is not a formula.
    """
    tree = _run(text, True)
    out: dict[str, list[tuple[int, int]]] = {}
    for tok in _tokens(tree, ("NAME", "QUOTED")):
        name = str(tok) if tok.type == "NAME" else _unquote(str(tok))
        out.setdefault(name, []).append((tok.line or 1, tok.column or 1))
    return out

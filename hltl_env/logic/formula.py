"""The LTLf formula AST: immutable, hash-consed, built only through simplifying constructors.

Every formula is interned, so structurally equal formulas are the same object (``==`` and ``hash``
are identity-fast). Constructors apply only rewrites that are sound on *finite* traces: e.g.
``F F a = F a`` and ``X false = false``, but never ``X true = true`` (``X true`` means "a next
position exists") nor ``WX false = false`` (that means "this is the last position").

Printing uses Spot's syntax and precedences, so ``parse(str(f)) == f`` here and Spot reads the same
formula: our strong ``X`` prints as ``X`` (the sc-LTL reading Spot uses for co-safe formulas) and
weak next prints as ``!X !phi``. ``f.to_str(spot_ltlf=True)`` writes Spot's LTLf spelling instead
(``X[!]`` for our strong next, ``X`` for our weak next).
"""

from __future__ import annotations

import re
import weakref
from collections.abc import Iterable, Mapping
from typing import Any

# Operator tags. Leaves: "ap", "true", "false".
_UNARY = ("!", "X", "WX", "F", "G")
_TEMPORAL_UNARY = ("X", "WX", "F", "G")
_BINARY_TEMPORAL = ("U", "R", "W", "M")
_BINARY_BOOL = ("->", "<->", "xor")
_NARY = ("&", "|")
_RANK = {op: i for i, op in enumerate(
    ("false", "true", "ap", "!", "X", "WX", "F", "G", "U", "R", "W", "M", "->", "<->", "xor", "&", "|"))}

# Names Spot (and we) would not read as an atomic proposition without quotes.
_BARE_ATOM = re.compile(r"[a-z_][a-zA-Z0-9_]*\Z")
_KEYWORDS = frozenset({"true", "false", "xor", "first_match"})


def needs_quotes(name: str) -> bool:
    """True if ``name`` must be written ``"name"`` to be read back as one atomic proposition."""
    return _BARE_ATOM.match(name) is None or name in _KEYWORDS


def quote_atom(name: str) -> str:
    """The atom as it appears in formula text: bare when safe, else double-quoted (``\\`` escapes)."""
    if not needs_quotes(name):
        return name
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


class Formula:
    """An LTLf formula. Build with the module's constructors or :func:`hltl_env.logic.parse`.

    ``op`` is one of ``ap true false ! & | -> <-> xor X WX F G U R W M``; ``args`` the operands;
    ``name`` the proposition of an ``ap``. Instances are interned and immutable.
    """

    __slots__ = ("op", "args", "name", "aps", "_key", "_str", "__weakref__")

    op: str
    args: tuple[Formula, ...]
    name: str | None
    aps: frozenset[str]

    def __new__(cls, *a: Any, **k: Any) -> Formula:  # pragma: no cover - guard
        raise TypeError("build formulas with parse() or the constructors in hltl_env.logic.formula")

    def __setattr__(self, key: str, value: Any) -> None:
        raise AttributeError("Formula is immutable")

    def __delattr__(self, key: str) -> None:
        raise AttributeError("Formula is immutable")

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        return (_make, (self.op, self.args, self.name))

    def __copy__(self) -> Formula:
        return self

    def __deepcopy__(self, memo: dict[int, Any]) -> Formula:
        return self

    # ---- printing -----------------------------------------------------------------------
    def __str__(self) -> str:
        s = self._str
        if s is None:
            s = _to_str(self, False)
            object.__setattr__(self, "_str", s)
        return s

    def __repr__(self) -> str:
        return f"parse({str(self)!r})"

    def to_str(self, spot_ltlf: bool = False) -> str:
        """Spot syntax. ``spot_ltlf=True`` uses Spot's LTLf spelling: ``X[!]`` strong, ``X`` weak."""
        return _to_str(self, True) if spot_ltlf else str(self)

    # ---- operators for building formulas in Python ----------------------------------------
    def __and__(self, other: Formula) -> Formula:
        return And(self, other)

    def __or__(self, other: Formula) -> Formula:
        return Or(self, other)

    def __invert__(self) -> Formula:
        return Not(self)

    # ---- queries ------------------------------------------------------------------------
    @property
    def children(self) -> tuple[Formula, ...]:
        return self.args

    def is_propositional(self) -> bool:
        """No temporal operator: the formula only looks at the current letter."""
        if self.op in _TEMPORAL_UNARY or self.op in _BINARY_TEMPORAL:
            return False
        return all(a.is_propositional() for a in self.args)

    def nnf(self) -> Formula:
        """Negation normal form: ``!`` only on atoms; ``->``, ``<->``, ``xor`` expanded.

        Uses the finite-trace dualities ``!X = WX !``, ``!F = G !``, ``!(a U b) = !a R !b``,
        ``!(a W b) = !a M !b``.
        """
        return _nnf(self, False, {})

    def is_cosafe(self) -> bool:
        """Syntactic guarantee (Spot's ``is_syntactic_guarantee``), judged after :meth:`nnf`.

        Allowed: atoms, negated atoms, true/false, ``&``, ``|``, strong ``X``, ``F``, ``U``, ``M``.
        Such formulas have absorbing accepting states, so LTLf agrees with Spot's good prefixes.
        """
        return _cosafe(self.nnf())

    def substitute(self, mapping: Mapping[str, str | Formula]) -> Formula:
        """Replace atomic propositions: values are new proposition names or formulas."""
        table = {k: (atom(v) if isinstance(v, str) else v) for k, v in mapping.items()}
        memo: dict[Formula, Formula] = {}

        def go(f: Formula) -> Formula:
            r = memo.get(f)
            if r is None:
                if f.op == "ap":
                    r = table.get(f.name, f)  # type: ignore[arg-type]
                elif not f.args:
                    r = f
                else:
                    r = _build(f.op, [go(a) for a in f.args])
                memo[f] = r
            return r

        return go(self)

    def subformulas(self) -> Iterable[Formula]:
        """Every distinct subformula, children before parents."""
        seen: set[int] = set()
        out: list[Formula] = []

        def go(f: Formula) -> None:
            if id(f) in seen:
                return
            seen.add(id(f))
            for a in f.args:
                go(a)
            out.append(f)

        go(self)
        return out

    @property
    def size(self) -> int:
        """Number of nodes of the formula tree (shared subtrees counted each time)."""
        return 1 + sum(a.size for a in self.args)


# ---- interning ------------------------------------------------------------------------------

_TABLE: weakref.WeakValueDictionary[tuple[Any, ...], Formula] = weakref.WeakValueDictionary()


def _make(op: str, args: tuple[Formula, ...] = (), name: str | None = None) -> Formula:
    """The interned node ``(op, args, name)``; no simplification (constructors do that)."""
    key = (op, args, name)
    f = _TABLE.get(key)
    if f is not None:
        return f
    f = object.__new__(Formula)
    sa = object.__setattr__
    sa(f, "op", op)
    sa(f, "args", args)
    sa(f, "name", name)
    if op == "ap":
        sa(f, "aps", frozenset((name,)))
        sa(f, "_key", (0, name, 0))
    else:
        aps: frozenset[str] = frozenset()
        for a in args:
            aps = aps | a.aps
        sa(f, "aps", aps)
        if op == "!" and args[0].op == "ap":
            sa(f, "_key", (0, args[0].name, 1))  # !a sorts right after a
        else:
            sa(f, "_key", (1, _RANK[op], tuple(a._key for a in args)))
    sa(f, "_str", None)
    _TABLE[key] = f
    return f


TRUE = _make("true")
FALSE = _make("false")


# ---- simplifying constructors ---------------------------------------------------------------

def atom(name: str) -> Formula:
    """The atomic proposition ``name`` (any non-empty string; printing quotes it when needed)."""
    if not isinstance(name, str) or not name:
        raise ValueError("an atomic proposition needs a non-empty name")
    return _make("ap", (), name)


def Not(f: Formula) -> Formula:  # noqa: N802 - operator constructors read like the logic
    """``!f``; removes double negation and pushes through next: ``!X f = WX !f``."""
    op = f.op
    if op == "true":
        return FALSE
    if op == "false":
        return TRUE
    if op == "!":
        return f.args[0]
    if op == "X":
        return WX(Not(f.args[0]))
    if op == "WX":
        return X(Not(f.args[0]))
    return _make("!", (f,))


def _nary(op: str, fs: Iterable[Formula]) -> Formula:
    unit, zero = (TRUE, FALSE) if op == "&" else (FALSE, TRUE)
    items: dict[Formula, None] = {}
    for f in fs:
        if f.op == op:
            for g in f.args:
                items[g] = None
        elif f is zero:
            return zero
        elif f is not unit:
            items[f] = None
    if not items:
        return unit
    if len(items) == 1:
        return next(iter(items))
    for g in items:
        if g.op == "!" and g.args[0] in items:
            return zero  # a & !a = false, a | !a = true
    return _make(op, tuple(sorted(items, key=lambda g: g._key)))


def And(*fs: Formula) -> Formula:  # noqa: N802
    """Conjunction: flattened, sorted, deduplicated; ``true`` dropped, ``false`` absorbs."""
    return _nary("&", fs)


def Or(*fs: Formula) -> Formula:  # noqa: N802
    """Disjunction: flattened, sorted, deduplicated; ``false`` dropped, ``true`` absorbs."""
    return _nary("|", fs)


def Implies(a: Formula, b: Formula) -> Formula:  # noqa: N802
    """``a -> b``."""
    if a is TRUE:
        return b
    if a is FALSE or b is TRUE or a is b:
        return TRUE
    if b is FALSE:
        return Not(a)
    return _make("->", (a, b))


def Equiv(a: Formula, b: Formula) -> Formula:  # noqa: N802
    """``a <-> b``."""
    if a is b:
        return TRUE
    for x, y in ((a, b), (b, a)):
        if x is TRUE:
            return y
        if x is FALSE:
            return Not(y)
    return _make("<->", (a, b))


def Xor(a: Formula, b: Formula) -> Formula:  # noqa: N802
    """``a xor b``."""
    if a is b:
        return FALSE
    for x, y in ((a, b), (b, a)):
        if x is FALSE:
            return y
        if x is TRUE:
            return Not(y)
    return _make("xor", (a, b))


def X(f: Formula) -> Formula:  # noqa: N802
    """Strong next: a next position exists and ``f`` holds there. ``X false = false``."""
    if f is FALSE:
        return FALSE
    return _make("X", (f,))


def WX(f: Formula) -> Formula:  # noqa: N802
    """Weak next: no next position, or ``f`` holds there. ``WX true = true``."""
    if f is TRUE:
        return TRUE
    return _make("WX", (f,))


def F(f: Formula) -> Formula:  # noqa: N802
    """Eventually. ``F true = true``, ``F false = false``, ``F F f = F f``."""
    if f.op in ("true", "false", "F"):
        return f
    return _make("F", (f,))


def G(f: Formula) -> Formula:  # noqa: N802
    """Always (up to the end of the trace). ``G true = true``, ``G false = false``, ``G G = G``."""
    if f.op in ("true", "false", "G"):
        return f
    return _make("G", (f,))


def U(a: Formula, b: Formula) -> Formula:  # noqa: N802
    """Strong until."""
    if b.op in ("true", "false") or a is b or a is FALSE:
        return b
    if a is TRUE:
        return F(b)
    return _make("U", (a, b))


def R(a: Formula, b: Formula) -> Formula:  # noqa: N802
    """Release (weak): ``!(!a U !b)``."""
    if b.op in ("true", "false") or a is b or a is TRUE:
        return b
    if a is FALSE:
        return G(b)
    return _make("R", (a, b))


def W(a: Formula, b: Formula) -> Formula:  # noqa: N802
    """Weak until: ``(a U b) | G a``."""
    if b is TRUE or a is TRUE:
        return TRUE
    if a is b or a is FALSE:
        return b
    if b is FALSE:
        return G(a)
    return _make("W", (a, b))


def M(a: Formula, b: Formula) -> Formula:  # noqa: N802
    """Strong release: ``b U (a & b)``."""
    if b is FALSE or a is FALSE:
        return FALSE
    if a is TRUE or a is b:
        return b
    if b is TRUE:
        return F(a)
    return _make("M", (a, b))


_BUILDERS = {
    "!": Not, "&": And, "|": Or, "->": Implies, "<->": Equiv, "xor": Xor,
    "X": X, "WX": WX, "F": F, "G": G, "U": U, "R": R, "W": W, "M": M,
}


def _build(op: str, args: list[Formula]) -> Formula:
    return _BUILDERS[op](*args)


# ---- normal forms -------------------------------------------------------------------------

_DUAL = {"&": "|", "|": "&", "X": "WX", "WX": "X", "F": "G", "G": "F",
         "U": "R", "R": "U", "W": "M", "M": "W"}


def _nnf(f: Formula, neg: bool, memo: dict[tuple[Formula, bool], Formula]) -> Formula:
    key = (f, neg)
    r = memo.get(key)
    if r is not None:
        return r
    op = f.op
    if op in ("ap", "true", "false"):
        r = Not(f) if neg else f
    elif op == "!":
        r = _nnf(f.args[0], not neg, memo)
    elif op == "->":
        a, b = f.args
        r = _nnf(Or(Not(a), b), neg, memo)
    elif op in ("<->", "xor"):
        a, b = f.args
        if (op == "<->") != neg:  # equivalence
            r = Or(And(_nnf(a, False, memo), _nnf(b, False, memo)),
                   And(_nnf(a, True, memo), _nnf(b, True, memo)))
        else:
            r = Or(And(_nnf(a, False, memo), _nnf(b, True, memo)),
                   And(_nnf(a, True, memo), _nnf(b, False, memo)))
    else:
        op2 = _DUAL[op] if neg else op
        r = _build(op2, [_nnf(a, neg, memo) for a in f.args])
    memo[key] = r
    return r


_COSAFE_OPS = frozenset({"ap", "true", "false", "&", "|", "X", "F", "U", "M"})


def _cosafe(f: Formula) -> bool:
    if f.op == "!":
        return f.args[0].op == "ap"
    return f.op in _COSAFE_OPS and all(_cosafe(a) for a in f.args)


# ---- printer ------------------------------------------------------------------------------
# Spot's precedences, lowest first: -> <-> (right assoc) | xor & U R W M (right assoc) unary.
_PREC = {"->": 1, "<->": 1, "|": 2, "xor": 3, "&": 4, "U": 5, "R": 5, "W": 5, "M": 5}
_TOP = 6


def _prec(f: Formula, ltlf: bool) -> int:
    if f.op == "WX" and not ltlf:
        return _TOP  # printed as "!X !f", a unary chain
    return _PREC.get(f.op, _TOP)


def _wrap(f: Formula, need: int, ltlf: bool) -> str:
    s = _to_str(f, ltlf)
    return f"({s})" if _prec(f, ltlf) < need else s


def _unary(opname: str, f: Formula, ltlf: bool) -> str:
    s = _wrap(f, _TOP, ltlf)
    if opname == "!" or s.startswith("("):
        return opname + s
    return f"{opname} {s}"


def _to_str(f: Formula, ltlf: bool) -> str:
    op = f.op
    if op == "ap":
        return quote_atom(f.name)  # type: ignore[arg-type]
    if op in ("true", "false"):
        return op
    if op == "!":
        return _unary("!", f.args[0], ltlf)
    if op == "X":
        return _unary("X[!]" if ltlf else "X", f.args[0], ltlf)
    if op == "WX":
        if ltlf:
            return _unary("X", f.args[0], ltlf)
        return "!" + _unary("X", Not(f.args[0]), ltlf)
    if op in ("F", "G"):
        return _unary(op, f.args[0], ltlf)
    # Like Spot's printer: every operand that is itself a binary operation gets parentheses,
    # so the text never depends on the reader knowing the precedence table.
    sep = f" {op} "
    return sep.join(_wrap(a, _TOP, ltlf) for a in f.args)

"""The LTLf formula AST: immutable, hash-consed, built only through simplifying constructors.

Every formula is interned, so structurally equal formulas are the same object (``==`` and ``hash``
are identity-fast). Constructors apply only rewrites that are sound on *finite* traces: e.g.
``F F a = F a`` and ``X false = false``, but never ``X true = true`` (``X true`` means "a next
position exists") nor ``WX false = false`` (that means "this is the last position").

Every walk over a formula (printing, NNF, co-safety, substitution, evaluation, translation) is
iterative, so formulas thousands of levels deep work as well as shallow ones; only the parser
bounds a formula's size (see :mod:`hltl_env.logic.parser`).

Printing uses Spot's syntax and precedences, so ``parse(str(f)) == f`` here and Spot reads the same
formula: our strong ``X`` prints as ``X`` (the sc-LTL reading Spot uses for co-safe formulas) and
weak next prints as ``!X !phi``. ``f.to_str(spot_ltlf=True)`` writes Spot's LTLf spelling instead
(``X[!]`` for our strong next, ``X`` for our weak next).
"""

from __future__ import annotations

import functools
import re
import weakref
from collections.abc import Callable, Hashable, Iterable, Mapping
from typing import Any, TypeVar

from hltl_env.errors import FormulaError

_K = TypeVar("_K", bound=Hashable)
_V = TypeVar("_V")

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

    __slots__ = ("op", "args", "name", "aps", "_key", "_str", "_neg", "__weakref__")

    op: str
    args: tuple[Formula, ...]
    name: str | None
    aps: frozenset[str]
    _key: tuple[Any, ...]  # the sort key of commutative operands (set once by ``_make``)
    _str: str | None  # the printed form, cached on first use
    _neg: Formula | None  # the negation, once built (``Not``)

    def __new__(cls, *a: Any, **k: Any) -> Formula:  # pragma: no cover - guard
        raise TypeError("build formulas with parse() or the constructors in hltl_env.logic.formula")

    def __setattr__(self, key: str, value: Any) -> None:
        raise AttributeError("Formula is immutable")

    def __delattr__(self, key: str) -> None:
        raise AttributeError("Formula is immutable")

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        # a flat node list, not nested (op, args): pickle would recurse once per level
        nodes = _postorder(self)
        index = {id(g): i for i, g in enumerate(nodes)}
        flat = tuple((g.op, g.name, tuple(index[id(a)] for a in g.args)) for g in nodes)
        return (_unflatten, (flat,))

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
        return not any(g.op in _TEMPORAL_UNARY or g.op in _BINARY_TEMPORAL
                       for g in _postorder(self))

    def nnf(self) -> Formula:
        """Negation normal form: ``!`` only on atoms; ``->``, ``<->``, ``xor`` expanded.

        Uses the finite-trace dualities ``!X = WX !``, ``!F = G !``, ``!(a U b) = !a R !b``,
        ``!(a W b) = !a M !b``.
        """
        return _nnf(self)

    def is_cosafe(self) -> bool:
        """Syntactic guarantee (Spot's ``is_syntactic_guarantee``), judged after :meth:`nnf`.

        Allowed: atoms, negated atoms, true/false, ``&``, ``|``, strong ``X``, ``F``, ``U``, ``M``.
        Such formulas have absorbing accepting states, so LTLf agrees with Spot's good prefixes.
        """
        return _cosafe(self.nnf())

    def substitute(self, mapping: Mapping[str, str | Formula]) -> Formula:
        """Replace atomic propositions: values are new proposition names or formulas."""
        if not isinstance(mapping, Mapping):
            raise FormulaError(f"substitute() needs a mapping of proposition names, not "
                               f"{type(mapping).__name__}")
        table: dict[str, Formula] = {}
        for k, v in mapping.items():
            if not isinstance(k, str):
                raise FormulaError(f"substitute(): key {k!r} is not a proposition name")
            table[k] = atom(v) if isinstance(v, str) else _check(v, "substitute()")
        memo: dict[Formula, Formula] = {}
        for f in _postorder(self):
            if f.op == "ap":
                r = table.get(f.name, f)  # type: ignore[arg-type]
            elif not f.args:
                r = f
            else:
                r = _build(f.op, [memo[a] for a in f.args])
            memo[f] = r
        return memo[self]

    def subformulas(self) -> Iterable[Formula]:
        """Every distinct subformula, children before parents."""
        return _postorder(self)

    @property
    def size(self) -> int:
        """Number of nodes of the formula tree (shared subtrees counted each time)."""
        sizes: dict[int, int] = {}
        for g in _postorder(self):
            sizes[id(g)] = 1 + sum(sizes[id(a)] for a in g.args)
        return sizes[id(self)]

    @property
    def depth(self) -> int:
        """Nesting depth: 1 for an atom or a constant."""
        depths: dict[int, int] = {}
        for g in _postorder(self):
            depths[id(g)] = 1 + max((depths[id(a)] for a in g.args), default=0)
        return depths[id(self)]


def _postorder(f: Formula) -> list[Formula]:
    """Every distinct subformula of ``f``, children (left to right) before parents; iterative."""
    seen = {id(f)}
    out: list[Formula] = []
    stack: list[tuple[Formula, int]] = [(f, 0)]
    while stack:
        g, i = stack[-1]
        if i < len(g.args):
            stack[-1] = (g, i + 1)
            a = g.args[i]
            if id(a) not in seen:
                seen.add(id(a))
                stack.append((a, 0))
        else:
            stack.pop()
            out.append(g)
    return out


def memo_postorder(root: _K, children: Callable[[_K], Iterable[_K]],
                   combine: Callable[[_K], _V], memo: dict[_K, _V]) -> _V:
    """``memo[root]`` for a recursive definition, evaluated without recursion.

    ``children(key)`` lists the keys ``combine(key)`` reads from ``memo``; they are computed
    first, in the given order (so side effects happen in the order a recursive version would
    have them), each once.
    """
    stack: list[tuple[_K, bool]] = [(root, False)]
    while stack:
        key, ready = stack.pop()
        if key in memo:
            continue
        if ready:
            memo[key] = combine(key)
            continue
        stack.append((key, True))
        stack.extend((c, False) for c in reversed(list(children(key))) if c not in memo)
    return memo[root]


def _unflatten(flat: tuple[tuple[str, str | None, tuple[int, ...]], ...]) -> Formula:
    built: list[Formula] = []
    for op, name, kids in flat:
        built.append(_make(op, tuple(built[i] for i in kids), name))
    return built[-1]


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
        sa(f, "aps", args[0].aps if len(args) == 1 else frozenset().union(*(a.aps for a in args)))
        if op == "!" and args[0].op == "ap":
            sa(f, "_key", (0, args[0].name, 1))  # !a sorts right after a
        else:
            sa(f, "_key", (1, _RANK[op], tuple(a._key for a in args)))
    sa(f, "_str", None)
    sa(f, "_neg", None)
    _TABLE[key] = f
    return f


TRUE = _make("true")
FALSE = _make("false")


# ---- simplifying constructors ---------------------------------------------------------------

def _check(f: Any, where: str) -> Formula:
    if not isinstance(f, Formula):
        raise FormulaError(f"{where}: expected a Formula (build one with parse() or the "
                           f"constructors), got {type(f).__name__} {_short(f)}")
    return f


def _short(x: Any) -> str:
    r = repr(x)
    return r if len(r) <= 60 else r[:57] + "..."


def atom(name: str) -> Formula:
    """The atomic proposition ``name`` (any non-empty string; printing quotes it when needed)."""
    if not isinstance(name, str) or not name:
        raise FormulaError(f"an atomic proposition needs a non-empty string name, got "
                           f"{_short(name)}")
    return _make("ap", (), name)


def _link(f: Formula, g: Formula) -> Formula:
    """Remember that ``g`` is ``Not(f)`` and ``f`` is ``Not(g)``; returns ``g``."""
    object.__setattr__(f, "_neg", g)
    object.__setattr__(g, "_neg", f)
    return g


def Not(f: Formula) -> Formula:  # noqa: N802 - operator constructors read like the logic
    """``!f``; removes double negation and pushes through next: ``!X f = WX !f``.

    Each formula remembers its negation, so negating a chain of nexts is linear overall.
    """
    r = f._neg if isinstance(f, Formula) else _check(f, "Not")
    if r is not None:
        return r
    chain = []
    g = f
    while g.op in ("X", "WX") and g._neg is None:  # iterative: chains may be thousands deep
        chain.append(g)
        g = g.args[0]
    if g._neg is not None:
        r = g._neg
    elif g.op == "true":
        r = _link(g, FALSE)
    elif g.op == "false":
        r = _link(g, TRUE)
    elif g.op == "!":
        r = _link(g, g.args[0])
    else:
        r = _link(g, _make("!", (g,)))
    for h in reversed(chain):
        r = _link(h, WX(r) if h.op == "X" else X(r))
    return r


def _sort_key(g: Formula) -> tuple[Any, ...]:
    return g._key


def _cmp_keys(x: tuple[Any, ...], y: tuple[Any, ...]) -> int:
    """Compare two nested ``_key`` tuples like ``<`` does, without recursion."""
    stack = [(x, y, 0)]
    while stack:
        a, b, i = stack[-1]
        if i >= len(a) or i >= len(b):
            stack.pop()
            if len(a) != len(b):
                return -1 if len(a) < len(b) else 1
            continue
        stack[-1] = (a, b, i + 1)
        u, v = a[i], b[i]
        if u is v:
            continue
        if isinstance(u, tuple) and isinstance(v, tuple):
            stack.append((u, v, 0))
        elif u != v:
            return -1 if u < v else 1
    return 0


def _sorted_args(items: Iterable[Formula]) -> tuple[Formula, ...]:
    try:
        return tuple(sorted(items, key=_sort_key))
    except RecursionError:  # keys of formulas deeper than the C recursion limit
        return tuple(sorted(items, key=functools.cmp_to_key(_cmp_formulas)))


def _cmp_formulas(f: Formula, g: Formula) -> int:
    return _cmp_keys(f._key, g._key)


def _nary(op: str, fs: Iterable[Formula]) -> Formula:
    unit, zero = (TRUE, FALSE) if op == "&" else (FALSE, TRUE)
    items: dict[Formula, None] = {}
    for f in fs:
        if not isinstance(f, Formula):
            _check(f, "And" if op == "&" else "Or")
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
    return _make(op, _sorted_args(items))


def And(*fs: Formula) -> Formula:  # noqa: N802
    """Conjunction: flattened, sorted, deduplicated; ``true`` dropped, ``false`` absorbs."""
    return _nary("&", fs)


def Or(*fs: Formula) -> Formula:  # noqa: N802
    """Disjunction: flattened, sorted, deduplicated; ``false`` dropped, ``true`` absorbs."""
    return _nary("|", fs)


def Implies(a: Formula, b: Formula) -> Formula:  # noqa: N802
    """``a -> b``."""
    if not (isinstance(a, Formula) and isinstance(b, Formula)):
        _check(b if isinstance(a, Formula) else a, "Implies")
    if a is TRUE:
        return b
    if a is FALSE or b is TRUE or a is b:
        return TRUE
    if b is FALSE:
        return Not(a)
    return _make("->", (a, b))


def Equiv(a: Formula, b: Formula) -> Formula:  # noqa: N802
    """``a <-> b``."""
    if not (isinstance(a, Formula) and isinstance(b, Formula)):
        _check(b if isinstance(a, Formula) else a, "Equiv")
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
    if not (isinstance(a, Formula) and isinstance(b, Formula)):
        _check(b if isinstance(a, Formula) else a, "Xor")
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
    if not isinstance(f, Formula):
        _check(f, "X")
    if f is FALSE:
        return FALSE
    return _make("X", (f,))


def WX(f: Formula) -> Formula:  # noqa: N802
    """Weak next: no next position, or ``f`` holds there. ``WX true = true``."""
    if not isinstance(f, Formula):
        _check(f, "WX")
    if f is TRUE:
        return TRUE
    return _make("WX", (f,))


def F(f: Formula) -> Formula:  # noqa: N802
    """Eventually. ``F true = true``, ``F false = false``, ``F F f = F f``."""
    if not isinstance(f, Formula):
        _check(f, "F")
    if f.op in ("true", "false", "F"):
        return f
    return _make("F", (f,))


def G(f: Formula) -> Formula:  # noqa: N802
    """Always (up to the end of the trace). ``G true = true``, ``G false = false``, ``G G = G``."""
    if not isinstance(f, Formula):
        _check(f, "G")
    if f.op in ("true", "false", "G"):
        return f
    return _make("G", (f,))


def U(a: Formula, b: Formula) -> Formula:  # noqa: N802
    """Strong until."""
    if not (isinstance(a, Formula) and isinstance(b, Formula)):
        _check(b if isinstance(a, Formula) else a, "U")
    if b.op in ("true", "false") or a is b or a is FALSE:
        return b
    if a is TRUE:
        return F(b)
    return _make("U", (a, b))


def R(a: Formula, b: Formula) -> Formula:  # noqa: N802
    """Release (weak): ``!(!a U !b)``."""
    if not (isinstance(a, Formula) and isinstance(b, Formula)):
        _check(b if isinstance(a, Formula) else a, "R")
    if b.op in ("true", "false") or a is b or a is TRUE:
        return b
    if a is FALSE:
        return G(b)
    return _make("R", (a, b))


def W(a: Formula, b: Formula) -> Formula:  # noqa: N802
    """Weak until: ``(a U b) | G a``."""
    if not (isinstance(a, Formula) and isinstance(b, Formula)):
        _check(b if isinstance(a, Formula) else a, "W")
    if b is TRUE or a is TRUE:
        return TRUE
    if a is b or a is FALSE:
        return b
    if b is FALSE:
        return G(a)
    return _make("W", (a, b))


def M(a: Formula, b: Formula) -> Formula:  # noqa: N802
    """Strong release: ``b U (a & b)``."""
    if not (isinstance(a, Formula) and isinstance(b, Formula)):
        _check(b if isinstance(a, Formula) else a, "M")
    if b is FALSE or a is FALSE:
        return FALSE
    if a is TRUE or a is b:
        return b
    if b is TRUE:
        return F(a)
    return _make("M", (a, b))


_BUILDERS: dict[str, Callable[..., Formula]] = {
    "!": Not, "&": And, "|": Or, "->": Implies, "<->": Equiv, "xor": Xor,
    "X": X, "WX": WX, "F": F, "G": G, "U": U, "R": R, "W": W, "M": M,
}


def _build(op: str, args: list[Formula]) -> Formula:
    return _BUILDERS[op](*args)



# ---- normal forms -------------------------------------------------------------------------

_DUAL = {"&": "|", "|": "&", "X": "WX", "WX": "X", "F": "G", "G": "F",
         "U": "R", "R": "U", "W": "M", "M": "W"}


def _nnf(f: Formula) -> Formula:
    """NNF of ``f`` (iteratively, with the keys ``(subformula, negated)`` memoised)."""
    derived: dict[tuple[Formula, bool], tuple[Any, ...]] = {}

    def needs(key: tuple[Formula, bool]) -> tuple[Any, ...]:
        d = derived.get(key)
        if d is None:
            g, neg = key
            op = g.op
            if op in ("ap", "true", "false"):
                d = ()
            elif op == "!":
                d = ((g.args[0], not neg),)
            elif op == "->":
                d = ((Or(Not(g.args[0]), g.args[1]), neg),)
            elif op in ("<->", "xor"):
                a, b = g.args
                d = ((a, False), (b, False), (a, True), (b, True))
            else:
                d = tuple((a, neg) for a in g.args)
            derived[key] = d
        return d

    def combine(key: tuple[Formula, bool]) -> Formula:
        g, neg = key
        op = g.op
        if op in ("ap", "true", "false"):
            return Not(g) if neg else g
        d = derived[key]
        if op in ("!", "->"):
            return memo[d[0]]
        if op in ("<->", "xor"):
            pa, pb, na, nb = (memo[k] for k in d)
            if (op == "<->") != neg:  # equivalence
                return Or(And(pa, pb), And(na, nb))
            return Or(And(pa, nb), And(na, pb))
        return _build(_DUAL[op] if neg else op, [memo[k] for k in d])

    memo: dict[tuple[Formula, bool], Formula] = {}
    return memo_postorder((f, False), needs, combine, memo)


_COSAFE_OPS = frozenset({"ap", "true", "false", "&", "|", "X", "F", "U", "M"})


def _cosafe(f: Formula) -> bool:
    for g in _postorder(f):
        if g.op == "!":
            if g.args[0].op != "ap":
                return False
        elif g.op not in _COSAFE_OPS:
            return False
    return True


# ---- printer ------------------------------------------------------------------------------
# Spot's precedences, lowest first: -> <-> (right assoc) | xor & U R W M (right assoc) unary.
_PREC = {"->": 1, "<->": 1, "|": 2, "xor": 3, "&": 4, "U": 5, "R": 5, "W": 5, "M": 5}
_TOP = 6


def _prec(f: Formula, ltlf: bool) -> int:
    if f.op == "WX" and not ltlf:
        return _TOP  # printed as "!X !f", a unary chain
    return _PREC.get(f.op, _TOP)


def _to_str(f: Formula, ltlf: bool) -> str:
    """Print iteratively: a work stack of formulas still to print and literal text."""
    out: list[str] = []
    stack: list[Formula | str] = [f]
    while stack:
        g = stack.pop()
        if isinstance(g, str):
            out.append(g)
            continue
        op = g.op
        if op == "ap":
            out.append(quote_atom(g.name))  # type: ignore[arg-type]
            continue
        if op in ("true", "false"):
            out.append(op)
            continue
        if op in _UNARY:
            child = g.args[0]
            if op == "X":
                name = "X[!]" if ltlf else "X"
            elif op == "WX" and ltlf:
                name = "X"
            elif op == "WX":
                name, child = "!X", Not(child)
            else:
                name = op
            wrapped = _prec(child, ltlf) < _TOP
            # like "!a", "X(a | b)", "F a": a space unless "!" or a parenthesis follows
            out.append(name if op == "!" or wrapped else name + " ")
            if wrapped:
                stack.extend((")", child, "("))
            else:
                stack.append(child)
            continue
        # Like Spot's printer: every operand that is itself a binary operation gets parentheses,
        # so the text never depends on the reader knowing the precedence table.
        sep = f" {op} "
        for i in range(len(g.args) - 1, -1, -1):
            a = g.args[i]
            if _prec(a, ltlf) < _TOP:
                stack.extend((")", a, "("))
            else:
                stack.append(a)
            if i:
                stack.append(sep)
    return "".join(out)

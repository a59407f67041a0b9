"""The Spot-syntax parser: every operator spelling, precedences, lexing decisions, error messages."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hltl_env.errors import ParseError
from hltl_env.logic import (
    FALSE,
    TRUE,
    WX,
    And,
    Equiv,
    F,
    G,
    Implies,
    M,
    Not,
    Or,
    R,
    U,
    W,
    X,
    Xor,
    atom,
    atom_positions,
    parse,
)

a, b, c = atom("a"), atom("b"), atom("c")

FORMULA = "a formula (atom, true, false, !, X, F, G, '(')"
OPERATOR = "an operator (&, |, ->, <->, xor, U, R, W, M)"


@pytest.mark.parametrize(("texts", "expected"), [
    (["!a"], Not(a)),
    (["a & b", "a && b"], And(a, b)),
    (["a | b", "a || b"], Or(a, b)),
    (["a -> b"], Implies(a, b)),
    (["a <-> b"], Equiv(a, b)),
    (["a xor b"], Xor(a, b)),
    (["X a", "X[!] a", "X [!] a", "X[!]a"], X(a)),
    (["WX a", "N a"], WX(a)),
    (["F a", "<> a"], F(a)),
    (["G a", "[] a"], G(a)),
    (["a U b"], U(a, b)),
    (["a R b"], R(a, b)),
    (["a W b"], W(a, b)),
    (["a M b"], M(a, b)),
    (["true", "1"], TRUE),
    (["false", "0"], FALSE),
    (["(a)", "((a))", '"a"'], a),
])
def test_every_spelling_of_every_operator_parses(texts, expected):
    for t in texts:
        assert parse(t) is expected, t


@pytest.mark.parametrize(("text", "grouped"), [
    ("a -> b <-> c", "a -> (b <-> c)"),
    ("a <-> b -> c", "a <-> (b -> c)"),
    ("a | b -> c", "(a | b) -> c"),
    ("a xor b | c", "(a xor b) | c"),
    ("a & b xor c", "(a & b) xor c"),
    ("a U b & c", "(a U b) & c"),
    ("a U b U c", "a U (b U c)"),
    ("a R b W c M a", "a R (b W (c M a))"),
    ("F a U b", "(F a) U b"),
    ("!a U b", "(!a) U b"),
    ("X a & b", "(X a) & b"),
    ("!a & b", "(!a) & b"),
    ("G F a -> F G b", "(G (F a)) -> (F (G b))"),
])
def test_precedences_are_spots(text, grouped):
    assert parse(text) is parse(grouped)


@pytest.mark.parametrize(("text", "grouped"), [
    ("Xa", "X a"), ("Fa", "F a"), ("GFa", "G F a"), ("XXa", "X X a"), ("F_x", "F _x"),
    ("Xtrue", "X true"), ("Ftruex", 'F "truex"'), ("WXa", "WX a"), ("Na", "N a"),
    ("a Ub", "a U b"), ("a Wb", "a W b"), ("X[]a", "X G a"), ("!Fa", "!F a"),
])
def test_operator_letters_glued_to_atoms_lex_like_spot(text, grouped):
    assert parse(text) is parse(grouped)


def test_whole_words_win_over_keywords_and_operators():
    # Longest match, as in Spot: one atom each, not "a U b" or "true ish".
    assert parse("aUb") is atom("aUb")
    assert parse("trueish") is atom("trueish")
    assert parse("xorb") is atom("xorb")
    assert parse("falsey & x1") is And(atom("falsey"), atom("x1"))


def test_quoted_atoms_allow_any_name_and_escapes():
    assert parse('"F"') is atom("F")
    assert parse('"a b" & "c\\"d"') is And(atom("a b"), atom('c"d'))
    assert parse('"back\\\\slash"') is atom("back\\slash")


def test_multiline_formulas_parse():
    assert parse("F(a &\n  F b)\n") is parse("F(a & F b)")


def _err(text: str) -> ParseError:
    with pytest.raises(ParseError) as info:
        parse(text)
    return info.value


def test_error_unexpected_token_names_line_column_found_and_expected():
    e = _err("F (a & )")
    assert str(e) == f"line 1, column 8: unexpected ')'; expected {FORMULA}"
    assert (e.line, e.column, e.text) == (1, 8, "F (a & )")


def test_error_missing_operator_between_atoms():
    assert str(_err("a b")) == f"line 1, column 3: unexpected 'b'; expected {OPERATOR} or end of input"


def test_error_inside_parentheses_expects_operator_or_close():
    assert str(_err("(a b")) == f"line 1, column 4: unexpected 'b'; expected {OPERATOR} or ')'"


def test_error_unexpected_end_of_input():
    assert str(_err("a &")) == f"line 1, column 4: unexpected end of input; expected {FORMULA}"


def test_error_unclosed_parenthesis_points_at_the_open_one():
    assert str(_err("G (a | F (b")) == ("line 1, column 12: unexpected end of input (the '(' at "
                                       "line 1, column 10 is never closed); expected ')'")


def test_error_extra_closing_parenthesis():
    assert str(_err("a)")) == "line 1, column 2: unexpected ')'; expected end of input"


def test_error_unknown_character():
    assert str(_err("a $ b")) == (f"line 1, column 3: unexpected character '$'; expected "
                                  f"{OPERATOR} or end of input")


def test_error_unsupported_spot_syntax_is_reported_at_its_bracket():
    assert str(_err("X[2] a")) == f"line 1, column 2: unexpected character '['; expected {FORMULA}"


def test_error_binary_operator_where_a_formula_is_expected():
    assert str(_err("U a")) == f"line 1, column 1: unexpected 'U'; expected {FORMULA}"


def test_error_upper_case_atom_suggests_quoting():
    assert str(_err("a & Bar")) == (
        f"line 1, column 5: unexpected 'Bar'; expected {FORMULA}; an atomic proposition starts "
        'with a lower-case letter or \'_\' (or write "Bar")')


def test_error_operator_letter_followed_by_digit_is_ambiguous():
    e = _err("G(F1)")
    assert str(e) == ("line 1, column 3: ambiguous 'F1': Spot reads it as one atomic proposition, "
                      "the operator F applied to '1' is also possible; expected 'F 1' or '\"F1\"'")


def test_error_unclosed_quote():
    assert str(_err('F "abc')) == "line 1, column 3: unclosed quoted atom (missing '\"')"


def test_error_empty_quoted_atom():
    assert str(_err('a & ""')) == "line 1, column 5: empty atomic proposition '\"\"'"


def test_error_empty_formula():
    assert str(_err("   ")) == f"line 1, column 1: empty formula; expected {FORMULA}"


def test_error_position_on_a_later_line():
    e = _err("a &\n  ) ")
    assert (e.line, e.column) == (2, 3)
    assert str(e).startswith("line 2, column 3: unexpected ')'")


def test_error_for_a_non_string():
    with pytest.raises(ParseError, match="must be a string"):
        parse(3)  # type: ignore[arg-type]


def test_atom_positions_lists_every_occurrence_one_based():
    text = 'F(t1 & F(t2 & F t1))\n & "x y"'
    assert atom_positions(text) == {"t1": [(1, 3), (1, 17)], "t2": [(1, 10)], "x y": [(2, 4)]}


def test_atom_positions_rejects_bad_formulas():
    with pytest.raises(ParseError):
        atom_positions("F(a &")


_ALPHABET = st.sampled_from(list("abcFGXURWMN!&|-<>()[]\"\\ \n01xortuefl_$#;{}=~^*") +
                            ["->", "<->", "xor", "true", "X[!]", "WX", "&&", "||"])


@settings(max_examples=1500, deadline=None)
@given(st.lists(_ALPHABET, max_size=20).map("".join))
def test_fuzzed_text_either_parses_and_round_trips_or_raises_parse_error(text):
    try:
        f = parse(text)
    except ParseError as e:
        assert str(e).startswith("line ")
        assert e.line >= 1 and e.column >= 1
        return
    assert parse(str(f)) is f


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=30))
def test_arbitrary_unicode_text_only_ever_raises_parse_error(text):
    try:
        f = parse(text)
    except ParseError as e:
        assert e.line >= 1
    else:
        assert parse(str(f)) is f

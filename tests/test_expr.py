"""Number arguments: parameters and small arithmetic, evaluated safely."""
import math

import pytest
from hypothesis import given, settings, strategies as st

from mocaptutor.script.expr import ExprError, parse_expr


@pytest.mark.parametrize("text,value", [
    ("6", 6.0), (".5", 0.5), ("45.", 45.0), ("-thigh", -15.0), ("2*knee", 4.0), ("(thigh + knee)/2", 8.5),
    ("sin(radians(30))", 0.5), ("degrees(pi)", 180.0), ("sqrt(16)", 4.0), ("2**3", 8.0),
    ("atan2(1, 1)", math.pi / 4), ("max(1, knee, 3)", 3.0), ("abs(-2)", 2.0), ("ifzero(0, 7)", 7.0),
    ("ifzero(knee, 7)", 2.0), ("1e3", 1000.0),
])
def test_values(text, value):
    assert parse_expr(text).evaluate({"thigh": 15.0, "knee": 2.0}) == pytest.approx(value)


def test_names_are_collected():
    assert parse_expr("(a + b*sin(c)) / pi").names == {"a", "b", "c"}
    assert parse_expr("3").is_constant


@pytest.mark.parametrize("text", ["__import__('os')", "a.b", "[1]", "'x'", "lambda: 1", "x if y else z",
                                  "open('f')", "True", "1 < 2", "sin", "f(x=1)", "(1,2)"])
def test_anything_else_is_refused(text):
    with pytest.raises(ExprError):
        parse_expr(text)


@pytest.mark.parametrize("text,words", [("1/0", "division by zero"), ("9**9**9", "cannot compute"),
                                        ("sqrt(-1)", "cannot compute"), ("1e400", "not a finite"),
                                        ("x", "undefined parameter 'x'"), ("atan2(1)", "cannot compute")])
def test_evaluation_errors(text, words):
    with pytest.raises(ExprError, match=words):
        parse_expr(text).evaluate({})


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=60))
def test_arbitrary_text_is_an_expression_or_an_expr_error(text):
    try:
        e = parse_expr(text)
        e.evaluate({n: 1.0 for n in e.names})
    except ExprError:
        pass

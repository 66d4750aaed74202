"""embedded/precision.py: double C text into single precision, token by token."""

from __future__ import annotations

import pytest

from emseat_sym.embedded.precision import (PRECISIONS, c_type, check_precision,
                                           single_precision_text)
from emseat_sym.errors import CodegenError, ParameterError


@pytest.mark.parametrize("double, single", [
    ("double x = 0.0;", "float x = 0.0f;"),
    ("y = 1e-9 + 2.5E+3 + .5 + 3. ;", "y = 1e-9f + 2.5E+3f + .5f + 3.f ;"),
    ("y = 1.0F/2.0F*x;", "y = 1.0f/2.0f*x;"),                    # SymPy's float suffix
    ("y = 1.0L;", "y = 1.0f;"),
    ("return (x > 0.0) ? 1.0 : -1.0;", "return (x > 0.0f) ? 1.0f : -1.0f;"),
    ("k = 2*K + 0x1E5 + 1 << 4;", "k = 2*K + 0x1E5 + 1 << 4;"),  # integers stay
    ("t0 = k1*x2 + a1e5;", "t0 = k1*x2 + a1e5;"),                # names with digits stay
    ("double_t doubled;", "double_t doubled;"),                  # whole words only
    ("z = sqrtf(fabsf(x)) + fminf(a, b);", "z = sqrtf(fabsf(x)) + fminf(a, b);"),
])
def test_code_is_translated(double, single):
    assert single_precision_text(double) == single


def test_comments_and_strings_are_kept():
    text = ('/* a double at 1.0 */\n// 0.5 double\nconst char *s = "2.0 double \\" 3.0";'
            "\nchar c = '1'; double d = 4.0;")
    want = ('/* a double at 1.0 */\n// 0.5 double\nconst char *s = "2.0 double \\" 3.0";'
            "\nchar c = '1'; float d = 4.0f;")
    assert single_precision_text(text) == want


def test_multiline_comment_is_one_token():
    text = "/* 1.0\n * double 2.0\n */ double x = 2.0;"
    assert single_precision_text(text) == "/* 1.0\n * double 2.0\n */ float x = 2.0f;"


def test_idempotent():
    text = "static double f(double x) { return x > 1e-3 ? sqrtf(x) : 0.0; }"
    once = single_precision_text(text)
    assert single_precision_text(once) == once


@pytest.mark.parametrize("call", ["sqrt(x)", "fabs (x)", "pow(x, 2)", "fmin(a, b)",
                                  "fmax(a, b)", "exp(x)"])
def test_double_maths_is_refused(call):
    with pytest.raises(CodegenError, match="double function"):
        single_precision_text(f"y = {call};")


def test_double_maths_in_a_comment_is_not_a_call():
    assert single_precision_text("/* sqrt(x) */ y = 1;") == "/* sqrt(x) */ y = 1;"


def test_precisions():
    assert PRECISIONS[0] == "double"
    assert [c_type(p) for p in PRECISIONS] == ["double", "float"]
    with pytest.raises(ParameterError, match="precision = 'half' is not allowed"):
        check_precision("half")

"""The precision of the printed C: ``double`` (``emseat codegen``) or ``single`` (float).

The laws themselves are printed by :class:`~emseat_sym.embedded.cprinter.StructPrinter`
in the chosen precision (SymPy's C99 printer with ``float`` as its real type: ``sqrtf``,
``fabsf``, ``fminf``, literals with an ``f`` suffix). The fixed text around them — the
templates' guards, the struct fields, the initialisers, the parameter checks — is
written once, in double, and :func:`single_precision_text` turns it into single
precision token by token: the type ``double`` becomes ``float`` and every floating
literal gets the ``f`` suffix, outside comments and string literals. A call of a
double-precision maths function left in single-precision text is refused: it would
promote the arithmetic to double, which a single-precision FPU (Cortex-M4F) emulates in
software.

Examples
--------
>>> single_precision_text("static double f(double x) { return x > 0.0 ? 1.0 : 2e-3F; }")
'static float f(float x) { return x > 0.0f ? 1.0f : 2e-3f; }'
>>> single_precision_text('/* 1.0 double */ const char *s = "0.5 double"; double t = 5;')
'/* 1.0 double */ const char *s = "0.5 double"; float t = 5;'
>>> single_precision_text("double y = sqrt(x);")
Traceback (most recent call last):
...
emseat_sym.errors.CodegenError: single-precision C calls the double function sqrt(); print it with sqrtf()
"""

from __future__ import annotations

import re

from emseat_sym.errors import CodegenError, ParameterError

__all__ = ["PRECISIONS", "check_precision", "c_type", "single_precision_text"]

PRECISIONS: tuple[str, ...] = ("double", "single")
"""The precisions the controller can be printed in; the first is ``emseat codegen``'s."""

# The C99 maths functions whose double version the printed laws could call.
_DOUBLE_MATH = ("sqrt", "fabs", "pow", "fmin", "fmax", "exp", "log", "log10", "sin", "cos",
                "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "copysign",
                "floor", "ceil", "fmod", "hypot", "cbrt", "round", "trunc")

# One token of interest per match: a comment, a string or character literal (kept as
# they are), the word double, a floating literal (with its suffix, if any), or a call of
# a double maths function.
_TOKENS = re.compile(
    r"(?P<keep>/\*.*?\*/|//[^\n]*|\"(?:\\.|[^\"\\\n])*\"|'(?:\\.|[^'\\\n])*')"
    r"|(?P<double>\bdouble\b)"
    r"|(?P<float>(?<![\w.])(?:\d+\.\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?"
    r"|\d+[eE][+-]?\d+)[fFlL]?(?![\w.]))"
    r"|(?P<call>\b(?:" + "|".join(_DOUBLE_MATH) + r")(?=\s*\())",
    re.DOTALL)


def check_precision(precision: str) -> str:
    """``precision`` if it is one of :data:`PRECISIONS`, else a ParameterError.

    >>> check_precision("single")
    'single'
    """
    if precision not in PRECISIONS:
        raise ParameterError(f"precision = {precision!r} is not allowed; choose one of "
                             f"{', '.join(PRECISIONS)}")
    return precision


def c_type(precision: str) -> str:
    """The C type of a real number in ``precision``.

    >>> c_type("double"), c_type("single")
    ('double', 'float')
    """
    return {"double": "double", "single": "float"}[check_precision(precision)]


def _single(match: re.Match) -> str:
    kind = match.lastgroup
    text = match.group(kind)
    if kind == "double":
        return "float"
    if kind == "float":
        return text.rstrip("fFlL") + "f"
    if kind == "call":
        raise CodegenError(f"single-precision C calls the double function {text}(); "
                           f"print it with {text}f()")
    return text


def single_precision_text(text: str) -> str:
    """C text with every ``double`` a ``float`` and every floating literal suffixed ``f``.

    Comments and string literals are left as they are; integer literals too (they
    convert exactly). Idempotent: single-precision text comes back unchanged.

    Raises
    ------
    CodegenError
        If the text calls a double-precision maths function (``sqrt`` rather than
        ``sqrtf``): the laws must be printed in single precision, not translated.
    """
    return _TOKENS.sub(_single, text)

"""State feedback with the error integral (three poles, LQI-like)."""

from emseat_sym.control.laws.base import LawFamily
from emseat_sym.runs import LAW_SFC_INTEGRAL

__all__ = ["SFC_INTEGRAL"]


class _IntegralFeedback(LawFamily):
    def designs(self, params) -> dict:
        from emseat_sym.symbolic import laws_extra as lx
        c = params.control
        return {"integral_state_feedback": lx.integral_state_feedback(c.zeta, c.wn)}

    def check(self, run, params, designs, laws, lin, specs):
        from emseat_sym import verify_extra as vx
        return vx.check_integral_feedback(designs[run.design], specs, run.name)


SFC_INTEGRAL = _IntegralFeedback(LAW_SFC_INTEGRAL, "state feedback with the error integral")

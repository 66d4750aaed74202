"""State feedback towards a low-passed body displacement, y_d = LP(z_c)."""

from emseat_sym.control.laws.base import LawFamily
from emseat_sym.runs import LAW_SFC_LOWPASS

__all__ = ["SFC_LOWPASS"]


class _LowpassTarget(LawFamily):
    def current_law(self, run, designs, ratio, lin):
        from emseat_sym.symbolic import laws_extra as lx
        return lx.lowpass_target_law(run.name, designs[run.design].law, lin)

    def check(self, run, params, designs, laws, lin, specs):
        from emseat_sym import verify_extra as vx
        from emseat_sym.symbolic import laws_extra as lx
        return vx.check_lowpass_target(laws[run.name], lin, designs[run.design], specs,
                                       run.name, lx.TARGET_CORNER_HZ)


SFC_LOWPASS = _LowpassTarget(LAW_SFC_LOWPASS, "state feedback towards a low-passed body "
                             "displacement")

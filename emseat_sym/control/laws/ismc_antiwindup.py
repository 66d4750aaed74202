"""The paper's integral sliding mode with the integral held while the current saturates;
its unsaturated loop is the ISMC design :func:`emseat_sym.verify.verify` checks."""

from emseat_sym.control.laws.base import LawFamily
from emseat_sym.runs import LAW_ISMC_ANTIWINDUP

__all__ = ["ISMC_ANTIWINDUP"]


class _AntiWindup(LawFamily):
    def current_law(self, run, designs, ratio, lin):
        from emseat_sym.symbolic import laws_extra as lx
        return lx.with_anti_windup(super().current_law(run, designs, ratio, lin), run.name)


ISMC_ANTIWINDUP = _AntiWindup(LAW_ISMC_ANTIWINDUP, "integral sliding mode with the "
                              "integral held in saturation")

"""Integral sliding mode with ε above the disturbance bound and the boundary layer
sat(s/φ)."""

from emseat_sym.control.laws.base import LawFamily
from emseat_sym.runs import LAW_ISMC_BOUNDARY

__all__ = ["ISMC_BOUNDARY"]


class _BoundaryLayer(LawFamily):
    def designs(self, params) -> dict:
        from emseat_sym.symbolic import laws_extra as lx
        c = params.control
        pole = complex(c.ismc_pole_re, c.ismc_pole_im)
        eps = lx.switching_gain(params.disturbance.d_amp, params.vehicle.m_s)
        return {"boundary_layer": lx.boundary_layer_sliding_mode(
            (pole, pole.conjugate()), eps, c.lam, lx.boundary_layer_width(eps, c.lam))}

    def check(self, run, params, designs, laws, lin, specs):
        from emseat_sym import verify_extra as vx
        from emseat_sym.symbolic import laws_extra as lx
        bound = lx.switching_gain(params.disturbance.d_amp, params.vehicle.m_s, margin=1)
        return vx.check_boundary_layer(designs[run.design], specs, run.name, bound)


ISMC_BOUNDARY = _BoundaryLayer(LAW_ISMC_BOUNDARY, "sliding mode with ε above the "
                               "disturbance bound and a boundary layer")

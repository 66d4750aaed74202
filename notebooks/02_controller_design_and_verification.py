# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.7
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 2 · Controller design and verification
#
# Notebook 01 reduced the seat to a double integrator, $\ddot z_1 = v$, in which
# the new input $v$ is a commanded seat acceleration. This notebook designs the two
# controllers that the paper compares, both of which compute $v$:
#
# * **state feedback** with a prefilter, $v = L\,y_d - K_T z$, whose gains follow
#   from step-response specifications (Sec. 3.1 of the paper);
# * **integral sliding mode** (ISMC), whose sliding surface is fixed by pole
#   assignment and whose reaching law adds robustness to disturbances (Sec. 3.2).
#
# $y_d$ is the target seat position; in the road study of notebook 03 it is half
# of the body's displacement. Every design is then checked with python-control:
# gains recomputed with `place` and `acker`, step responses simulated and measured
# against the specifications. The gains printed in the paper are checked next to
# the ones derived here, and the verdicts are shown as they come out.

# %%
# %matplotlib inline
import control
import matplotlib.pyplot as plt
import numpy as np
import sympy as sp
from IPython.display import Markdown, Math, display

import emseat_sym as es

# Not part of the public API (yet): helpers of the design and verification stages.
from emseat_sym import analytic_step_metrics, check_design, check_ismc, find_run, format_number, required_force, second_order_poles, state_feedback_from_gains, SYM

NAMES = {sp.Symbol(f"dz_{w}", real=True): rf"\dot{{z}}_{{{w}}}" for w in "sct"}
NAMES[SYM["gap_total"]] = r"\delta_{\mathrm{tot}}"
sp.init_printing(use_latex="mathjax", symbol_names=NAMES)


def show(lhs, expr):
    """Display ``lhs = expr`` as rendered mathematics (``lhs`` is LaTeX already)."""
    display(Math(lhs + " = " + sp.latex(expr, symbol_names=NAMES)))

def fmt(x, sig=4):
    """A number as the report prints it, without trailing zeros (1600, not 1600.00)."""
    return format_number(x, sig=sig, strip=True)


def poles_text(poles):
    """Complex poles as short text, e.g. ``-30+26.46j, -30-26.46j``."""
    return ", ".join(f"{complex(q).real:.4g}{complex(q).imag:+.4g}j" for q in poles)


def plot_steps(loops, specs, t_end=0.4):
    """Unit-step responses of python-control systems with the spec limits drawn in."""
    T = np.linspace(0.0, t_end, 4001)
    fig, ax = plt.subplots(figsize=(8, 3.6), layout="constrained")
    for label, sys in loops.items():
        resp = control.step_response(sys, T)
        ax.plot(resp.time, resp.outputs, label=label)
    ax.axhline(1 + specs.overshoot_max, color="k", ls=":", lw=1, label="overshoot limit")
    ax.axvline(specs.peak_time_max, color="k", ls="--", lw=1, label="peak-time limit")
    ax.set(xlabel="time (s)", ylabel="$z_1$ per unit step of $y_d$", xlim=(0, t_end))
    ax.grid(alpha=0.4)
    ax.legend(loc="lower right", fontsize="small")


p = es.Params()  # the paper's values
c = p.control

# %% [markdown]
# ## 1. Specifications → bounds on ζ and ωn — Eq. (28)–(29)
#
# The specifications concern the closed loop's step response from $y_d$ to $y$:
# overshoot at most 3 %, peak time at most 0.15 s, and no steady-state error. For
# the standard second-order loop $\omega_n^2 / (s^2 + 2\zeta\omega_n s + \omega_n^2)$
# the overshoot depends on the damping ratio alone and the peak time on both
# parameters:
#
# $$ \sigma = e^{-\zeta\pi/\sqrt{1-\zeta^2}}, \qquad t_p = \frac{\pi}{\omega_n\sqrt{1-\zeta^2}}. $$
#
# `spec_bounds` solves these symbolically for the smallest admissible damping
# ratio and, at that damping, the smallest natural frequency.

# %%
specs = es.Specs(c.overshoot_max, c.peak_time_max)
bounds = es.spec_bounds(specs)
show(r"\zeta_{\min}(\sigma)", bounds.zeta_formula)
show(r"\omega_{n,\min}(\sigma, t_p)", bounds.wn_formula)
show(r"\zeta_{\min}", bounds.zeta_min)
show(r"\omega_{n,\min}", bounds.wn_min)
print(f"zeta >= {float(bounds.zeta_min):.4f},  wn >= {float(bounds.wn_min):.2f} rad/s")

# %% [markdown]
# The paper states the damping bound as $\zeta \ge 0.74$. Rounding the bound
# *down* loosens it: at exactly 0.74 the overshoot is already above 3 %, which is
# why the toolkit keeps the exact expression.

# %%
overshoot_074, _ = analytic_step_metrics(0.74, c.wn)
print(f"overshoot at zeta = 0.74: {100 * overshoot_074:.2f} %")

# %% [markdown]
# ## 2. Chosen ζ and ωn → poles — Eq. (30)
#
# The design then takes $\zeta = 0.75$ and $\omega_n = 40$ rad/s, with some margin
# over both bounds. The closed-loop poles are
# $-\zeta\omega_n \pm j\,\omega_n\sqrt{1-\zeta^2}$:

# %%
poles = second_order_poles(c.zeta, c.wn)
show(r"s_{1,2}", poles)
print("poles:", poles_text(poles))
show(r"\omega_{n,\min}\ \text{at}\ \zeta = " + f"{c.zeta:g}",
     bounds.wn_min_at(c.zeta, c.peak_time_max))

# %% [markdown]
# Look at the imaginary part: $40\sqrt{1 - 0.75^2} = 10\sqrt{7} \approx 26.46$.
# The paper prints $-30 \pm 17.5j$ instead, and its polynomial
# $s^2 + 60s + 1206.25$ and gains $k_1 = 1206.25$, $k_2 = 60$ follow from those
# printed poles, not from the stated $\zeta$ and $\omega_n$. The toolkit therefore
# keeps two state-feedback designs: **derived**, from $\zeta = 0.75$ and
# $\omega_n = 40$, and **paper**, from the gains exactly as printed. Both are
# checked below, and the road study uses both.

# %% [markdown]
# ## 3. Poles → gains and prefilter — Eq. (31)–(34)
#
# With $v = L\,y_d - k_1 z_1 - k_2 z_2$ the loop matrix is
# $A - BK_T = \begin{bmatrix} 0 & 1 \\ -k_1 & -k_2 \end{bmatrix}$, whose
# characteristic polynomial is $s^2 + k_2 s + k_1$. `state_feedback` matches its
# coefficients with $(s - s_1)(s - s_2)$. It then picks $L$ with the final-value
# theorem so that the static gain from $y_d$ to $y$ is one (zero steady-state
# error); for a double integrator that means $L = k_1$.

# %%
derived = es.state_feedback(c.zeta, c.wn, name="derived")
show(r"\det\big(sI - (A - BK_T)\big)", derived.char_poly)
show("K_T = [k_1, k_2]", sp.Matrix([derived.k]))
show("L", derived.L)
show("v", derived.law)

# %% [markdown]
# The paper's printed gains, read the other way: the poles they place, and the
# damping ratio and natural frequency those poles imply.

# %%
paper = state_feedback_from_gains(c.paper_k1, c.paper_k2, c.paper_L, name="paper")
show(r"s^2 + k_2 s + k_1", paper.char_poly)
show(r"s_{1,2}", paper.poles)
show(r"\zeta", paper.zeta)
show(r"\omega_n", paper.wn)
print(f"paper's gains: zeta = {float(paper.zeta):.4f}, wn = {float(paper.wn):.4f} rad/s")

# %% [markdown]
# ## 4. Step responses from python-control
#
# Both loops as python-control state-space models (`closed_loop()` returns
# $A - BK_T$, $BL$ and $C$). A response meets the specifications if it peaks below
# the dotted line and to the left of the dashed one.

# %%
sfc_loops = {
    f"derived (zeta = {c.zeta:g}, wn = {c.wn:g})": control.ss(*derived.closed_loop(), 0),
    "paper's printed gains (Eq. 34)": control.ss(*paper.closed_loop(), 0),
}
plot_steps(sfc_loops, specs)

# %% [markdown]
# ## 5. Both designs against the specifications
#
# `check_design` rebuilds each loop numerically, recomputes the gains for the same
# poles with `control.place` and `control.acker`, and measures overshoot and peak
# time with `control.step_info` on a grid fine enough to resolve the peak (the
# peak time it reports is a grid point). The closed-form values are listed as
# well. The verdict compares the measured values with the specifications as they
# are; nothing is tuned to make a design pass.

# %%
checks = [check_design(derived, specs), check_design(paper, specs)]
ROWS = [
    ("damping ratio ζ", f"≥ {fmt(float(bounds.zeta_min))}", lambda k: fmt(k.zeta)),
    ("natural frequency ωn (rad/s)", f"≥ {fmt(float(bounds.wn_min))}", lambda k: fmt(k.wn)),
    ("poles (1/s)", "", lambda k: poles_text(k.poles)),
    ("K_T = [k1, k2]", "", lambda k: ", ".join(fmt(g, sig=6) for g in k.k)),
    ("prefilter L", "", lambda k: fmt(k.L, sig=6)),
    ("gains from control.place", "", lambda k: ", ".join(fmt(g, sig=6) for g in k.place_k)),
    ("gains from control.acker", "", lambda k: ", ".join(fmt(g, sig=6) for g in k.acker_k)),
    ("gains agree with place/acker", "", lambda k: fmt(k.gains_agree)),
    ("overshoot, step_info (%)", f"≤ {fmt(100 * specs.overshoot_max)}",
     lambda k: fmt(100 * k.step.overshoot)),
    ("overshoot, closed form (%)", "", lambda k: fmt(100 * k.step.overshoot_analytic)),
    ("peak time, step_info (s)", f"≤ {fmt(specs.peak_time_max)}", lambda k: fmt(k.step.peak_time)),
    ("peak time, closed form (s)", "", lambda k: fmt(k.step.peak_time_analytic)),
    ("meets overshoot spec", "", lambda k: fmt(k.meets_overshoot)),
    ("meets peak-time spec", "", lambda k: fmt(k.meets_peak_time)),
    ("**meets both**", "", lambda k: f"**{fmt(k.meets_specs)}**"),
]
table = [f"| Quantity | Spec | derived (ζ = {c.zeta:g}, ωn = {c.wn:g}) | paper's printed gains |",
         "|:---|:---|:---|:---|"]
table += [f"| {label} | {spec} | " + " | ".join(cell(k) for k in checks) + " |"
          for label, spec, cell in ROWS]
display(Markdown("\n".join(table)))

# %% [markdown]
# With the paper's parameters, the derived design meets both specifications. The
# printed gains are more heavily damped, so their overshoot is smaller, but they
# correspond to a lower natural frequency and peak later than 0.15 s.

# %% [markdown]
# ## 6. Integral sliding mode — Eq. (35)–(47)
#
# The second controller acts on the tracking error $e = z_1 - y_d$ and its integral
# $\xi = \int_0^t e\,d\tau$. Its sliding surface
#
# $$ s = c_1 z_1 + z_2 + c_0\,\xi $$
#
# is a combination of states that the controller first drives to zero and then
# holds there. While $s \equiv 0$, also $\dot s = 0$; with $\dot z_1 = z_2$ and
# $\dot z_2 = v$ that gives the motion on the surface,
# $\ddot z_1 + c_1 \dot z_1 + c_0 z_1 = c_0 y_d$. So $c_0$ and $c_1$ follow from
# pole placement for this second-order motion; the paper puts the poles at
# $-40 \pm 20j$. The integral term gives zero steady-state error without a
# prefilter.
#
# The control has two parts: the *equivalent control* $v_{eq}$, which is the $v$
# that keeps $\dot s = 0$, and a *switching part* $v_s$ taken from the reaching law
# $\dot s = -\varepsilon\,\mathrm{sgn}(s) - \lambda s$, which pulls the state back to
# the surface after a disturbance. With $V = s^2/2$ the law gives
# $\dot V = -\varepsilon |s| - \lambda s^2 \le 0$, so the surface attracts.

# %%
pole = complex(c.ismc_pole_re, c.ismc_pole_im)
sm = es.integral_sliding_mode((pole, pole.conjugate()), c.epsilon, c.lam)
show(r"\text{sliding poles}", sm.poles)
show(r"s^2 + c_1 s + c_0", sm.sliding_poly)
show("e", sm.error)
show("s", sm.surface)
show(r"\dot s", sm.surface_rate)
show(r"v_{eq}", sm.v_eq)
show(r"v_s", sm.v_s)
show(r"v = v_{eq} + v_s", sm.law)
print(f"c0 = {fmt(sm.c0)}, c1 = {fmt(sm.c1)}, epsilon = {fmt(sm.epsilon)}, lambda = {fmt(sm.lam)}")

# %% [markdown]
# ## 7. The ISMC closed loop and its poles
#
# Leave out the discontinuous term $\varepsilon\,\mathrm{sgn}(s)$ (with
# $\varepsilon = 10^{-4}$ it is tiny) and the loop is linear in $[z_1, z_2, \xi]$.
# Its poles are the two sliding poles and $-\lambda$, the rate at which the
# reaching law removes an offset from the surface. The transfer function from
# $y_d$ to $z_1$ has a zero at $-\lambda$ that cancels that pole, so the step
# response is that of the sliding poles alone.

# %%
A_sm, B_sm, C_sm = sm.linear_closed_loop()
show(r"A_{\mathrm{ISMC}}", A_sm)
show(r"B_{\mathrm{ISMC}}", B_sm)
ismc_sys = control.ss(A_sm, B_sm, C_sm, 0)
sm_check = check_ismc(sm, specs)
print("closed-loop poles:", poles_text(sm_check.closed_loop_poles))
print("zeros from y_d to z1:", poles_text(control.zeros(ismc_sys)))
print(f"sliding poles: zeta = {sm_check.zeta:.4f}, wn = {sm_check.wn:.4f} rad/s")
print(f"overshoot {100 * sm_check.step.overshoot:.3f} % (meets: {fmt(sm_check.meets_overshoot)}), "
      f"peak time {sm_check.step.peak_time:.4f} s (meets: {fmt(sm_check.meets_peak_time)})")

# %% [markdown]
# The specifications of Sec. 3.1 were written for the state-feedback loop; judging
# the ISMC loop by them is this toolkit's own check. Its poles $-40 \pm 20j$ are
# well damped ($\zeta \approx 0.89$), but the peak comes at
# $\pi / 20 \approx 0.157$ s, just after the 0.15 s limit.

# %%
plot_steps({**sfc_loops, "ISMC, linear part": ismc_sys}, specs)

# %% [markdown]
# ## 8. From v to coil currents — Eq. (24) and (27)
#
# Whatever law computes $v$, the linearizing feedback turns it into a magnet force
# and the force into a current. From $u = \alpha + \beta v$ and $F = K u/\delta^2$,
# the force the magnets must supply (positive downward) is:

# %%
lin = es.feedback_linearize(es.seat_subsystem("lower"))
show("F", required_force(lin))

# %% [markdown]
# Its sign picks the magnet, that magnet's gap sets the current
# $i = \delta\sqrt{|F|/K}$, and the supply caps it at $i_{\max} = 5$ A. For the
# derived state-feedback design with $y_d = 0.5\,z_c$, in terms of the measured
# seat and body motion:

# %%
law = es.controller_law(find_run("sfc", gains="derived").name, derived.law, c.ratio, lin)
show("F", law.force)
show(r"i_{\mathrm{lower}}", law.i_lower)
show(r"i_{\mathrm{upper}}", law.i_upper)

# %% [markdown]
# **Next:** notebook 03 turns these laws, together with the plant, into C and runs
# the road study.

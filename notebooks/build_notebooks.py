"""Write the derivation notebooks from the cell sources kept in this file.

The ``.ipynb`` files next to this script are generated, never edited by hand: change a
cell here, then run ::

    python notebooks/build_notebooks.py            # rewrite the three notebooks
    python notebooks/build_notebooks.py --check    # exit 1 if a committed file differs

The notebooks are written stripped (no outputs, no execution counts) with fixed cell ids,
so the same sources always give the same bytes; ``tests/test_notebooks.py`` checks that.
``notebooks/render.py`` executes them and writes executed copies elsewhere.

Every computation in a notebook is a call into ``emseat_sym``; the cells only display
what the package returns.
"""

from __future__ import annotations

import argparse
import os
import sys
import textwrap
import uuid
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

HERE = Path(__file__).resolve().parent

KERNELSPEC = {"name": "python3", "display_name": "Python 3 (ipykernel)",
              "language": "python"}

# Pinned so that a newer nbformat cannot change the bytes of the committed files.
NBFORMAT, NBFORMAT_MINOR = 4, 5


def _md(text: str):
    return new_markdown_cell(textwrap.dedent(text).strip("\n"))


def _code(*parts: str):
    # Parts are dedented one by one, so a shared helper can be spliced into a cell.
    return new_code_cell("\n\n".join(textwrap.dedent(t).strip("\n") for t in parts))


def _notebook(key: str, cells) -> nbformat.NotebookNode:
    nb = new_notebook(cells=list(cells),
                      metadata={"kernelspec": dict(KERNELSPEC),
                                "language_info": {"name": "python"}})
    nb.nbformat, nb.nbformat_minor = NBFORMAT, NBFORMAT_MINOR
    for k, cell in enumerate(nb.cells):
        # nbformat draws random ids; fixed ones keep the files reproducible.
        cell["id"] = f"{key}-{k:02d}"
    return nb


# Shared by notebooks 01 and 02: how a few symbols are typeset, and ``lhs = expr`` display.
_SHOW_HELPER = r'''
NAMES = {sp.Symbol(f"dz_{w}", real=True): rf"\dot{{z}}_{{{w}}}" for w in "sct"}
NAMES[SYM["gap_total"]] = r"\delta_{\mathrm{tot}}"
sp.init_printing(use_latex="mathjax", symbol_names=NAMES)


def show(lhs, expr):
    """Display ``lhs = expr`` as rendered mathematics (``lhs`` is LaTeX already)."""
    display(Math(lhs + " = " + sp.latex(expr, symbol_names=NAMES)))
'''


# --------------------------------------------------------------------------- notebook 01
def notebook_01() -> nbformat.NotebookNode:
    return _notebook("nb01", [
        _md(r"""
        # 1 · Seat model and feedback linearization

        This notebook is a guided tour of the symbolic half of `emseat_sym`
        (`emseat_sym.symbolic.model` and `emseat_sym.symbolic.linearize`). It starts from a quarter-car
        model with a seat on top, adds an electromagnetic actuator between the seat and
        the car body, and ends with a change of input and coordinates under which the
        nonlinear seat dynamics become exactly a double integrator.

        Equation numbers in the headings point to the paper the toolkit reproduces, an
        electromagnetic active seat suspension controlled by state feedback and by
        integral sliding mode. You do not need the paper to follow along: each step is
        explained for a reader who knows state-space control.

        Nothing below is typed in. Each code cell calls the package and displays what it
        returns, so when the package changes, the next run of this notebook shows it.
        """),
        _md(r"""
        **Setup.** `NAMES` only changes how a few symbols are typeset (the velocities
        `dz_s`, `dz_c`, `dz_t` as $\dot z_s, \dot z_c, \dot z_t$, and the distance
        between the two magnet faces `gap_total` as $\delta_{\mathrm{tot}}$); `show`
        displays `lhs = expr` as rendered mathematics.
        """),
        _code(r'''
        import sympy as sp
        from IPython.display import Markdown, Math, display

        from emseat_sym.symbolic.linearize import feedback_linearize
        from emseat_sym.symbolic.model import (SYM, coefficient_K, equations_of_motion, force_law, gaps,
                                      magnet_for_force, plant_rhs, seat_subsystem)
        from emseat_sym.verify import ranks
        ''', _SHOW_HELPER),
        _md(r"""
        ## 1. The passive seat–body–tire model — Eq. (1)

        Three masses are stacked on springs and dampers: the wheel ($m_t$) rides on the
        road through the tire stiffness $k_t$; the body ($m_c$) rides on the wheel
        through the main suspension ($k_c$, $c_c$); the seat with its occupant ($m_s$)
        rides on the body through the seat suspension ($k_s$, $c_s$). The displacements
        $z_t, z_c, z_s$ point upward and are measured from static equilibrium, so
        gravity drops out. The road height $z_r$ is the only input.

        `equations_of_motion` does not hold these equations as text. It writes the
        kinetic energy, the spring potential and a Rayleigh dissipation function and
        applies Lagrange's equations; each result has a mass times its acceleration on
        the left and the forces on that mass on the right.
        """),
        _code(r'''
        for eq in equations_of_motion(with_magnet=False):
            display(eq)
        '''),
        _md(r"""
        ## 2. The electromagnet — Eq. (2)–(5) and (7)

        The actuator is a pair of electromagnets fixed to the body, one above and one
        below an iron armature that moves with the seat. Under the usual idealisations
        (no flux leakage, iron far more permeable than air, field lines straight across
        a small gap) the pull of one magnet grows with the square of its coil current
        $i$ and falls with the square of its air gap $\delta$. The vacuum permeability
        $\mu_0$, the number of turns $N$ and the pole area $S$ are lumped into one
        coefficient $K$; the study uses $K = 12\ \mathrm{N\,m^2/A^2}$. Putting the
        second line into the first gives the paper's Eq. (5).
        """),
        _code(r'''
        show("F", force_law())
        show("K", coefficient_K())
        '''),
        _md(r"""
        ## 3. The model with the magnet force — Eq. (6)

        Because the magnets sit on the body, their force acts between seat and body:
        $-F$ on the seat and $+F$ on the body. Here $F > 0$ means a pull on the seat
        **downward** (the lower magnet) and $F < 0$ a pull upward (the upper magnet).
        The same Lagrangian with $F$ as a generalised force gives Eq. (6). The
        simulations of notebook 03 also push on the seat with an external disturbance
        $d$ (positive downward); the last line shows the seat's equation with it.
        """),
        _code(r'''
        for eq in equations_of_motion(with_magnet=True):
            display(eq)
        display(equations_of_motion(with_magnet=True, with_disturbance=True)[0])
        '''),
        _md(r"""
        In first-order form, with six states and the inputs $z_r$, $F$ and $d$, this is
        the plant that the simulator integrates:
        """),
        _code(r'''
        X, inputs, rhs = plant_rhs()
        show(r"\frac{d}{dt}" + sp.latex(X, symbol_names=NAMES), rhs)
        print("inputs:", ", ".join(str(q) for q in inputs))
        '''),
        _md(r"""
        ## 4. Air gaps and the choice of magnet — Eq. (9)–(11)

        With the occupant seated, the armature rests $z_0 = 0.2$ m below the upper
        magnet, and the two magnet faces are $\delta_{\mathrm{tot}} = 0.4$ m apart. When
        the seat moves relative to the body, one gap closes as the other opens:
        """),
        _code(r'''
        g = gaps()
        show(r"\delta_u", g["upper"])
        show(r"\delta_d", g["lower"])
        '''),
        _md(r"""
        A magnet can only attract, so the sign of the force the controller wants
        decides which coil is powered; the other carries no current. A downward pull
        ($F > 0$) comes from the lower magnet across $\delta_d$, an upward pull from the
        upper magnet across $\delta_u$:
        """),
        _code(r'''
        print(f"F > 0 -> {magnet_for_force(1.0)} magnet;  F < 0 -> {magnet_for_force(-1.0)} magnet")
        '''),
        _md(r"""
        ## 5. The seat subsystem in control-affine form — Eq. (12)–(16)

        For control design only the seat's equation matters. The body motion $z_c$,
        $\dot z_c$ is measured and treated as a known external signal, which leaves a
        second-order system in $x = [x_1, x_2] = [z_s, \dot z_s]$. Two choices make it
        affine in the input, $\dot x = f(x) + g(x)\,u$:

        * the input is the squared current, $u = i^2$, so the magnet force $K u/\delta^2$
          is linear in $u$;
        * the active gap is kept as an unspecified function $\delta(x_1)$ of the seat
          position. It is $\delta_d$ or $\delta_u$ depending on the magnet, and the
          linearization goes through without knowing which.

        The output is the seat position, $y = h(x) = x_1$. `seat_subsystem` derives $f$
        and $g$ from the seat's equation of motion above (lower magnet, $F > 0$).
        """),
        _code(r'''
        seat = seat_subsystem("lower")
        show("x", seat.x)
        show(r"\dot x", seat.rhs())
        show("f(x)", seat.f)
        show("g(x)", seat.g)
        show("y = h(x)", seat.h)
        '''),
        _md(r"""
        ## 6. Lie derivatives — Eq. (17)

        Input–output linearization asks how often the output must be differentiated
        along the system's motion before the input shows up. The tool is the Lie
        derivative of a scalar function $h$ along a vector field $f$,
        $L_f h = \frac{\partial h}{\partial x} f$: the rate of change of $h$ when the
        state moves with velocity $f$. One derivative of the output gives
        $\dot y = L_f h + (L_g h)\,u$. If $L_g h \equiv 0$ the input is absent and we
        differentiate once more: $\ddot y = L_f^2 h + (L_g L_f h)\,u$.

        `feedback_linearize` computes these with SymPy Jacobians and tests each
        coefficient of $u$ for being identically zero.
        """),
        _code(r'''
        lin = feedback_linearize(seat)
        LABELS = {"Lf_h": "L_f h", "Lg_h": "L_g h", "LgLf_h": "L_g L_f h", "Lf2_h": "L_f^2 h"}
        for key, expr in lin.lie_derivatives.items():
            show(LABELS[key], expr)
        '''),
        _md(r"""
        ## 7. Relative degree

        $L_g h$ vanishes identically while $L_g L_f h = -K/(\delta^2 m_s)$ does not, so
        the input first appears in the second derivative of the output: the relative
        degree is 2. That equals the order of the seat subsystem, so the whole state is
        linearized and no internal (zero) dynamics are left over.

        The coefficient of $u$ is only undefined where a gap is zero, that is, where the
        armature would touch a magnet. The simulator stops a run with an error naming
        the time and the gap before that can happen.
        """),
        _code(r'''
        print(f"relative degree r = {lin.relative_degree}, system order n = {len(seat.x)}, "
              f"full-state linearization: {lin.full_state}")
        display(Markdown("The relative degree is not defined where:"))
        display(lin.degree.singular_set)
        '''),
        _md(r"""
        ## 8. The linearizing feedback — Eq. (18)

        Choosing $u = \alpha(x) + \beta(x)\,v$ with $\alpha = -L_f^2 h / (L_g L_f h)$ and
        $\beta = 1 / (L_g L_f h)$ makes $\ddot y = v$ exactly. $\alpha$ cancels the spring,
        damper and body-motion terms; $\beta$ undoes the position-dependent gain of the
        magnet. The new input $v$ is simply the seat acceleration we ask for, in m/s².
        """),
        _code(r'''
        show(r"\alpha(x)", lin.alpha)
        show(r"\beta(x)", lin.beta)
        '''),
        _md(r"""
        With the upper magnet active, only the sign of $g$ changes, and with it the signs
        of $\alpha$ and $\beta$. Since $u = i^2$ cannot be negative, each form is usable
        only where it gives $u \ge 0$, which is exactly the magnet selection of section 4.
        """),
        _code(r'''
        lin_upper = feedback_linearize(seat_subsystem("upper"))
        show(r"g_{\mathrm{upper}}(x)", lin_upper.system.g)
        show(r"\alpha_{\mathrm{upper}}(x)", lin_upper.alpha)
        show(r"\beta_{\mathrm{upper}}(x)", lin_upper.beta)
        '''),
        _md(r"""
        ## 9. New coordinates and the Brunovsky form — Eq. (19)–(23)

        The linearizing coordinates stack the output and its first $r - 1$ Lie
        derivatives, $z = \phi(x) = [h, L_f h]$. For the seat they coincide with the
        original state: $z_1 = z_s$ and $z_2 = \dot z_s$. In these coordinates the
        feedback-linearized seat is the Brunovsky canonical form of a double integrator,
        $\dot z = A z + B v$, $y = C z$:
        """),
        _code(r'''
        show(r"z = \phi(x)", lin.phi)
        show("A", lin.A)
        show("B", lin.B)
        show("C", lin.C)
        '''),
        _md(r"""
        ## 10. The symbolic proof

        That $u = \alpha + \beta v$ turns the seat into $\dot z = A z + B v$ is checked,
        not assumed. `feedback_linearize` puts the feedback into the nonlinear model,
        maps the state derivative into the new coordinates and subtracts the Brunovsky
        right-hand side:

        $$ r(x, v) = \frac{\partial \phi}{\partial x}\Big(f(x) + g(x)\big(\alpha(x) + \beta(x)\,v\big)\Big) - \big(A\,\phi(x) + B\,v\big). $$

        SymPy simplifies each entry. Both come out as exactly zero, for every state,
        every body motion and every parameter value with $\delta \ne 0$, so the
        linearization holds identically and not just at sample points.
        `feedback_linearize` raises an error when the residual does not vanish.
        """),
        _code(r'''
        show("r(x, v)", lin.residual)
        print(f"z' = A z + B v holds symbolically (proven): {lin.proven}")
        '''),
        _md(r"""
        ## 11. Controllability and observability (Sec. 3.1)

        A double integrator driven at its second state and observed at its first is
        controllable and observable, so state feedback can place its two closed-loop
        poles anywhere. python-control confirms the ranks of $[B\ \ AB]$ and
        $[C;\ CA]$:
        """),
        _code(r'''
        rc, ro = ranks(lin.A, lin.B, lin.C)
        print(f"rank [B, AB] = {rc}, rank [C; CA] = {ro}, order = {lin.A.shape[0]}")
        '''),
        _md(r"""
        **Next:** notebook 02 turns step-response specifications into poles and designs
        the two controllers that command $v$.
        """),
    ])


# --------------------------------------------------------------------------- notebook 02
def notebook_02() -> nbformat.NotebookNode:
    return _notebook("nb02", [
        _md(r"""
        # 2 · Controller design and verification

        Notebook 01 reduced the seat to a double integrator, $\ddot z_1 = v$, in which
        the new input $v$ is a commanded seat acceleration. This notebook designs the two
        controllers that the paper compares, both of which compute $v$:

        * **state feedback** with a prefilter, $v = L\,y_d - K_T z$, whose gains follow
          from step-response specifications (Sec. 3.1 of the paper);
        * **integral sliding mode** (ISMC), whose sliding surface is fixed by pole
          assignment and whose reaching law adds robustness to disturbances (Sec. 3.2).

        $y_d$ is the target seat position; in the road study of notebook 03 it is half
        of the body's displacement. Every design is then checked with python-control:
        gains recomputed with `place` and `acker`, step responses simulated and measured
        against the specifications. The gains printed in the paper are checked next to
        the ones derived here, and the verdicts are shown as they come out.
        """),
        _code(r'''
        %matplotlib inline
        import control
        import matplotlib.pyplot as plt
        import numpy as np
        import sympy as sp
        from IPython.display import Markdown, Math, display

        from emseat_sym.symbolic.design import (Specs, integral_sliding_mode, second_order_poles, spec_bounds,
                                                state_feedback, state_feedback_from_gains)
        from emseat_sym.symbolic.laws import controller_law, required_force
        from emseat_sym.symbolic.linearize import feedback_linearize
        from emseat_sym.symbolic.model import SYM, seat_subsystem
        from emseat_sym.params import Params
        from emseat_sym.reporting.report import format_number
        from emseat_sym.verify import analytic_step_metrics, check_design, check_ismc
        ''', _SHOW_HELPER, r'''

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


        p = Params()  # the paper's values
        c = p.control
        '''),
        _md(r"""
        ## 1. Specifications → bounds on ζ and ωn — Eq. (28)–(29)

        The specifications concern the closed loop's step response from $y_d$ to $y$:
        overshoot at most 3 %, peak time at most 0.15 s, and no steady-state error. For
        the standard second-order loop $\omega_n^2 / (s^2 + 2\zeta\omega_n s + \omega_n^2)$
        the overshoot depends on the damping ratio alone and the peak time on both
        parameters:

        $$ \sigma = e^{-\zeta\pi/\sqrt{1-\zeta^2}}, \qquad t_p = \frac{\pi}{\omega_n\sqrt{1-\zeta^2}}. $$

        `spec_bounds` solves these symbolically for the smallest admissible damping
        ratio and, at that damping, the smallest natural frequency.
        """),
        _code(r'''
        specs = Specs(c.overshoot_max, c.peak_time_max)
        bounds = spec_bounds(specs)
        show(r"\zeta_{\min}(\sigma)", bounds.zeta_formula)
        show(r"\omega_{n,\min}(\sigma, t_p)", bounds.wn_formula)
        show(r"\zeta_{\min}", bounds.zeta_min)
        show(r"\omega_{n,\min}", bounds.wn_min)
        print(f"zeta >= {float(bounds.zeta_min):.4f},  wn >= {float(bounds.wn_min):.2f} rad/s")
        '''),
        _md(r"""
        The paper states the damping bound as $\zeta \ge 0.74$. Rounding the bound
        *down* loosens it: at exactly 0.74 the overshoot is already above 3 %, which is
        why the toolkit keeps the exact expression.
        """),
        _code(r'''
        overshoot_074, _ = analytic_step_metrics(0.74, c.wn)
        print(f"overshoot at zeta = 0.74: {100 * overshoot_074:.2f} %")
        '''),
        _md(r"""
        ## 2. Chosen ζ and ωn → poles — Eq. (30)

        The design then takes $\zeta = 0.75$ and $\omega_n = 40$ rad/s, with some margin
        over both bounds. The closed-loop poles are
        $-\zeta\omega_n \pm j\,\omega_n\sqrt{1-\zeta^2}$:
        """),
        _code(r'''
        poles = second_order_poles(c.zeta, c.wn)
        show(r"s_{1,2}", poles)
        print("poles:", poles_text(poles))
        show(r"\omega_{n,\min}\ \text{at}\ \zeta = " + f"{c.zeta:g}",
             bounds.wn_min_at(c.zeta, c.peak_time_max))
        '''),
        _md(r"""
        Look at the imaginary part: $40\sqrt{1 - 0.75^2} = 10\sqrt{7} \approx 26.46$.
        The paper prints $-30 \pm 17.5j$ instead, and its polynomial
        $s^2 + 60s + 1206.25$ and gains $k_1 = 1206.25$, $k_2 = 60$ follow from those
        printed poles, not from the stated $\zeta$ and $\omega_n$. The toolkit therefore
        keeps two state-feedback designs: **derived**, from $\zeta = 0.75$ and
        $\omega_n = 40$, and **paper**, from the gains exactly as printed. Both are
        checked below, and the road study uses both.
        """),
        _md(r"""
        ## 3. Poles → gains and prefilter — Eq. (31)–(34)

        With $v = L\,y_d - k_1 z_1 - k_2 z_2$ the loop matrix is
        $A - BK_T = \begin{bmatrix} 0 & 1 \\ -k_1 & -k_2 \end{bmatrix}$, whose
        characteristic polynomial is $s^2 + k_2 s + k_1$. `state_feedback` matches its
        coefficients with $(s - s_1)(s - s_2)$. It then picks $L$ with the final-value
        theorem so that the static gain from $y_d$ to $y$ is one (zero steady-state
        error); for a double integrator that means $L = k_1$.
        """),
        _code(r'''
        derived = state_feedback(c.zeta, c.wn, name="derived")
        show(r"\det\big(sI - (A - BK_T)\big)", derived.char_poly)
        show("K_T = [k_1, k_2]", sp.Matrix([derived.k]))
        show("L", derived.L)
        show("v", derived.law)
        '''),
        _md(r"""
        The paper's printed gains, read the other way: the poles they place, and the
        damping ratio and natural frequency those poles imply.
        """),
        _code(r'''
        paper = state_feedback_from_gains(c.paper_k1, c.paper_k2, c.paper_L, name="paper")
        show(r"s^2 + k_2 s + k_1", paper.char_poly)
        show(r"s_{1,2}", paper.poles)
        show(r"\zeta", paper.zeta)
        show(r"\omega_n", paper.wn)
        print(f"paper's gains: zeta = {float(paper.zeta):.4f}, wn = {float(paper.wn):.4f} rad/s")
        '''),
        _md(r"""
        ## 4. Step responses from python-control

        Both loops as python-control state-space models (`closed_loop()` returns
        $A - BK_T$, $BL$ and $C$). A response meets the specifications if it peaks below
        the dotted line and to the left of the dashed one.
        """),
        _code(r'''
        sfc_loops = {
            f"derived (zeta = {c.zeta:g}, wn = {c.wn:g})": control.ss(*derived.closed_loop(), 0),
            "paper's printed gains (Eq. 34)": control.ss(*paper.closed_loop(), 0),
        }
        plot_steps(sfc_loops, specs)
        '''),
        _md(r"""
        ## 5. Both designs against the specifications

        `check_design` rebuilds each loop numerically, recomputes the gains for the same
        poles with `control.place` and `control.acker`, and measures overshoot and peak
        time with `control.step_info` on a grid fine enough to resolve the peak (the
        peak time it reports is a grid point). The closed-form values are listed as
        well. The verdict compares the measured values with the specifications as they
        are; nothing is tuned to make a design pass.
        """),
        _code(r'''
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
        '''),
        _md(r"""
        With the paper's parameters, the derived design meets both specifications. The
        printed gains are more heavily damped, so their overshoot is smaller, but they
        correspond to a lower natural frequency and peak later than 0.15 s.
        """),
        _md(r"""
        ## 6. Integral sliding mode — Eq. (35)–(47)

        The second controller acts on the tracking error $e = z_1 - y_d$ and its integral
        $\xi = \int_0^t e\,d\tau$. Its sliding surface

        $$ s = c_1 z_1 + z_2 + c_0\,\xi $$

        is a combination of states that the controller first drives to zero and then
        holds there. While $s \equiv 0$, also $\dot s = 0$; with $\dot z_1 = z_2$ and
        $\dot z_2 = v$ that gives the motion on the surface,
        $\ddot z_1 + c_1 \dot z_1 + c_0 z_1 = c_0 y_d$. So $c_0$ and $c_1$ follow from
        pole placement for this second-order motion; the paper puts the poles at
        $-40 \pm 20j$. The integral term gives zero steady-state error without a
        prefilter.

        The control has two parts: the *equivalent control* $v_{eq}$, which is the $v$
        that keeps $\dot s = 0$, and a *switching part* $v_s$ taken from the reaching law
        $\dot s = -\varepsilon\,\mathrm{sgn}(s) - \lambda s$, which pulls the state back to
        the surface after a disturbance. With $V = s^2/2$ the law gives
        $\dot V = -\varepsilon |s| - \lambda s^2 \le 0$, so the surface attracts.
        """),
        _code(r'''
        pole = complex(c.ismc_pole_re, c.ismc_pole_im)
        sm = integral_sliding_mode((pole, pole.conjugate()), c.epsilon, c.lam)
        show(r"\text{sliding poles}", sm.poles)
        show(r"s^2 + c_1 s + c_0", sm.sliding_poly)
        show("e", sm.error)
        show("s", sm.surface)
        show(r"\dot s", sm.surface_rate)
        show(r"v_{eq}", sm.v_eq)
        show(r"v_s", sm.v_s)
        show(r"v = v_{eq} + v_s", sm.law)
        print(f"c0 = {fmt(sm.c0)}, c1 = {fmt(sm.c1)}, epsilon = {fmt(sm.epsilon)}, lambda = {fmt(sm.lam)}")
        '''),
        _md(r"""
        ## 7. The ISMC closed loop and its poles

        Leave out the discontinuous term $\varepsilon\,\mathrm{sgn}(s)$ (with
        $\varepsilon = 10^{-4}$ it is tiny) and the loop is linear in $[z_1, z_2, \xi]$.
        Its poles are the two sliding poles and $-\lambda$, the rate at which the
        reaching law removes an offset from the surface. The transfer function from
        $y_d$ to $z_1$ has a zero at $-\lambda$ that cancels that pole, so the step
        response is that of the sliding poles alone.
        """),
        _code(r'''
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
        '''),
        _md(r"""
        The specifications of Sec. 3.1 were written for the state-feedback loop; judging
        the ISMC loop by them is this toolkit's own check. Its poles $-40 \pm 20j$ are
        well damped ($\zeta \approx 0.89$), but the peak comes at
        $\pi / 20 \approx 0.157$ s, just after the 0.15 s limit.
        """),
        _code(r'''
        plot_steps({**sfc_loops, "ISMC, linear part": ismc_sys}, specs)
        '''),
        _md(r"""
        ## 8. From v to coil currents — Eq. (24) and (27)

        Whatever law computes $v$, the linearizing feedback turns it into a magnet force
        and the force into a current. From $u = \alpha + \beta v$ and $F = K u/\delta^2$,
        the force the magnets must supply (positive downward) is:
        """),
        _code(r'''
        lin = feedback_linearize(seat_subsystem("lower"))
        show("F", required_force(lin))
        '''),
        _md(r"""
        Its sign picks the magnet, that magnet's gap sets the current
        $i = \delta\sqrt{|F|/K}$, and the supply caps it at $i_{\max} = 5$ A. For the
        derived state-feedback design with $y_d = 0.5\,z_c$, in terms of the measured
        seat and body motion:
        """),
        _code(r'''
        law = controller_law("sfc_derived", derived.law, c.ratio, lin)
        show("F", law.force)
        show(r"i_{\mathrm{lower}}", law.i_lower)
        show(r"i_{\mathrm{upper}}", law.i_upper)
        '''),
        _md(r"""
        **Next:** notebook 03 turns these laws, together with the plant, into C and runs
        the road study.
        """),
    ])


# --------------------------------------------------------------------------- notebook 03
def notebook_03() -> nbformat.NotebookNode:
    return _notebook("nb03", [
        _md(r"""
        # 3 · Generated C and the class C road study

        The last stage takes the derived controllers to numbers. For each controller,
        `emseat_sym` builds the closed loop (the full three-mass plant, the sampled
        current law with magnet selection and current limit, and a disturbance input)
        as a CasADi expression graph. CasADi writes it out as C, the system C compiler
        builds a shared object, and CasADi loads it back. A whole 30 s run, 30 000 RK4
        steps of 1 ms, is then one call into compiled code.

        The study follows Sec. 4–5 of the paper: an ISO 8608 class C road at 60 km/h,
        four controllers (passive seat, state feedback with the paper's printed gains,
        state feedback with the derived gains, integral sliding mode), each without and
        with a pulse force on the seat. The figures mirror the paper's Figs. 10 and
        12–18, and a table puts the paper's numbers beside this run's.
        """),
        _code(r'''
        %matplotlib inline

        from IPython.display import Markdown, display

        from emseat_sym.backends.closed_loop import OUTPUT_NAMES, closed_loop
        from emseat_sym.toolchain.codegen import build_function, default_cache_dir, find_compiler
        from emseat_sym.embedded.embed import controller_source
        from emseat_sym.params import Params
        from emseat_sym.derivation import derive
        from emseat_sym.reporting.plots import study_figures
        from emseat_sym.reporting.report import MEASURES, RUN_LABELS, comparison_rows, figure_caption, format_number
        from emseat_sym.study.simulate import RUNS, run_study, study_results, study_traces

        p = Params()  # the paper's values
        print(f"road: ISO 8608 class {p.road.road_class} at {p.road.speed_kmh:g} km/h, "
              f"seed {p.road.seed}, white-noise convention '{p.road.noise_convention}'")
        print(f"integration: RK4, dt = {p.sim.dt:g} s, {p.sim.t_end:g} s -> {p.n_steps} steps")
        print(f"disturbance: {p.disturbance.d_amp:g} N on the seat (positive downward), every "
              f"{p.disturbance.d_period:g} s for {100 * p.disturbance.d_width:g} % of the period")
        '''),
        _md(r"""
        ## 1. One closed loop, from SymPy to C

        Take the integral sliding-mode law of notebook 02. `closed_loop` converts its
        SymPy expressions and those of the plant to CasADi by walking the expression
        tree (no printing and re-parsing of text) and assembles one sample period: the
        controller samples the state and holds its two currents while RK4 advances the
        plant by `dt`. `run` folds that step over every sample of a run. Their
        signatures:
        """),
        _code(r'''
        d = derive(p)
        loop = closed_loop(d.laws["ismc"], p.sim.dt)
        run_fn = loop.run(p.n_steps)
        for f in (loop.controller, loop.step, run_fn):
            print(f)
        print("rows of y, per sample:", ", ".join(OUTPUT_NAMES))
        '''),
        _md(r"""
        `build_function` writes the C source, compiles it into a shared object whose
        file name carries a hash of the source, the flags and the compiler, and loads it
        with `casadi.external`. A second call with the same source finds the object in
        the cache and does not compile again. Without a C compiler it would fall back,
        with a warning, to CasADi's own virtual machine, and `engine` would read
        `casadi_vm` instead of `c`.
        """),
        _code(r'''
        print("C compiler:", find_compiler())
        print("cache directory:", default_cache_dir())
        built = build_function(run_fn)
        print("engine:", built.engine)
        print("shared object:", built.so_path)
        print("SHA-256 of the generated C:", built.source_sha256)
        '''),
        _md(r"""
        The controller alone is also printed as standalone C for a microcontroller
        (`emseat codegen`, module `embed`): SymPy's C printer writes the same current
        laws as plain C99 with every parameter and gain in one documented struct; it
        allocates nothing and needs only `math.h`. The public part of its header:
        """),
        _code(r'''
        sources = controller_source(d)
        header = sources["emseat_controller.h"]
        print("\n".join(line for line in header.splitlines()
                        if line.startswith(("double ", "emseat_params_t ", "typedef"))))
        print(f"emseat_controller.c: {len(sources['emseat_controller.c'].splitlines())} lines")
        '''),
        _md(r"""
        ## 2. The study: eight runs

        `run_study` does the above for all four controllers (the ISMC object is already
        in the cache), generates the road from filtered white noise, runs every
        controller on the same road with and without the disturbance, and checks every
        run for the armature touching a magnet. `study_results` measures the runs;
        `study_figures` draws them.
        """),
        _code(r'''
        study = run_study(p, derivation=d)
        print("engine:", study.engine)
        for stage, seconds in study.seconds.items():
            print(f"{stage}: {seconds:.2f} s")
        results = study_results(study)
        figs = study_figures(study_traces(study), ratio=p.control.ratio, i_max=p.magnet.i_max)


        def show_fig(name):
            """Display one of the study's figures under its caption."""
            display(Markdown(f"**{figure_caption(name)}**"))
            display(figs[name])
        '''),
        _md(r"""
        ## 3. The road — Fig. 10

        The road height under the tire. The paper generated its road in Simulink; here
        the white noise is scaled so that the road's spectrum matches ISO 8608 (the
        README explains the two scalings). The two roads are therefore alike in their
        statistics, not the same signal.
        """),
        _code(r'''
        show_fig("fig10_road.png")
        print(f"road RMS: {format_number(results['road']['rms_m'])} m")
        '''),
        _md(r"""
        ## 4. No disturbance — Figs. 12–14

        Seat displacement against the target $y_d = 0.5\,z_c$ for state feedback (with
        the paper's gains, as in the paper) and for ISMC, then the seat acceleration of
        both beside the passive seat.
        """),
        _code(r'''
        for name in ("fig12_tracking_sfc_clean.png", "fig13_tracking_ismc_clean.png",
                     "fig14_acceleration_clean.png"):
            show_fig(name)
        '''),
        _md(r"""
        ## 5. With the disturbance — Figs. 15–17

        Now a force pushes the seat down for 0.75 s of every 5 s. It enters the seat's
        equation directly, and the linearizing feedback does not know about it, so it is
        not cancelled. State feedback has no integral action and lets the seat sag for
        as long as each pulse lasts; the integral term and the reaching law of ISMC work
        the seat back to its target.
        """),
        _code(r'''
        for name in ("fig15_tracking_sfc_disturbed.png", "fig16_tracking_ismc_disturbed.png",
                     "fig17_acceleration_disturbed.png"):
            show_fig(name)
        '''),
        _md(r"""
        ## 6. Magnet currents — Fig. 18

        Upper and lower coil currents without disturbance. At any instant at most one
        coil carries current; the dotted line is the 5 A supply limit.
        """),
        _code(r'''
        show_fig("fig18_currents_clean.png")
        '''),
        _md(r"""
        ## 7. Beyond the paper

        Figures with no counterpart in the paper: tracking with the derived
        state-feedback gains ($\zeta = 0.75$, $\omega_n = 40$), and power spectral
        densities of the seat acceleration, with the 4–8 Hz band shaded in which people
        are most sensitive to vertical vibration.
        """),
        _code(r'''
        for name in figs:
            if name.startswith("figX"):
                show_fig(name)
        '''),
        _md(r"""
        ## 8. The paper's numbers beside this run's

        The paper gives numbers for the undisturbed case only: the seat acceleration RMS
        and its reduction against the passive seat, the mean and variance of the tracking
        error, and the energy drawn from the 48 V battery in an hour. Its state-feedback
        numbers come from the gains it prints, so they sit beside the `sfc` run. Expect
        agreement in kind rather than in digits: the road is another realization of the
        same spectrum, and the paper does not state every detail of its Simulink set-up,
        such as the white-noise power or how its error statistics were taken.
        """),
        _code(r'''
        lines = ["| Quantity | Unit | Paper | This run | This run / paper |",
                 "|:---|:---|---:|---:|---:|"]
        lines += [f"| {r['label']} | {r['unit']} | {format_number(r['paper'], sig=7, strip=True)} | "
                  f"{format_number(r['value'])} | {format_number(r['ratio'])} |"
                  for r in comparison_rows(results)]
        display(Markdown("\n".join(lines)))
        '''),
        _md(r"""
        The disturbed case, which the paper shows only as figures, for every controller
        (the reduction is against the passive seat under the same disturbance):
        """),
        _code(r'''
        keys = ("acc_rms", "acc_reduction_pct", "err_mean", "err_var", "energy_J_per_h")
        lines = ["| Controller | " + " | ".join(f"{MEASURES[k][0]} ({MEASURES[k][1]})" for k in keys) + " |",
                 "|:---|" + "---:|" * len(keys)]
        lines += [f"| {RUN_LABELS[run]} | "
                  + " | ".join(format_number(results["runs"][run]["disturbed"][k]) for k in keys) + " |"
                  for run in RUNS]
        display(Markdown("\n".join(lines)))
        '''),
        _md(r"""
        `emseat reproduce` (or `make reproduce`) runs this same study and writes
        `results.json`, the traces, these figures and a Markdown report to `out/`.
        """),
    ])


# --------------------------------------------------------------------------- writing
NOTEBOOKS = {
    "01_model_and_feedback_linearization.ipynb": notebook_01,
    "02_controller_design_and_verification.ipynb": notebook_02,
    "03_c_road_simulation.ipynb": notebook_03,
}


def notebook_text(name: str) -> str:
    """The exact file contents of notebook ``name`` (validated, newline-terminated)."""
    nb = NOTEBOOKS[name]()
    nbformat.validate(nb)
    text = nbformat.writes(nb, version=NBFORMAT)
    return text if text.endswith("\n") else text + "\n"


def _write_atomic(path: Path, text: str) -> None:
    """Write via a sibling temporary file and ``os.replace`` (umask permissions, not 0600)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        with open(tmp, "x", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true",
                        help="write nothing; exit 1 if a committed notebook differs")
    args = parser.parse_args(argv)
    stale = []
    for name in NOTEBOOKS:
        path = HERE / name
        text = notebook_text(name)
        current = path.read_text(encoding="utf-8") if path.exists() else None
        if current == text:
            continue
        stale.append(name)
        if not args.check:
            _write_atomic(path, text)
            print(f"wrote {path}")
    if args.check and stale:
        print("out of date (run python notebooks/build_notebooks.py): " + ", ".join(stale),
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

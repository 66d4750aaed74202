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
# # 1 · Seat model and feedback linearization
#
# This notebook is a guided tour of the symbolic half of `emseat_sym`
# (`emseat_sym.symbolic.model` and `emseat_sym.symbolic.linearize`). It starts from a quarter-car
# model with a seat on top, adds an electromagnetic actuator between the seat and
# the car body, and ends with a change of input and coordinates under which the
# nonlinear seat dynamics become exactly a double integrator.
#
# Equation numbers in the headings point to the paper the toolkit reproduces, an
# electromagnetic active seat suspension controlled by state feedback and by
# integral sliding mode. You do not need the paper to follow along: each step is
# explained for a reader who knows state-space control.
#
# Nothing below is typed in. Each code cell calls the package and displays what it
# returns, so when the package changes, the next run of this notebook shows it.

# %% [markdown]
# **Setup.** `NAMES` only changes how a few symbols are typeset (the velocities
# `dz_s`, `dz_c`, `dz_t` as $\dot z_s, \dot z_c, \dot z_t$, and the distance
# between the two magnet faces `gap_total` as $\delta_{\mathrm{tot}}$); `show`
# displays `lhs = expr` as rendered mathematics.

# %%
import sympy as sp
from IPython.display import Markdown, Math, display

import emseat_sym as es

# Not part of the public API (yet): the model's building blocks and the rank check.
from emseat_sym import coefficient_K, force_law, gaps, magnet_for_force, plant_rhs, ranks, SYM

NAMES = {sp.Symbol(f"dz_{w}", real=True): rf"\dot{{z}}_{{{w}}}" for w in "sct"}
NAMES[SYM["gap_total"]] = r"\delta_{\mathrm{tot}}"
sp.init_printing(use_latex="mathjax", symbol_names=NAMES)


def show(lhs, expr):
    """Display ``lhs = expr`` as rendered mathematics (``lhs`` is LaTeX already)."""
    display(Math(lhs + " = " + sp.latex(expr, symbol_names=NAMES)))


# %% [markdown]
# ## 1. The passive seat–body–tire model — Eq. (1)
#
# Three masses are stacked on springs and dampers: the wheel ($m_t$) rides on the
# road through the tire stiffness $k_t$; the body ($m_c$) rides on the wheel
# through the main suspension ($k_c$, $c_c$); the seat with its occupant ($m_s$)
# rides on the body through the seat suspension ($k_s$, $c_s$). The displacements
# $z_t, z_c, z_s$ point upward and are measured from static equilibrium, so
# gravity drops out. The road height $z_r$ is the only input.
#
# `equations_of_motion` does not hold these equations as text. It writes the
# kinetic energy, the spring potential and a Rayleigh dissipation function and
# applies Lagrange's equations; each result has a mass times its acceleration on
# the left and the forces on that mass on the right.

# %%
for eq in es.equations_of_motion(with_magnet=False):
    display(eq)

# %% [markdown]
# ## 2. The electromagnet — Eq. (2)–(5) and (7)
#
# The actuator is a pair of electromagnets fixed to the body, one above and one
# below an iron armature that moves with the seat. Under the usual idealisations
# (no flux leakage, iron far more permeable than air, field lines straight across
# a small gap) the pull of one magnet grows with the square of its coil current
# $i$ and falls with the square of its air gap $\delta$. The vacuum permeability
# $\mu_0$, the number of turns $N$ and the pole area $S$ are lumped into one
# coefficient $K$; the study uses $K = 12\ \mathrm{N\,m^2/A^2}$. Putting the
# second line into the first gives the paper's Eq. (5).

# %%
show("F", force_law())
show("K", coefficient_K())

# %% [markdown]
# ## 3. The model with the magnet force — Eq. (6)
#
# Because the magnets sit on the body, their force acts between seat and body:
# $-F$ on the seat and $+F$ on the body. Here $F > 0$ means a pull on the seat
# **downward** (the lower magnet) and $F < 0$ a pull upward (the upper magnet).
# The same Lagrangian with $F$ as a generalised force gives Eq. (6). The
# simulations of notebook 03 also push on the seat with an external disturbance
# $d$ (positive downward); the last line shows the seat's equation with it.

# %%
for eq in es.equations_of_motion(with_magnet=True):
    display(eq)
display(es.equations_of_motion(with_magnet=True, with_disturbance=True)[0])

# %% [markdown]
# In first-order form, with six states and the inputs $z_r$, $F$ and $d$, this is
# the plant that the simulator integrates:

# %%
X, inputs, rhs = plant_rhs()
show(r"\frac{d}{dt}" + sp.latex(X, symbol_names=NAMES), rhs)
print("inputs:", ", ".join(str(q) for q in inputs))

# %% [markdown]
# ## 4. Air gaps and the choice of magnet — Eq. (9)–(11)
#
# With the occupant seated, the armature rests $z_0 = 0.2$ m below the upper
# magnet, and the two magnet faces are $\delta_{\mathrm{tot}} = 0.4$ m apart. When
# the seat moves relative to the body, one gap closes as the other opens:

# %%
g = gaps()
show(r"\delta_u", g["upper"])
show(r"\delta_d", g["lower"])

# %% [markdown]
# A magnet can only attract, so the sign of the force the controller wants
# decides which coil is powered; the other carries no current. A downward pull
# ($F > 0$) comes from the lower magnet across $\delta_d$, an upward pull from the
# upper magnet across $\delta_u$:

# %%
print(f"F > 0 -> {magnet_for_force(1.0)} magnet;  F < 0 -> {magnet_for_force(-1.0)} magnet")

# %% [markdown]
# ## 5. The seat subsystem in control-affine form — Eq. (12)–(16)
#
# For control design only the seat's equation matters. The body motion $z_c$,
# $\dot z_c$ is measured and treated as a known external signal, which leaves a
# second-order system in $x = [x_1, x_2] = [z_s, \dot z_s]$. Two choices make it
# affine in the input, $\dot x = f(x) + g(x)\,u$:
#
# * the input is the squared current, $u = i^2$, so the magnet force $K u/\delta^2$
#   is linear in $u$;
# * the active gap is kept as an unspecified function $\delta(x_1)$ of the seat
#   position. It is $\delta_d$ or $\delta_u$ depending on the magnet, and the
#   linearization goes through without knowing which.
#
# The output is the seat position, $y = h(x) = x_1$. `seat_subsystem` derives $f$
# and $g$ from the seat's equation of motion above (lower magnet, $F > 0$).

# %%
seat = es.seat_subsystem("lower")
show("x", seat.x)
show(r"\dot x", seat.rhs())
show("f(x)", seat.f)
show("g(x)", seat.g)
show("y = h(x)", seat.h)

# %% [markdown]
# ## 6. Lie derivatives — Eq. (17)
#
# Input–output linearization asks how often the output must be differentiated
# along the system's motion before the input shows up. The tool is the Lie
# derivative of a scalar function $h$ along a vector field $f$,
# $L_f h = \frac{\partial h}{\partial x} f$: the rate of change of $h$ when the
# state moves with velocity $f$. One derivative of the output gives
# $\dot y = L_f h + (L_g h)\,u$. If $L_g h \equiv 0$ the input is absent and we
# differentiate once more: $\ddot y = L_f^2 h + (L_g L_f h)\,u$.
#
# `feedback_linearize` computes these with SymPy Jacobians and tests each
# coefficient of $u$ for being identically zero.

# %%
lin = es.feedback_linearize(seat)
LABELS = {"Lf_h": "L_f h", "Lg_h": "L_g h", "LgLf_h": "L_g L_f h", "Lf2_h": "L_f^2 h"}
for key, expr in lin.lie_derivatives.items():
    show(LABELS[key], expr)

# %% [markdown]
# ## 7. Relative degree
#
# $L_g h$ vanishes identically while $L_g L_f h = -K/(\delta^2 m_s)$ does not, so
# the input first appears in the second derivative of the output: the relative
# degree is 2. That equals the order of the seat subsystem, so the whole state is
# linearized and no internal (zero) dynamics are left over.
#
# The coefficient of $u$ is only undefined where a gap is zero, that is, where the
# armature would touch a magnet. The simulator stops a run with an error naming
# the time and the gap before that can happen.

# %%
print(f"relative degree r = {lin.relative_degree}, system order n = {len(seat.x)}, "
      f"full-state linearization: {lin.full_state}")
display(Markdown("The relative degree is not defined where:"))
display(lin.degree.singular_set)

# %% [markdown]
# ## 8. The linearizing feedback — Eq. (18)
#
# Choosing $u = \alpha(x) + \beta(x)\,v$ with $\alpha = -L_f^2 h / (L_g L_f h)$ and
# $\beta = 1 / (L_g L_f h)$ makes $\ddot y = v$ exactly. $\alpha$ cancels the spring,
# damper and body-motion terms; $\beta$ undoes the position-dependent gain of the
# magnet. The new input $v$ is simply the seat acceleration we ask for, in m/s².

# %%
show(r"\alpha(x)", lin.alpha)
show(r"\beta(x)", lin.beta)

# %% [markdown]
# With the upper magnet active, only the sign of $g$ changes, and with it the signs
# of $\alpha$ and $\beta$. Since $u = i^2$ cannot be negative, each form is usable
# only where it gives $u \ge 0$, which is exactly the magnet selection of section 4.

# %%
lin_upper = es.feedback_linearize(es.seat_subsystem("upper"))
show(r"g_{\mathrm{upper}}(x)", lin_upper.system.g)
show(r"\alpha_{\mathrm{upper}}(x)", lin_upper.alpha)
show(r"\beta_{\mathrm{upper}}(x)", lin_upper.beta)

# %% [markdown]
# ## 9. New coordinates and the Brunovsky form — Eq. (19)–(23)
#
# The linearizing coordinates stack the output and its first $r - 1$ Lie
# derivatives, $z = \phi(x) = [h, L_f h]$. For the seat they coincide with the
# original state: $z_1 = z_s$ and $z_2 = \dot z_s$. In these coordinates the
# feedback-linearized seat is the Brunovsky canonical form of a double integrator,
# $\dot z = A z + B v$, $y = C z$:

# %%
show(r"z = \phi(x)", lin.phi)
show("A", lin.A)
show("B", lin.B)
show("C", lin.C)

# %% [markdown]
# ## 10. The symbolic proof
#
# That $u = \alpha + \beta v$ turns the seat into $\dot z = A z + B v$ is checked,
# not assumed. `feedback_linearize` puts the feedback into the nonlinear model,
# maps the state derivative into the new coordinates and subtracts the Brunovsky
# right-hand side:
#
# $$ r(x, v) = \frac{\partial \phi}{\partial x}\Big(f(x) + g(x)\big(\alpha(x) + \beta(x)\,v\big)\Big) - \big(A\,\phi(x) + B\,v\big). $$
#
# SymPy simplifies each entry. Both come out as exactly zero, for every state,
# every body motion and every parameter value with $\delta \ne 0$, so the
# linearization holds identically and not just at sample points.
# `feedback_linearize` raises an error when the residual does not vanish.

# %%
show("r(x, v)", lin.residual)
print(f"z' = A z + B v holds symbolically (proven): {lin.proven}")

# %% [markdown]
# ## 11. Controllability and observability (Sec. 3.1)
#
# A double integrator driven at its second state and observed at its first is
# controllable and observable, so state feedback can place its two closed-loop
# poles anywhere. python-control confirms the ranks of $[B\ \ AB]$ and
# $[C;\ CA]$:

# %%
rc, ro = ranks(lin.A, lin.B, lin.C)
print(f"rank [B, AB] = {rc}, rank [C; CA] = {ro}, order = {lin.A.shape[0]}")

# %% [markdown]
# **Next:** notebook 02 turns step-response specifications into poles and designs
# the two controllers that command $v$.

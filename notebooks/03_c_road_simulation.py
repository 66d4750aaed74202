# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.8
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 3 · Generated C and the class C road study
#
# The last stage takes the derived controllers to numbers. For each controller,
# `emseat_sym` builds the closed loop (the full three-mass plant, the sampled
# current law with magnet selection and current limit, and a disturbance input)
# as a CasADi expression graph. CasADi writes it out as C, the system C compiler
# builds a shared object, and CasADi loads it back. A whole 30 s run, 30 000 RK4
# steps of 1 ms, is then one call into compiled code.
#
# The study follows Sec. 4–5 of the paper: an ISO 8608 class C road at 60 km/h,
# four controllers (passive seat, state feedback with the paper's printed gains,
# state feedback with the derived gains, integral sliding mode), each without and
# with a pulse force on the seat. The figures mirror the paper's Figs. 10 and
# 12–18, and a table puts the paper's numbers beside this run's.

# %%
# %matplotlib inline

from IPython.display import Markdown, display

import emseat_sym as es

# Not part of the public API (yet): signal names, the compiler look-up, the report's tables.
from emseat_sym import comparison_rows, default_cache_dir, figure_caption, find_compiler, find_run, format_number, MEASURES, OUTPUT_NAMES

p = es.Params()  # the paper's values
print(f"road: ISO 8608 class {p.road.road_class} at {p.road.speed_kmh:g} km/h, "
      f"seed {p.road.seed}, white-noise convention '{p.road.noise_convention}'")
print(f"integration: RK4, dt = {p.sim.dt:g} s, {p.sim.t_end:g} s -> {p.n_steps} steps")
print(f"disturbance: {p.disturbance.d_amp:g} N on the seat (positive downward), every "
      f"{p.disturbance.d_period:g} s for {100 * p.disturbance.d_width:g} % of the period")

# %% [markdown]
# ## 1. One closed loop, from SymPy to C
#
# Take the integral sliding-mode law of notebook 02. `closed_loop` converts its
# SymPy expressions and those of the plant to CasADi by walking the expression
# tree (no printing and re-parsing of text) and assembles one sample period: the
# controller samples the state and holds its two currents while RK4 advances the
# plant by `dt`. `run` folds that step over every sample of a run. Their
# signatures:

# %%
d = es.derive(p)
loop = es.closed_loop(d.laws[find_run("ismc").name], p.sim.dt)
run_fn = loop.run(p.n_steps)
for f in (loop.controller, loop.step, run_fn):
    print(f)
print("rows of y, per sample:", ", ".join(OUTPUT_NAMES))

# %% [markdown]
# `build_function` writes the C source, compiles it into a shared object whose
# file name carries a hash of the source, the flags and the compiler, and loads it
# with `casadi.external`. A second call with the same source finds the object in
# the cache and does not compile again. Without a C compiler it would fall back,
# with a warning, to CasADi's own virtual machine, and `engine` would read
# `casadi_vm` instead of `c`.

# %%
print("C compiler:", find_compiler())
print("cache directory:", default_cache_dir())
built = es.build_function(run_fn)
print("engine:", built.engine)
print("shared object:", built.so_path)
print("SHA-256 of the generated C:", built.source_sha256)

# %% [markdown]
# The controller alone is also printed as standalone C for a microcontroller
# (`emseat codegen`, module `embed`): SymPy's C printer writes the same current
# laws as plain C99 with every parameter and gain in one documented struct; it
# allocates nothing and needs only `math.h`. The public part of its header:

# %%
sources = es.controller_source(d)
header = sources["emseat_controller.h"]
print("\n".join(line for line in header.splitlines()
                if line.startswith(("double ", "emseat_params_t ", "typedef"))))
print(f"emseat_controller.c: {len(sources['emseat_controller.c'].splitlines())} lines")

# %% [markdown]
# ## 2. The study: eight runs
#
# `run_study` does the above for all four controllers (each from its law's form, the
# gains an input of the compiled run), generates the road from filtered white noise, runs every
# controller on the same road with and without the disturbance, and checks every
# run for the armature touching a magnet. `study_results` measures the runs;
# `study_figures` draws them.

# %%
study = es.run_study(p, derivation=d)
print("engine:", study.engine)
for stage, seconds in study.seconds.items():
    print(f"{stage}: {seconds:.2f} s")
results = es.study_results(study)
figs = es.study_figures(es.study_traces(study), ratio=p.control.ratio, i_max=p.magnet.i_max)


def show_fig(name):
    """Display one of the study's figures under its caption."""
    display(Markdown(f"**{figure_caption(name)}**"))
    display(figs[name])


# %% [markdown]
# ## 3. The road — Fig. 10
#
# The road height under the tire. The paper generated its road in Simulink; here
# the white noise is scaled so that the road's spectrum matches ISO 8608 (the
# README explains the two scalings). The two roads are therefore alike in their
# statistics, not the same signal.

# %%
show_fig("fig10_road.png")
print(f"road RMS: {format_number(results['road']['rms_m'])} m")

# %% [markdown]
# ## 4. No disturbance — Figs. 12–14
#
# Seat displacement against the target $y_d = 0.5\,z_c$ for state feedback (with
# the paper's gains, as in the paper) and for ISMC, then the seat acceleration of
# both beside the passive seat.

# %%
for name in ("fig12_tracking_sfc_clean.png", "fig13_tracking_ismc_clean.png",
             "fig14_acceleration_clean.png"):
    show_fig(name)

# %% [markdown]
# ## 5. With the disturbance — Figs. 15–17
#
# Now a force pushes the seat down for 0.75 s of every 5 s. It enters the seat's
# equation directly, and the linearizing feedback does not know about it, so it is
# not cancelled. State feedback has no integral action and lets the seat sag for
# as long as each pulse lasts; the integral term and the reaching law of ISMC work
# the seat back to its target.

# %%
for name in ("fig15_tracking_sfc_disturbed.png", "fig16_tracking_ismc_disturbed.png",
             "fig17_acceleration_disturbed.png"):
    show_fig(name)

# %% [markdown]
# ## 6. Magnet currents — Fig. 18
#
# Upper and lower coil currents without disturbance. At any instant at most one
# coil carries current; the dotted line is the 5 A supply limit.

# %%
show_fig("fig18_currents_clean.png")

# %% [markdown]
# ## 7. Beyond the paper
#
# Figures with no counterpart in the paper: tracking with the derived
# state-feedback gains ($\zeta = 0.75$, $\omega_n = 40$), and power spectral
# densities of the seat acceleration, with the 4–8 Hz band shaded in which people
# are most sensitive to vertical vibration.

# %%
for name in figs:
    if name.startswith("figX"):
        show_fig(name)

# %% [markdown]
# ## 8. The paper's numbers beside this run's
#
# The paper gives numbers for the undisturbed case only: the seat acceleration RMS
# and its reduction against the passive seat, the mean and variance of the tracking
# error, and the energy drawn from the 48 V battery in an hour. Its state-feedback
# numbers come from the gains it prints, so they sit beside the `sfc` run. Expect
# agreement in kind rather than in digits: the road is another realization of the
# same spectrum, and the paper does not state every detail of its Simulink set-up,
# such as the white-noise power or how its error statistics were taken.

# %%
lines = ["| Quantity | Unit | Paper | This run | This run / paper |",
         "|:---|:---|---:|---:|---:|"]
lines += [f"| {r['label']} | {r['unit']} | {format_number(r['paper'], sig=7, strip=True)} | "
          f"{format_number(r['value'])} | {format_number(r['ratio'])} |"
          for r in comparison_rows(results)]
display(Markdown("\n".join(lines)))

# %% [markdown]
# The disturbed case, which the paper shows only as figures, for every controller that
# runs in it (the reduction is against the passive seat under the same disturbance):

# %%
keys = ("acc_rms", "acc_reduction_pct", "err_mean", "err_var", "energy_J_per_h")
lines = ["| Controller | " + " | ".join(f"{MEASURES[k][0]} ({MEASURES[k][1]})" for k in keys) + " |",
         "|:---|" + "---:|" * len(keys)]
lines += [f"| {es.RUNS[run].label} | "
          + " | ".join(format_number(results["runs"][run]["disturbed"][k]) for k in keys) + " |"
          for run in results["runs"] if "disturbed" in results["runs"][run]]
display(Markdown("\n".join(lines)))

# %% [markdown]
# `emseat reproduce` (or `make reproduce`) runs this same study and writes
# `results.json`, the traces, the paper's figures and a Markdown report to `out/`;
# `emseat reproduce --figures all` draws the ones beyond the paper too.

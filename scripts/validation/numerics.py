"""Numerics of the built-in CFD: plane Poiseuille flow, the Re = 100
lid-driven cavity against Ghia, Ghia & Shin (1982), and the orders of
accuracy in space (manufactured solution) and time (decaying shear wave)
(tests/cfd/; docs/cfd.md "Verification")."""
import math

from report import Check, column, read_table, run_gtests, save_figure

NAME = "numerics"
TITLE = "Numerics: Poiseuille, Ghia cavity, orders of accuracy"
TESTS = [("tests/cfd/winnow_cfd_tests",
          "CfdPoiseuille.*:CfdCavity.*:CfdStress.ManufacturedVariableVoidFractionSecondOrder:"
          "CfdTimeOrder.ShearWaveEulerFirstBdf2SecondOrder")]


def order(e_coarse, e_fine, ratio=2.0):
    return math.log(e_coarse / e_fine) / math.log(ratio)


def run(ctx, threads):
    return run_gtests(ctx, NAME, TESTS[0][0], TESTS[0][1], threads)


def page(ctx, plt):
    data = ctx.data(NAME)
    checks = []
    # Poiseuille.
    prof = read_table(data, "poiseuille_stretched_profile")
    worst = max(abs(r["u"] - r["exact"]) for r in prof) / max(r["exact"] for r in prof)
    checks.append(Check("Poiseuille, stretched 20-cell grid: largest error / u_max", worst, 0.0, 0.01, relative=False,
                        reference_name="(exact profile)"))
    conv = read_table(data, "poiseuille_convergence")
    for key, label in (("uniform_error", "uniform"), ("stretched_error", "stretched")):
        for a, b in zip(conv[1:], conv[2:]):
            checks.append(Check(f"Poiseuille, {label} grid: observed order, {a['cells']:.0f} → {b['cells']:.0f} cells",
                                order(a[key], b[key]), 2.0, 0.2, at_least=True, reference_name="(second order)"))
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    ys = [i / 100 for i in range(101)]
    ax[0].plot([4 * y * (1 - y) for y in ys], ys, "k-", lw=3, alpha=0.3, label="exact, G y (H − y) / (2μ)")
    ax[0].plot(column(prof, "u"), column(prof, "y"), "C0o", ms=4, label="Winnow, 20 cells stretched to the walls")
    ax[0].set(xlabel="u / u_max", ylabel="y / H", title="plane Poiseuille flow")
    n = column(conv, "cells")
    ax[1].loglog(n, column(conv, "uniform_error"), "C0o-", label="uniform grid")
    ax[1].loglog(n, column(conv, "stretched_error"), "C1s-", label="stretched grid")
    ax[1].loglog(n, [conv[0]["uniform_error"] * (n[0] / x) ** 2 for x in n], "k--", alpha=0.5, label="second order")
    ax[1].set(xlabel="cells across the channel", ylabel="largest error / u_max", title="Poiseuille: convergence")
    save_figure(ctx, plt, fig, ax, "numerics_poiseuille.png", which="both")
    # Cavity.
    cav = read_table(data, "cavity_48")[0]
    checks.append(Check("cavity Re 100, 48²: steady state reached (1 = yes)", cav["steady"], 1.0, 0.0, relative=False))
    checks.append(Check("cavity Re 100, 48²: largest deviation of u from Ghia, over U, on the vertical centreline", cav["u_deviation"], 0.0,
                        cav["tolerance"], relative=False, reference_name="(Ghia et al.)"))
    checks.append(Check("cavity Re 100, 48²: largest deviation of v from Ghia, over U, on the horizontal centreline", cav["v_deviation"],
                        0.0, cav["tolerance"], relative=False, reference_name="(Ghia et al.)"))
    res = read_table(data, "cavity_resolution")
    for key in ("u_min", "v_min", "v_max"):
        c, m, f = (r[key] for r in res)
        # Second order predicts (1/32² − 1/64²) / (1/64² − 1/96²) = 5.4 between
        # the two changes; the test asks for more than 3 (the extremes move
        # between grid points, so the ratio scatters: 6.2-8.7 measured).
        checks.append(Check(f"cavity: change of {key} 32²→64² over 64²→96²", abs(m - c) / abs(f - m), 5.4, 2.4,
                            at_least=True, reference_name="(second order: 5.4)"))
    u, v = read_table(data, "cavity_48_u"), read_table(data, "cavity_48_v")
    gu, gv = read_table(data, "ghia_u"), read_table(data, "ghia_v")
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(column(u, "u"), column(u, "y"), "C0-", label="Winnow, 48²")
    ax[0].plot(column(gu, "u"), column(gu, "y"), "ks", mfc="none", label="Ghia et al. (1982), 129²")
    ax[0].set(xlabel="u / U at x = 0.5", ylabel="y / L", title="cavity Re 100: vertical centreline")
    ax[1].plot(column(v, "x"), column(v, "v"), "C1-", label="Winnow, 48²")
    ax[1].plot(column(gv, "x"), column(gv, "v"), "ks", mfc="none", label="Ghia et al. (1982), 129²")
    ax[1].set(xlabel="x / L", ylabel="v / U at y = 0.5", title="cavity Re 100: horizontal centreline")
    save_figure(ctx, plt, fig, ax, "numerics_cavity.png")
    # Orders of accuracy.
    mms = read_table(data, "manufactured_stress")
    checks.append(Check("manufactured solution (variable void fraction, full stress): order 16² → 32²",
                        order(mms[0]["error_full_stress"], mms[1]["error_full_stress"]), 2.0, 0.2, at_least=True,
                        reference_name="(second order)"))
    wave = read_table(data, "shear_wave_time_order")
    for key, label, p in (("euler_error", "backward Euler", 1.0), ("bdf2_error", "BDF2", 2.0)):
        checks.append(Check(f"decaying shear wave, {label}: order in time, T/20 → T/40",
                            order(wave[1][key], wave[2][key]), p, 0.2, relative=False, at_least=p == 2.0,
                            reference_name=f"({'first' if p == 1 else 'second'} order)"))
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    ax[0].loglog(column(mms, "cells"), column(mms, "error_full_stress"), "C0o-", label="Winnow")
    ax[0].loglog(column(mms, "cells"), [mms[0]["error_full_stress"] * (16 / x) ** 2 for x in column(mms, "cells")],
                 "k--", alpha=0.5, label="second order")
    ax[0].set(xlabel="cells per side", ylabel="largest error / largest velocity", title="manufactured solution")
    dt = [1 / s for s in column(wave, "steps_per_period")]
    ax[1].loglog(dt, column(wave, "euler_error"), "C0o-", label="backward Euler")
    ax[1].loglog(dt, column(wave, "bdf2_error"), "C1s-", label="BDF2")
    ax[1].loglog(dt, [wave[0]["euler_error"] * (x / dt[0]) for x in dt], "k:", alpha=0.5, label="first order")
    ax[1].loglog(dt, [wave[0]["bdf2_error"] * (x / dt[0]) ** 2 for x in dt], "k--", alpha=0.5, label="second order")
    ax[1].set(xlabel="time step / period", ylabel="error at the end", title="decaying shear wave: order in time")
    save_figure(ctx, plt, fig, ax, "numerics_orders.png", which="both")
    return BODY, checks


BODY = """
The built-in CFD solver (docs/cfd.md) on problems with known answers.

## Plane Poiseuille flow

Gas between no-slip walls at y = 0 and y = H, periodic along the flow,
driven by a body force standing for a mean pressure gradient G: the steady
profile is u = G y (H − y) / (2μ). Compared once the velocity has stopped
changing (1e-9 a step), on a uniform grid and on one stretched towards both
walls (tanh clustering), so that the non-uniform operators are exercised.
The observed orders must be at least 1.8, the scheme's 2 less a margin for
the coarsest, pre-asymptotic pair.

![Poiseuille](figures/numerics_poiseuille.png)

## Lid-driven cavity, Re = 100

A unit square, the lid moving at U = 1, compared with Ghia, Ghia & Shin
(1982), *J. Comput. Phys.* 48:387–411, Tables I and II, once steady. The
tolerance, 0.012 U, is the sum of two known errors: Ghia's 129² solution
sits 0.005–0.009 U off the converged one (the deviation from it levels off
from 32² to 96² instead of falling), and 48² carries up to 0.003 U of its
own. Grid refinement of the centreline extremes (32², 64², 96²) shows the
second order directly: the second change should be 5.4 times smaller than
the first (asked: more than 3 times; the extremes move between grid points,
so the ratio scatters above 5.4).

![Cavity](figures/numerics_cavity.png)

## Orders of accuracy

A manufactured steady solution with a variable void fraction and the full
(deviatoric) stress, on 16² and 32² cells; and a decaying shear wave
stepped over one period with 10, 20 and 40 steps by backward Euler and by
BDF2.

![Orders](figures/numerics_orders.png)
"""

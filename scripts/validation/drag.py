"""Drag: single spheres settling at particle Reynolds numbers 0.1 to 1000,
each drag law against its own single-sphere correlation
(tests/test_fluid_coupling.cpp; the laws in docs/coupling.md)."""
import math

from report import Check, read_table, run_gtests, save_figure

NAME = "drag"
TITLE = "Drag: single-sphere settling, Re 0.1-1000"
TESTS = [("tests/winnow_tests", "FluidCoupling.SettlingVelocityFromRe0p1To1000MatchesEachLawsSingleSphereCorrelation")]

# The order of coupling/drag_law.hpp's table (the tests record the index).
LAWS = ["Gidaspow (Wen & Yu at ε = 1)", "Di Felice (Dallavalle at ε = 1)", "Beetstra et al. (ε = 1)",
        "Schiller & Naumann"]
RHO_P, RHO_F, MU, G = 2500.0, 1.2, 1.8e-5, 9.81


def drag_coefficient(law, re):
    """Each law's single-sphere C_d, as its source gives it."""
    if law in (0, 3):
        return 24.0 / re * (1.0 + 0.15 * re ** 0.687) if re < 1000.0 else 0.44
    if law == 1:
        return (0.63 + 4.8 / math.sqrt(re)) ** 2
    f = 1.0 + 0.413 * re / 24.0 * (1.0 + 8.4 * re ** -0.343) / (1.0 + 1.0 / math.sqrt(re))
    return 24.0 / re * f


def settled_cd(d, v):
    """The C_d at which a sphere of diameter d settles at v: net weight over
    dynamic pressure times frontal area."""
    weight = (RHO_P - RHO_F) * G * math.pi / 6.0 * d ** 3
    return weight / (0.5 * RHO_F * v * v * math.pi * d * d / 4.0)


def run(ctx, threads):
    return run_gtests(ctx, NAME, TESTS[0][0], TESTS[0][1], threads)


def page(ctx, plt):
    rows = read_table(ctx.data(NAME), "settling_velocity")
    checks = []
    for r in rows:
        law = int(r["law"])
        checks.append(Check(f"{LAWS[law]}: settling velocity, m/s, d = {1e6 * r['diameter']:.0f} µm "
                            f"(Re {r['reynolds']:.3g})", r["winnow"], r["correlation"], r["tolerance"],
                            reference_name="(correlation)"))
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    re = [10 ** (k / 20.0) for k in range(-30, 70)]
    for law, name in enumerate(LAWS):
        pts = [r for r in rows if int(r["law"]) == law]
        c = f"C{law}"
        if law != 0:  # Gidaspow's single-sphere limit is Schiller & Naumann's curve
            ax[0].loglog(re, [drag_coefficient(law, x) for x in re], c + "-", alpha=0.5, label=name + ", correlation")
        res = [RHO_F * r["diameter"] * r["winnow"] / MU for r in pts]
        ax[0].loglog(res, [settled_cd(r["diameter"], r["winnow"]) for r in pts], c + "o", mfc="none" if law else c,
                     ms=8 - 1.5 * law, label=name + ", Winnow")
        ax[1].semilogx([r["reynolds"] for r in pts], [r["winnow"] / r["correlation"] - 1.0 for r in pts], c + "o-",
                       ms=5, label=name)
    ax[0].set(xlabel="particle Reynolds number ρ d v / μ", ylabel="drag coefficient C_d",
              title="settled spheres against the correlations")
    ax[1].set(xlabel="particle Reynolds number", ylabel="v_t (Winnow) / v_t (correlation) − 1",
              title="relative error of the settling velocity")
    tol = rows[0]["tolerance"]
    ax[1].axhline(tol, color="0.6", ls="--", label=f"tolerance ±{tol:g}")
    ax[1].axhline(-tol, color="0.6", ls="--")
    ax[1].set_yscale("symlog", linthresh=1e-9)
    save_figure(ctx, plt, fig, ax, "drag_settling.png", fontsize=7, which="both")
    return BODY, checks


BODY = """
Single glass spheres (ρ = 2500 kg/m³, d = 30 µm to 1.6 mm) settling in air
(ρ = 1.2 kg/m³, μ = 1.8·10⁻⁵ Pa s) through the DEM side of the coupling
(host cell, fluid velocity at the particle, Eqs. 5–6 of the reference
paper, the sub-stepped integration), for each drag law of
`coupling/drag_law.hpp` at void fraction 1. The reference settling velocity
of each law is its source's single-sphere correlation, solved by bisection
in the test (not through the code's drag functions): Schiller & Naumann
(1933), C_d = 24/Re (1 + 0.15 Re^0.687) below Re = 1000 and 0.44 above; for
Gidaspow (1994) the dilute branch, Wen & Yu (1966), which at ε = 1 is the
same; Dallavalle's (1948) C_d = (0.63 + 4.8/√Re)² for Di Felice (1994); and
Beetstra, van der Hoef & Kuipers' (2007) fit at solid fraction 0.

Each sphere starts falling at U in gas rising at U, the reference settling
velocity (a slip of 2U), and is stepped for twenty relaxation times v_t/g;
it then moves at U − v_t, which gives the coupling's settling velocity
v_t. Tolerance 10⁻⁵: the transient left after twenty relaxation times is
e⁻²⁰ ≈ 2·10⁻⁹ of U, and the law must equal its correlation to rounding.

![Settling](figures/drag_settling.png)
"""

"""Fluidization: the rising and falling fluidization curves of a small
periodic bed through `winnow run`, their plateaus against the bed weight and
the minimum fluidization velocity against Wen & Yu
(tests/test_fluidization.cpp)."""
import math

from report import Check, column, read_table, run_gtests, save_figure

NAME = "fluidization"
TITLE = "Fluidization: curve, plateau, minimum fluidization velocity"
TESTS = [("tests/winnow_tests", "Fluidization.*")]

# The bed of tests/test_fluidization.cpp.
D, RHO_P, RHO_G, MU, N, SIDE = 1.2e-3, 1000.0, 1.205, 1.8e-5, 1280, 0.012


def ergun(u, eps):
    """Ergun (1952): the pressure gradient through a packed bed of spheres."""
    return 150.0 * MU * u * (1 - eps) ** 2 / (eps ** 3 * D * D) + 1.75 * RHO_G * u * u * (1 - eps) / (eps ** 3 * D)


def run(ctx, threads):
    return run_gtests(ctx, NAME, TESTS[0][0], TESTS[0][1], threads)


def page(ctx, plt):
    data = ctx.data(NAME)
    plateau, umf = read_table(data, "fluidization_plateau")[0], read_table(data, "minimum_fluidization")[0]
    curve = read_table(data, "fluidization_curve")
    w, wen_yu = curve[0]["weight_per_area"], curve[0]["wen_yu_u_mf"]
    checks = [
        Check("plateau at 0.7 m/s (0.5–1.5 s): pressure drop plus the walls' load, over buoyant weight per area",
              plateau["with_walls"] / w, 1.0, plateau["tolerance"], reference_name="(bed weight)"),
        Check("minimum fluidization velocity from the packed bed's Ergun-form fit, m/s", umf["u_mf"], umf["wen_yu"],
              umf["tolerance"], reference_name="(Wen & Yu)"),
    ]
    high = [r for r in curve if r["velocity"] >= 1.5 * wen_yu]
    checks.append(Check(f"curve: mean pressure drop plus the walls' load from 1.5 U_mf up ({len(high)} velocities) "
                        "over the bed weight", sum(r["with_walls"] for r in high) / (len(high) * w), 1.0, 0.03,
                        reference_name="(bed weight)"))
    falling = read_table(data, "fluidization_falling")
    falling_umf = read_table(data, "fluidization_falling_umf")[0]["u_mf"]
    high_falling = [r for r in falling if r["velocity"] >= 1.5 * wen_yu]
    checks.append(Check(f"falling branch: mean pressure drop plus the walls' load from 1.5 U_mf up "
                        f"({len(high_falling)} velocities) over the bed weight",
                        sum(r["with_walls"] for r in high_falling) / (len(high_falling) * w), 1.0,
                        0.03, reference_name="(bed weight)"))
    volume = N * math.pi / 6 * D ** 3
    packed = [r for r in curve if r["velocity"] < wen_yu]
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    ax.errorbar(column(curve, "velocity"), column(curve, "pressure_drop"), yerr=column(curve, "standard_error"),
                fmt="C0o", capsize=3, label="Winnow, rising (each velocity from the packing)")
    ax.errorbar(column(falling, "velocity"), column(falling, "pressure_drop"), yerr=column(falling, "standard_error"),
                fmt="C1s", mfc="none", capsize=3, label="Winnow, falling (one run, velocity lowered step by step)")
    ax.axhline(w, color="k", alpha=0.5, label="buoyant bed weight per area")
    ax.axvline(wen_yu, color="C3", ls="--", alpha=0.6, label=f"U_mf, Wen & Yu: {wen_yu:.3f} m/s")
    ax.axvline(umf["u_mf"], color="C2", ls=":", label=f"U_mf, from the packed bed: {umf['u_mf']:.3f} m/s")
    us = [k / 100 for k in range(1, int(100 * wen_yu) + 1)]
    eps = [1 - volume / (SIDE * SIDE * r["bed_height"]) for r in packed]
    e = sum(eps) / len(eps)
    h = sum(r["bed_height"] for r in packed) / len(packed)
    ax.plot(us, [ergun(u, e) * h for u in us], "C2-", alpha=0.4,
            label=f"Ergun at the packing's mean voidage {e:.3f}")
    ax.set(xlabel="superficial gas velocity, m/s", ylabel="bed pressure drop, Pa",
           title="fluidization curve, rising and falling (mean ± standard error)")
    save_figure(ctx, plt, fig, ax, "fluidization_curve.png", fontsize=7)
    body = BODY.replace("{EPS}", f"{e:.3f}").replace("{H}", f"{1e3 * h:.1f}")
    body += falling_section(curve, falling, falling_umf, umf["u_mf"], wen_yu, w)
    return body, checks


def hysteresis_words(falling, up, wen_yu):
    """What the packed points show, in words: the bed just below U_mf and
    at the lowest velocity, against the poured packing."""
    packed = [r for r in falling if r["velocity"] < wen_yu and round(r["velocity"], 3) in up]
    near, slow = packed[0], packed[-1]
    near_r, slow_r = up[round(near["velocity"], 3)], up[round(slow["velocity"], 3)]

    def compare(f, r):
        looser = f["bed_height"] > r["bed_height"]
        return (f"{'higher' if looser else 'lower'} ({1e3 * f['bed_height']:.2f} against {1e3 * r['bed_height']:.2f} "
                f"mm), its pressure drop {'lower' if f['pressure_drop'] < r['pressure_drop'] else 'higher'}")
    as_experiments = near["bed_height"] > near_r["bed_height"] and near["pressure_drop"] < near_r["pressure_drop"]
    experiments = ("as experiments show (the defluidized bed looser, the falling curve below the rising one: "
                   "Kunii & Levenspiel 1991, ch. 3)" if as_experiments else
                   "unlike experiments, where the defluidized bed is the looser and the falling curve lies below the "
                   "rising one (Kunii & Levenspiel 1991, ch. 3): this narrow column slugs, and the bed comes out of "
                   "the slugging denser than the poured lattice (likely shaken by the slugs' landings, as a tapped "
                   "packing densifies)")
    return (f"Just below minimum fluidization ({near['velocity']:.2f} m/s) the bed the gas leaves is "
            f"{compare(near, near_r)} than the poured one's, {experiments}. As the gas is withdrawn further: at "
            f"{slow['velocity']:.2f} m/s it is {compare(slow, slow_r)}. These beads (friction 0.1, restitution "
            "0.9) creep into a denser packing as the gas stops carrying them. The voidages come from the monitored "
            "bed height, which a layer of half a diameter moves by 0.015.")


def falling_section(rising, falling, falling_umf, rising_umf, wen_yu, w):
    """The falling branch's packed points beside the rising ones at the same
    velocities, their voidages from the bed heights, and the two U_mf."""
    volume = N * math.pi / 6 * D ** 3
    up = {round(r["velocity"], 3): r for r in rising}
    rows = []
    for r in falling:
        if r["velocity"] >= wen_yu or round(r["velocity"], 3) not in up:
            continue
        q = up[round(r["velocity"], 3)]
        eps_f, eps_r = (1 - volume / (SIDE * SIDE * x["bed_height"]) for x in (r, q))
        rows.append(f"| {r['velocity']:.2f} | {q['pressure_drop']:.1f} | {r['pressure_drop']:.1f} | "
                    f"{100 * (r['pressure_drop'] / q['pressure_drop'] - 1):+.1f} % | {eps_r:.3f} | {eps_f:.3f} |")
    seen = hysteresis_words(falling, up, wen_yu)
    return FALLING.format(
        rows="\n".join(rows), falling_umf=falling_umf, rising_umf=rising_umf, wen_yu=wen_yu,
        vs_wen_yu=100 * (falling_umf / wen_yu - 1), vs_rising=100 * (falling_umf / rising_umf - 1), seen=seen)


BODY = """
A bed without side walls (periodic in x and y, so no wall friction carries
any of its weight): 1,280 beads of 1.2 mm and 1000 kg/m³ (the bubbling
bed's) in a 12 × 12 mm column, air (ρ = 1.205 kg/m³, μ = 1.8·10⁻⁵ Pa s)
entering through the floor, Gidaspow's drag, 4 × 4 × 20 cells, run through
`winnow run` (both processes, the socket, the built-in CFD). Each velocity
starts from the same loose lattice.

* **Plateau: the momentum balance.** Above minimum fluidization the beads'
  buoyant weight, W/A = N m_p (1 − ρ_g/ρ_p) g / A per area, is carried by
  the gas (the time-averaged bed pressure drop) and by the walls (beads
  resting on the floor and slugs landing on it, about 2 % of W here; the
  DEM's exact `wall_load.csv`): their sum must equal W/A. The pressure drop
  alone against W/A, as this page checked before 2026-12-24, passed a bed
  that a wrong pressure gradient at the periodic seam drove sideways at 1.6
  m/s (docs/cfd.md, "Momentum bookkeeping"). Tolerance 3 %: the scheme's own
  momentum error at this grid (+1.9 %, falling with the cell size) and the
  statistics (the short test's 0.5–1.5 s: standard error 0.4 %; the curve's
  0.2–0.6 s windows: about 1 % each, which take in the start-up's first
  slugs).
* **Minimum fluidization.** Below it the bed is packed; from its pressure
  drops at 0.10 and 0.20 m/s, ΔP = aU + bU² (Ergun's form), the velocity at
  which ΔP reaches W/A is compared with Wen & Yu (1966), Re_mf = √(33.7² +
  0.0408 Ar) − 33.7. Tolerance 5 %: Wen & Yu's constants are Ergun's for
  spheres at ε_mf ≈ 0.41, and U_mf ∝ ε³/(1 − ε) moves 9 % per 0.01 of ε, so
  5 % holds the packing to about ±0.005 of that ε.
* **The curve** shows the packed branch against Ergun (1952) at the
  packing's mean voidage ({EPS}, from the monitored bed height, {H} mm):
  a guide, not a check, since a bed height uncertain by half a diameter
  moves Ergun's pressure drop by about 17 %.
* **The falling branch** is one run whose inlet follows a schedule
  (`[cfd.boundary.zmin] schedule`, `docs/cfd.md` "Inlet schedules"): the
  bed starts at 0.9 m/s and the velocity is lowered step by step to 0.05
  m/s, each fluidized velocity held 0.5 s and averaged over its last 0.4 s,
  each packed one held 0.2 s and averaged over its last 0.1 s. Its plateau
  is checked as the rising one's (3 %, the same statistics); its packed
  points are the bed as the gas left it.

![Fluidization curve](figures/fluidization_curve.png)
"""

FALLING = """
## The falling branch: hysteresis

The packed points of the two branches at the same velocities (pressure
drop, Pa; voidage 1 − N V_p / (A H) from the monitored bed height H):

| U, m/s | rising | falling | falling − rising | voidage rising | voidage falling |
| --- | --- | --- | --- | --- | --- |
{rows}

{seen}

Minimum fluidization velocity from the defluidized packing (the same
Ergun-form fit through 0.10 and 0.20 m/s as the rising branch's):
{falling_umf:.4f} m/s, {vs_wen_yu:+.1f} % from Wen & Yu's {wen_yu:.4f} m/s and
{vs_rising:+.1f} % from the rising branch's {rising_umf:.4f} m/s. Reported, not
checked: it is the U_mf of whatever packing the bed settles into when the
gas stops carrying it, which the experiments' own hysteresis shows depends
on the bed's history (Kunii & Levenspiel 1991, ch. 3: the falling branch is
the reproducible one in experiments, the rising one carries the packing's
history).
"""

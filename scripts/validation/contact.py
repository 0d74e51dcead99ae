"""Contact: Chung & Ooi (2011) benchmark tests 1-4, sliding to rolling, and
the rolling-resistance stopping distances (tests/test_impacts.cpp,
tests/test_rolling.cpp; inputs and formulas in docs/verification-references.md)."""
import math

from report import Check, column, read_table, run_gtests, save_figure

NAME = "contact"
TITLE = "Contact: Chung & Ooi tests 1-4, rolling"
TESTS = [("tests/winnow_tests", "ChungOoi.*:Rolling.SlidingSphere*:Rolling.*StopsAfter*")]

# Kharaz, Gorham & Salman (2001), as tabulated for Chung & Ooi's test 4
# (docs/verification-references.md): incidence from the normal, deg.
KHARAZ_ANGLE = [5, 10, 15, 20, 30, 40, 50, 60, 70, 80, 85]
KHARAZ_ET = [0.948, 0.687, 0.624, 0.616, 0.684, 0.781, 0.845, 0.893, 0.932, 0.966, 0.983]
KHARAZ_SPIN = [19, 213, 378, 511, 617, 545, 457, 357, 246, 126, 63]  # |w'|, rad/s


def hertz_curve(m, r, e_star, v, steps=4000):
    """Undamped Hertz impact m d'' = -(4/3) E* sqrt(R) d^1.5 by RK4 (an
    independent integration of the theory the DEM must match): t, d, F."""
    k = 4.0 / 3.0 * e_star * math.sqrt(r)
    d_max = (15.0 * m * v * v / (16.0 * e_star * math.sqrt(r))) ** 0.4
    t_c = 2.868 * d_max / v  # the duration, Hertz: 2.868 d_max / v
    h = 1.2 * t_c / steps
    acc = lambda d: -k * max(d, 0.0) ** 1.5 / m
    t, d, u, out = 0.0, 0.0, v, [(0.0, 0.0, 0.0)]
    while True:
        k1d, k1u = u, acc(d)
        k2d, k2u = u + 0.5 * h * k1u, acc(d + 0.5 * h * k1d)
        k3d, k3u = u + 0.5 * h * k2u, acc(d + 0.5 * h * k2d)
        k4d, k4u = u + h * k3u, acc(d + h * k3d)
        d += h * (k1d + 2 * k2d + 2 * k3d + k4d) / 6.0
        u += h * (k1u + 2 * k2u + 2 * k3u + k4u) / 6.0
        t += h
        if d <= 0.0:
            return out
        out.append((t, d, k * d ** 1.5))


def impact_figure(ctx, plt, name, curve, ref, title):
    t0 = curve[0]["time"] - curve[0]["overlap"] / ref["v"]  # the touch, one step before the first overlap
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    ht = [1e6 * p[0] for p in ref["curve"]]
    ax[0].plot(ht, [1e6 * p[1] for p in ref["curve"]], "k-", lw=3, alpha=0.35, label="Hertz (RK4 of the theory)")
    ax[0].plot([1e6 * (r["time"] - t0) for r in curve], [1e6 * r["overlap"] for r in curve], "C0--",
               label="Winnow")
    ax[0].set(xlabel="time, µs", ylabel="overlap, µm", title=title + ": overlap")
    ax[1].plot(ht, [1e-3 * p[2] for p in ref["curve"]], "k-", lw=3, alpha=0.35, label="Hertz (RK4 of the theory)")
    ax[1].plot([1e6 * (r["time"] - t0) for r in curve], [1e-3 * r["force"] for r in curve], "C1--",
               label="Winnow")
    ax[1].set(xlabel="time, µs", ylabel="contact force, kN", title=title + ": force")
    save_figure(ctx, plt, fig, ax, name, fontsize=None)


def hertz_checks(label, s):
    checks = []
    for q, unit, tol in (("max_overlap", "peak overlap", "tolerance_peaks"), ("max_force", "peak force", "tolerance_peaks"),
                         ("duration", "contact duration", "tolerance_duration")):
        checks.append(Check(f"{label}: {unit}", s[q], s["hertz_" + q], s[tol], reference_name="(Hertz)"))
    for q, unit in (("max_overlap", "peak overlap"), ("max_force", "peak force"), ("duration", "contact duration")):
        checks.append(Check(f"{label}: Hertz's {unit} against the published figure", s["hertz_" + q],
                            s["published_" + q], s["tolerance_published"], reference_name="(Chung & Ooi)"))
    return checks


def run(ctx, threads):
    return run_gtests(ctx, NAME, TESTS[0][0], TESTS[0][1], threads)


def page(ctx, plt):
    """The page's body and checks from the tables."""
    data = ctx.data(NAME)
    checks = []
    # Tests 1 and 2: the impacts' curves against Hertz.
    glass = dict(m=0.5 * 2800 * 4 / 3 * math.pi * 0.01 ** 3, r=0.005, e=48e9 / (2 * (1 - 0.2 ** 2)), v=20.0)
    alu = dict(m=2699 * 4 / 3 * math.pi * 0.1 ** 3, r=0.1, e=70e9 / (1 - 0.3 ** 2), v=0.2)
    for n, p, title in ((1, glass, "test 1, glass spheres head-on"), (2, alu, "test 2, aluminium sphere on a plane")):
        p["curve"] = hertz_curve(p["m"], p["r"], p["e"], p["v"])
        impact_figure(ctx, plt, f"contact_chung_ooi_{n}.png", read_table(data, f"chung_ooi_{n}_curve"), p, title)
        checks += hertz_checks(f"test {n}", read_table(data, f"chung_ooi_{n}")[0])
    # Test 3: restitution.
    att, clip = read_table(data, "chung_ooi_3_attractive"), read_table(data, "chung_ooi_3_clipped")
    for r in att:
        checks.append(Check(f"test 3: rebound restitution at input e = {r['e_in']:g} (attractive tail kept)",
                            r["e_out"], r["e_in"], r["tolerance"], reference_name="(input)"))
    for r in clip:
        checks.append(Check(f"test 3, consistency: rebound at input e = {r['e_in']:g}, tail clipped",
                            r["e_out"], r["tabulated"], r["tolerance"], reference_name="(RK4 of the same law)"))
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.plot([0, 1], [0, 1], "k-", lw=3, alpha=0.3, label="e out = e in (what the damping is chosen for)")
    ax.plot(column(att, "e_in"), column(att, "e_out"), "C0o", label="Winnow, attractive tail kept")
    ax.plot(column(clip, "e_in"), column(clip, "tabulated"), "k+", ms=10, label="the clipped law by RK4")
    ax.plot(column(clip, "e_in"), column(clip, "e_out"), "C1s", mfc="none", label="Winnow, tail clipped (default)")
    ax.set(xlabel="input restitution", ylabel="rebound restitution", title="Chung & Ooi test 3")
    save_figure(ctx, plt, fig, ax, "contact_chung_ooi_3.png")
    # Test 4: oblique impacts.
    sliding, every = read_table(data, "chung_ooi_4_sliding"), read_table(data, "chung_ooi_4_all")
    for r in sliding:
        a = r["angle_deg"]
        checks.append(Check(f"test 4 at {a:g}°: tangential restitution", r["e_t"], r["theory_e_t"],
                            r["tolerance_theory"], reference_name="(sliding theory)"))
        checks.append(Check(f"test 4 at {a:g}°: rebound spin, rad/s", r["spin"], r["theory_spin"],
                            r["tolerance_theory"], reference_name="(sliding theory)"))
        checks.append(Check(f"test 4 at {a:g}°: tangential restitution", r["e_t"], r["kharaz_e_t"],
                            r["tolerance_kharaz"], reference_name="(Kharaz et al.)"))
    for r in every:
        a = r["angle_deg"]
        if a > 20:
            continue
        k = KHARAZ_ANGLE.index(int(a))
        checks.append(Check(f"test 4 at {a:g}° (sticking): tangential restitution", r["e_t"], KHARAZ_ET[k], 0.03,
                            reference_name="(Kharaz et al.)"))
        if a >= 10:
            checks.append(Check(f"test 4 at {a:g}° (sticking): rebound spin, rad/s", r["spin"], KHARAZ_SPIN[k], 0.06,
                                reference_name="(Kharaz et al.)"))
    pts = sorted({r["angle_deg"]: r for r in sliding + every}.values(), key=lambda r: r["angle_deg"])
    theory = [a for a in range(33, 90)]
    mu, e, v, rad = 0.092, 0.98, 3.9, 2.5e-3
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    ax[0].plot(theory, [1 - mu * (1 + e) / math.tan(math.radians(a)) for a in theory], "k-", alpha=0.4,
               label="sliding theory")
    ax[0].plot(KHARAZ_ANGLE, KHARAZ_ET, "k^", mfc="none", label="Kharaz et al. (2001)")
    ax[0].plot([r["angle_deg"] for r in pts], [r["e_t"] for r in pts], "C0o", label="Winnow")
    ax[0].set(xlabel="incidence from the normal, °", ylabel="tangential restitution", title="test 4: e_t")
    ax[1].plot(theory, [5 * mu * (1 + e) * v * math.cos(math.radians(a)) / (2 * rad) for a in theory], "k-",
               alpha=0.4, label="sliding theory")
    ax[1].plot(KHARAZ_ANGLE, KHARAZ_SPIN, "k^", mfc="none", label="Kharaz et al. (2001)")
    ax[1].plot([r["angle_deg"] for r in pts], [abs(r["spin"]) for r in pts], "C1o", label="Winnow")
    ax[1].set(xlabel="incidence from the normal, °", ylabel="|rebound spin|, rad/s", title="test 4: spin")
    save_figure(ctx, plt, fig, ax, "contact_chung_ooi_4.png")
    # Rolling.
    s = read_table(data, "sliding_to_rolling")[0]
    for q, what in (("time", "time to pure rolling, s"), ("speed", "speed at pure rolling, m/s"),
                    ("distance", "distance to pure rolling, m")):
        checks.append(Check(f"sliding to rolling: {what}", s[q], s["theory_" + q], s["tolerance"],
                            reference_name="(rigid body)"))
    for model, label in (("constant_torque", "constant torque"), ("elastic_plastic", "elastic-plastic (EPSD)")):
        r = read_table(data, "rolling_stop_" + model)[0]
        checks.append(Check(f"rolling resistance, {label}: stopping distance, m", r["distance"],
                            r["theory_distance"], r["tolerance"], reference_name="(7 v² / (10 μr g))"))
    body = BODY
    return body, checks


BODY = """
The particle–particle and particle–wall contact (Hertz–Mindlin with the
damping and friction of docs/dem-physics.md) against Chung & Ooi's (2011)
benchmark, *Granular Matter* 13:643–656, its four tests with their inputs
(docs/verification-references.md), against Kharaz, Gorham & Salman's
(2001) measurements of oblique alumina impacts, and against rigid-body
theory for rolling. Each impact is resolved with 2,000 time steps per
contact duration.

## Tests 1 and 2: elastic impacts against Hertz

Test 1: two glass spheres (R = 10 mm, E = 48 GPa, ν = 0.20, ρ = 2800
kg/m³) head-on at 10 m/s each. Test 2: an aluminium sphere (R = 0.1 m, E
= 70 GPa, ν = 0.30, ρ = 2699 kg/m³) onto a rigid plane at 0.2 m/s. The
reference curve integrates Hertz's m* δ'' = −(4/3) E* √R* δ^{3/2} by
fourth-order Runge–Kutta (independent of the DEM's integrator); the
published peaks are Chung & Ooi's.

![Test 1](figures/contact_chung_ooi_1.png)

![Test 2](figures/contact_chung_ooi_2.png)

## Test 3: restitution

An alumina sphere (R = 2.5 mm, E = 380 GPa, ν = 0.23) onto an alumina plane
at 3.9 m/s, input restitution swept. With the damping force's attractive
tail kept the rebound equals the input, which is what the damping
coefficient is chosen for (the independent reference). With the tail
clipped (Winnow's default, as in LIGGGHTS) the rebound is higher at low e;
that curve is compared with a Runge–Kutta integration of the same clipped
law, so it checks the integration, not the law: a consistency check, named
so below.

![Test 3](figures/contact_chung_ooi_3.png)

## Test 4: oblique impacts

The same sphere at 3.9 m/s, incidence θ from the normal, μ = 0.092, e =
0.98. Above θ ≈ 32.5° the contact slides throughout and rigid-body theory
gives e_t = 1 − μ(1+e) cot θ and |ω'| = 5μ(1+e) v cos θ / (2R); below it
the contact sticks and the Mindlin spring governs, which only the
measurements can check.

![Test 4](figures/contact_chung_ooi_4.png)

## Rolling

A sphere sliding without spin at v₀ = 1 m/s with μ = 0.3 reaches pure
rolling at 5v₀/7 after 2v₀/(7μg), having travelled 12v₀²/(49μg). Rolling
at v₀ = 0.1 m/s with rolling friction μ_r = 0.05 it stops after
7v₀²/(10μ_r g), with either rolling model (both reach the same plastic
limit torque while rolling).
"""

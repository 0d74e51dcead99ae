"""The cyclone (cases/cyclone, Lapple geometry): the gas-only pressure drop
against Shepherd & Lapple's correlation and the swirl's shape against the
measured range of the vortex exponent, with both turbulence models the case
offers (k-epsilon, its default, and LRR), each run by the case's own
run_gas_check (Debian's OpenFOAM v1912 pimpleFoam, one core each, the two
at once)."""
import glob
import math
import os
import subprocess
import sys

from report import Check, save_figure

NAME = "cyclone"
TITLE = "The cyclone: gas-only pressure drop and swirl against Shepherd–Lapple"
TESTS = []  # runs cases/cyclone/run_gas_check, which builds its own mesh

RUNS = {"kEpsilon": 0.5, "LRR": 0.8}  # model -> end time, s; LRR's swirl takes longer to build up
LABEL = {"kEpsilon": "k-ε", "LRR": "LRR (Reynolds stresses)"}
RHO, U_IN, D = 1.2, 20.0, 0.1                         # air; inlet velocity; body diameter (cases/cyclone/README.md)
A, B, DE = D / 2, D / 4, D / 2                        # Lapple: inlet height and width, vortex-finder diameter
HEADS_SL = 16.0 * A * B / DE ** 2                     # Shepherd & Lapple (1939): 8 inlet velocity heads
SIGMA_SL = 2.58                                       # its standard deviation against measurements, heads
WINDOW = 0.1                                          # s, one averaging window: a gas residence time (2.44 L / 25 L/s)
T_GAS = 293.15                                        # K
N_ALEXANDER = 1 - (1 - 0.67 * D ** 0.14) * (T_GAS / 283) ** 0.3  # Alexander (1949), D in m: 0.48 here
N_TOLERANCE = 0.2                                     # between a free-vortex-like outer swirl and a solid body (n <= 0)
OUTER = (DE / 2, 0.9 * D / 2)                         # r range of the outer (free) vortex the exponent is fitted over


def openfoam_env(ctx):
    """The OpenFOAM environment adapters/openfoam/build writes, built first
    when it is missing (it installs Debian's openfoam: root, as the drum's
    LIGGGHTS)."""
    env_file = os.path.join(os.environ.get("WINNOW_OPENFOAM_DEV", os.path.join(ctx.build, "openfoam-dev")),
                            "openfoam-env.sh")
    if not os.path.exists(env_file):
        subprocess.run([os.path.join(ctx.root, "adapters", "openfoam", "build")],
                       env=dict(os.environ, WINNOW_BUILD=ctx.build), check=False)
    if not os.path.exists(env_file):
        raise RuntimeError(f"no OpenFOAM environment at {env_file}: adapters/openfoam/build failed (see its output)")
    return env_file


def run(ctx, threads):
    folder = ctx.data(NAME)
    os.makedirs(folder, exist_ok=True)
    openfoam_env(ctx)
    env = dict(os.environ, WINNOW_BUILD=ctx.build, OMP_NUM_THREADS="1")
    env.pop("WM_PROJECT_DIR", None)  # run_gas_check sources the build's environment itself
    script = os.path.join(ctx.root, "cases", "cyclone", "run_gas_check")
    jobs = {}
    for model, end in RUNS.items():
        log = open(os.path.join(folder, f"{model}.log"), "w")
        cmd = [script, str(end), "--model", model, "--out", os.path.join(folder, model)]
        jobs[model] = (subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT), log)
    results = {}
    for model, (proc, log) in jobs.items():
        results[f"run_gas_check {RUNS[model]} --model {model} (pimpleFoam)"] = proc.wait() == 0
        log.close()
    return results


def gas_report():
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "cases", "cyclone"))
    import gas_report as g
    return g


def pressure_drop(run_dir):
    """[(t, static inlet-outlet pressure drop in Pa)] from the area averages
    the case's function objects write (p is kinematic: times rho)."""
    g = gas_report()
    out = {round(r[0], 12): r[1] for r in g.series(run_dir, "pressureOutlet")}
    return [(r[0], RHO * (r[1] - out[round(r[0], 12)])) for r in g.series(run_dir, "pressureDrop")
            if round(r[0], 12) in out]


def window_mean(series, t0, t1):
    v = [p for t, p in series if t0 < t <= t1 + 1e-9]
    return sum(v) / len(v)


def swirl(run_dir, t_from):
    """The tangential and axial velocity along the cylinder's diameter at
    z = 3D, averaged over the written times from t_from and over the two
    sides of the axis: [(r, u_theta, u_z)] at the sample radii, u_theta
    positive in the swirl's own sense."""
    g = gas_report()
    times = [p for p in glob.glob(os.path.join(run_dir, "postProcessing", "swirl", "*"))
             if float(os.path.basename(p)) >= t_from - 1e-9]
    acc = {}
    for folder in times:
        for x, _, uy, uz in (r[:4] for r in g.read_dat(os.path.join(folder, "cylinder_U.xy"))):
            if abs(x) < 1e-9:
                continue
            key = round(abs(x), 6)
            s = acc.setdefault(key, [0.0, 0.0, 0])
            s[0] += math.copysign(1.0, x) * uy  # u_theta = sign(x) U_y on y = 0 (gas_report.py)
            s[1] += uz
            s[2] += 1
    profile = [(r, s[0] / s[2], s[1] / s[2]) for r, s in sorted(acc.items())]
    sense = math.copysign(1.0, sum(u for _, u, _ in profile))  # the gas turns clockwise seen from +z: u_theta < 0
    return [(r, sense * u, w) for r, u, w in profile], len(times)


def vortex_exponent(profile):
    """n of u_theta r^n = const, a least-squares line of ln u_theta on ln r
    over the outer vortex (between the vortex finder's radius and 0.9 R)."""
    pts = [(math.log(r), math.log(abs(u))) for r, u, _ in profile if OUTER[0] <= r <= OUTER[1] and u != 0]
    mx, my = (sum(p[k] for p in pts) / len(pts) for k in (0, 1))
    return -sum((p[0] - mx) * (p[1] - my) for p in pts) / sum((p[0] - mx) ** 2 for p in pts)


def page(ctx, plt):
    folder = ctx.data(NAME)
    head = 0.5 * RHO * U_IN ** 2
    sl = HEADS_SL * head
    rows, checks, data = [], [], {}
    for model, end in RUNS.items():
        run_dir = os.path.join(folder, model)
        dp = pressure_drop(run_dir)
        last, before = window_mean(dp, end - WINDOW, end), window_mean(dp, end - 2 * WINDOW, end - WINDOW)
        profile, frames = swirl(run_dir, end - 2 * WINDOW)
        n = vortex_exponent(profile)
        peak = max(profile, key=lambda p: abs(p[1]))
        data[model] = (dp, profile, n)
        name = LABEL[model]
        checks += [
            Check(f"{name}: steady, pressure drop over the last {WINDOW:g} s against the {WINDOW:g} s before",
                  last, before, 0.02, reference_name="Pa (the window before)"),
            Check(f"{name}: static pressure drop, Pa (Shepherd & Lapple, 2 standard deviations)", last, sl,
                  2 * SIGMA_SL / HEADS_SL, reference_name="(8 inlet velocity heads)"),
            Check(f"{name}: vortex exponent n of the outer vortex", n, N_ALEXANDER, N_TOLERANCE, relative=False,
                  reference_name="(Alexander 1949)")]
        rows.append(f"| {name} | {end:g} | {last:.0f} | {last / head:.2f} | {last / sl:.2f} | {abs(peak[1]):.1f} | "
                    f"{1e3 * peak[0]:.0f} | {n:.2f} | {frames} |")
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for model, colour in (("kEpsilon", "C0"), ("LRR", "C3")):
        dp, profile, n = data[model]
        ax[0].plot([t for t, _ in dp], [p for _, p in dp], color=colour, label=LABEL[model])
        ax[1].plot([1e3 * r for r, _, _ in profile], [u for _, u, _ in profile], "-", color=colour,
                   label=f"{LABEL[model]}: u_θ, n = {n:.2f}")
        ax[1].plot([1e3 * r for r, _, _ in profile], [w for _, _, w in profile], ":", color=colour,
                   label=f"{LABEL[model]}: u_z")
    ax[0].axhline(sl, color="k", lw=1, label="Shepherd & Lapple, 1,920 Pa")
    ax[0].axhspan(sl - 2 * SIGMA_SL * head, sl + 2 * SIGMA_SL * head, color="k", alpha=0.08,
                  label="± 2 standard deviations")
    ax[0].set(xlabel="t, s", ylabel="static pressure drop inlet → outlet, Pa", title="pressure drop (gas only)")
    ax[1].axvline(1e3 * DE / 2, color="k", lw=0.8, ls="--", label="vortex-finder radius")
    ax[1].set(xlabel="r, mm", ylabel="velocity, m/s", title="swirl at z = 3D, averaged over the last 0.2 s")
    save_figure(ctx, plt, fig, ax, "cyclone_gas.png", fontsize=7)
    return BODY.format(table="\n".join(rows), sl=sl, head=head, sigma=SIGMA_SL, band=2 * SIGMA_SL * head,
                       n_alexander=N_ALEXANDER, n_tolerance=N_TOLERANCE, findings=findings(checks)), checks


def findings(checks):
    """What the checks say, per model, in words."""
    words = []
    for k, model in enumerate(RUNS):
        steady, dp, n = checks[3 * k: 3 * k + 3]
        words.append(
            f"{LABEL[model]}: the flow is {'steady' if steady.passed else '**not yet steady**'} "
            f"(the last window's mean {100 * (steady.measured / steady.reference - 1):+.1f} % from the one before); "
            f"its pressure drop is {dp.measured / dp.reference:.2f} of Shepherd & Lapple's, "
            + ("within" if dp.passed else "**outside**") + " the correlation's scatter; its outer vortex has "
            f"n = {n.measured:.2f}, " + ("within" if n.passed else "**not within**") + f" {N_TOLERANCE} of Alexander's.")
    return ("What this says, per model. " + " ".join(words) + " The outer annulus (25-50 mm) is 4 cells across on this coarse mesh (8 on the default one, "
            "8 times the cells at half the time step, so its gas-only LRR run would take about 16 times as long: not run yet), so the exponent is fitted over "
            "about four cells and the wall's boundary layer reaches into them. Two-equation models such as k-ε are known to damp "
            "a cyclone's swirl (their isotropic eddy viscosity overestimates the turbulence of a strongly curved "
            "flow) and Reynolds-stress models to keep it (Hoffmann & Stein 2008); the coupled case runs k-ε by "
            "default for its cost, `--model LRR` gives the Reynolds-stress gas field.")


BODY = """
`cases/cyclone` without solids: a Lapple cyclone (body diameter D = 0.1 m,
cylinder 2D and cone 2D high, a tangential inlet a × b = D/2 × D/4, vortex
finder D/2 across reaching 5D/8 below the roof, dust outlet D/4), air
(ρ = 1.2 kg/m³) entering at 20 m/s (0.025 m³/s), on the case's coarse
mesh (11,060 hexahedra, one cell layer along the vortex finder's depth). `cases/cyclone/run_gas_check` builds the mesh and runs Debian's
OpenFOAM v1912 `pimpleFoam` (Courant number ≤ 1), one core per run, with
each of the two RANS models the case offers: k-ε (the case's default, also
in the coupled runs) and LRR (Launder–Reece–Rodi Reynolds stresses). The
pressure drop is the static one between the area-averaged inlet and outlet
pressures; its mean over the last {window} s (one gas residence time) is
compared, and the window before it shows whether the flow is steady.

**Pressure drop.** Shepherd & Lapple (1939, *Ind. Eng. Chem.* 31, 972):
ΔP = K (ab/D_e²) ρu²/2 with K = 16 for a tangential inlet, 8 inlet velocity
heads for this geometry, **{sl:.0f} Pa**. Its standard deviation against
measured cyclones is {sigma} velocity heads (Casal & Martinez-Benet 1983,
*Chem. Eng.* 90(2), 99, as quoted by Wang, Pereira & Hung 2004, *Air
Pollution Control Engineering*, ch. 3): the tolerance is two of them,
± {band:.0f} Pa, the band in which 95 % of measured cyclones would lie
about the correlation. An RANS model that predicts the swirl should land
in it; one that damps the swirl falls below, since a cyclone's pressure drop
is mostly the swirl's kinetic energy lost in the vortex finder.

**Swirl.** The tangential velocity of a reverse-flow cyclone's outer vortex
follows u_θ rⁿ = const, a free vortex (n = 1) slowed by wall friction and
turbulence, around a forced-vortex core, u_θ ∝ r, whose edge lies near the
vortex finder's radius. Alexander's (1949, *Proc. Australas. Inst. Min.
Metall.* 152, 203) correlation of measured exponents, n = 1 − (1 − 0.67
D^0.14)(T/283 K)^0.3 with D in metres (as used in the cyclone literature,
e.g. Hoffmann & Stein 2008, *Gas Cyclones and Swirl Tubes*, Springer),
gives **n = {n_alexander:.2f}** for this cyclone in air at 20 °C. The check
asks for n within {n_tolerance} of it: the sources at hand state no scatter
for the correlation, and {n_tolerance} still separates an outer vortex that
slows outwards from a solid-body rotation (n ≤ 0), which is the failure a
turbulence model can have here. n is fitted here by least squares of ln u_θ on
ln r between the vortex finder's radius (25 mm) and 0.9 R (45 mm), on the
profile along a diameter at z = 3D averaged over the frames written in the
last 0.2 s and over both sides of the axis. A model that turns the outer
vortex into a solid-body rotation gives n ≤ 0.

| model | end, s | static ΔP, Pa | inlet velocity heads | ΔP / Shepherd–Lapple | peak u_θ, m/s | at r, mm | vortex exponent n | frames averaged |
| --- | --- | --- | --- | --- | --- | --- | --- | --- |
{table}

![Cyclone, gas only](figures/cyclone_gas.png)

{findings}

**The solids loading sweep** (mass loadings 0.5, 1 and 2, as in the
reference paper's Fig. 12: pressure drop against loading, collection
efficiency, the strands) is on its own page,
[cyclone_loading.md](cyclone_loading.md), with the gas-only k-ε pressure
drop above as its loading-0 point.
""".replace("{window}", f"{WINDOW:g}")

"""Granular flow: the conical hopper's discharge rate over a range of orifice
diameters against Beverloo's correlation, its constants fitted
(cases/conical_hopper; the hoppers made by its make_hopper.py)."""
import math
import os
import subprocess

import beverloo_fit
from report import Check, save_figure

NAME = "granular"
TITLE = "Granular flow: conical hopper discharge against Beverloo"
TESTS = [("apps/winnow", None)]  # runs `winnow dem` on variants of cases/conical_hopper

ORIFICES_MM = [20.0, 24.0, 28.0, 32.0, 36.0]
D_P, RHO_P, G = 0.004, 2500.0, 9.81
RHO_B = 0.6 * RHO_P  # Beverloo's flowing bulk density, taken as a random packing's 0.6 rho_p
END_TIME = 2.2
FILL_BOTTOM, FILL_TOP, FILL_SIDE, FILL_SOLIDS = 0.045, 0.20, 0.04, 0.3  # the fill's box in the 60 mm bin, m
FILL_MASS = FILL_SOLIDS * FILL_SIDE ** 2 * (FILL_TOP - FILL_BOTTOM) * RHO_P  # what insertion puts in, to a sphere


def case_text(stl):
    """cases/conical_hopper/case.toml with the mesh and the fill replaced."""
    src = os.path.join(os.path.dirname(__file__), "..", "..", "cases", "conical_hopper", "case.toml")
    text = open(src).read()
    text = text.replace('file = "hopper.stl"', f'file = "{stl}"')
    text = text.replace("min = [-0.02, -0.02, 0.04]", f"min = [-0.02, -0.02, {FILL_BOTTOM}]")
    text = text.replace("max = [0.02, 0.02, 0.11]", f"max = [0.02, 0.02, {FILL_TOP}]")
    text = text.replace("interval = 0.05\noutlet_interval = 0.05", "interval = 0.5\noutlet_interval = 0.02")
    if f"{FILL_TOP}]" not in text or stl not in text or "outlet_interval = 0.02" not in text:
        raise RuntimeError("cases/conical_hopper/case.toml changed: the sweep could not place its fill and mesh")
    return text


def steady_rate(path):
    """The discharge rate, kg/s, while 15 % to 65 % of the fill has left
    (after the start-up, before the cone empties)."""
    return beverloo_fit.steady_rate(path, FILL_MASS, 0.15, 0.65)


def run(ctx, threads):
    folder = ctx.data(NAME)
    os.makedirs(folder, exist_ok=True)
    winnow = os.path.join(ctx.build, "apps", "winnow")
    make = os.path.join(ctx.root, "cases", "conical_hopper", "make_hopper.py")
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    results = {}
    for d in ORIFICES_MM:
        run_dir = os.path.join(folder, f"orifice_{d:.0f}mm")
        os.makedirs(run_dir, exist_ok=True)
        stl = os.path.join(run_dir, "hopper.stl")
        subprocess.run(["python3", make, "--orifice", str(d), "--cylinder", "180", "--out", stl], check=True,
                       capture_output=True)
        with open(os.path.join(run_dir, "case.toml"), "w") as f:
            f.write(case_text(stl))
        with open(os.path.join(run_dir, "log.txt"), "w") as log:
            r = subprocess.run([winnow, "dem", os.path.join(run_dir, "case.toml"), "-o", os.path.join(run_dir, "out"),
                                "--end-time", str(END_TIME)], env=env, stdout=log, stderr=subprocess.STDOUT)
        results[f"winnow dem, orifice {d:.0f} mm"] = r.returncode == 0
    return results


def beverloo(d_o, c=0.58, k=1.5):
    return c * RHO_B * math.sqrt(G) * (d_o - k * D_P) ** 2.5


def page(ctx, plt):
    folder = ctx.data(NAME)
    rows = []
    for d in ORIFICES_MM:
        w, total, n = steady_rate(os.path.join(folder, f"orifice_{d:.0f}mm", "out", "outlets.csv"))
        rows.append((1e-3 * d, w, total, n))
    # Beverloo, W = C rho_b sqrt(g) (D - k d)^(5/2): W^(2/5) is linear in D,
    # slope (C rho_b sqrt g)^(2/5), crossing zero at D = k d.
    xs = [r[0] for r in rows]
    c_fit, k_fit, se_c, se_k, slope, icpt, ys = beverloo_fit.fit_power_law(
        xs, [r[1] for r in rows], 2.5, RHO_B * math.sqrt(G), D_P)
    checks = [
        Check(f"fitted discharge constant C (± {se_c:.3f} from the fit)", c_fit, 0.60, 0.10 / 0.60,
              reference_name="(0.55–0.65, Nedderman 1992)"),
        Check(f"fitted orifice correction k (± {se_k:.2f} from the fit)", k_fit, 1.5, 0.5, relative=False,
              reference_name="(≈ 1.5, Beverloo et al. 1961)"),
    ]
    for (d, w, total, m) in rows:
        checks.append(Check(f"discharge rate at D = {1e3 * d:.0f} mm ({d / D_P:.0f} d), kg/s", w,
                            beverloo(d, c_fit, k_fit), 0.05, reference_name="(the fitted correlation)"))
    fig, ax = plt.subplots(1, 2, figsize=(10.5, 4))
    dd = [x / 1000 for x in range(10, 39)]
    ax[0].plot([1e3 * x for x in xs], [r[1] for r in rows], "C0o", label="Winnow")
    ax[0].plot([1e3 * x for x in dd], [beverloo(x) for x in dd], "k-", alpha=0.4,
               label="Beverloo, C = 0.58, k = 1.5")
    ax[0].plot([1e3 * x for x in dd], [beverloo(x, c_fit, k_fit) if x > k_fit * D_P else 0 for x in dd], "C1--",
               label=f"Beverloo fitted: C = {c_fit:.3f}, k = {k_fit:.2f}")
    ax[0].set(xlabel="orifice diameter, mm", ylabel="discharge rate, kg/s", title="conical hopper: discharge rate")
    ax[1].plot([1e3 * x for x in xs], ys, "C0o", label="Winnow")
    ax[1].plot([1e3 * x for x in dd], [icpt + slope * x for x in dd], "C1--", label="least-squares line")
    ax[1].set(xlabel="orifice diameter, mm", ylabel="(discharge rate, kg/s)^(2/5)",
              title="the fit: zero at D = k d")
    save_figure(ctx, plt, fig, ax, "granular_beverloo.png")
    table = ["| orifice D | D / d | rate, kg/s | Beverloo (C 0.58, k 1.5) | spheres out | rows in the window |",
             "| --- | --- | --- | --- | --- | --- |"]
    mass = RHO_P * math.pi / 6 * D_P ** 3
    for d, w, total, m in rows:
        table.append(f"| {1e3 * d:.0f} mm | {d / D_P:.0f} | {w:.4f} | {beverloo(d):.4f} | {total / mass:.0f} | {m} |")
    return BODY.replace("{TABLE}", "\n".join(table)), checks


BODY = """
The conical hopper of `cases/conical_hopper` (a 60 mm bin on a cone of 30°
half-angle, triangle-mesh walls from `make_hopper.py`; 4 mm spheres, ρ =
2500 kg/m³, E = 10⁷ Pa, e = 0.5, μ = 0.5 on each other and 0.3 on steel,
constant-torque rolling friction 0.05), its bin made 180 mm tall and filled
to 0.2 m (about 2,200 spheres at 30 % solids, dropped in at once), with
orifices of 20 to 36 mm (5 to 9 diameters), each run for 2.2 s by `winnow
dem`. The rate is the slope of the outlet's cumulative mass while 15 % to
65 % of the spheres have left (after the start-up, before the cone
empties).

Beverloo et al. (1961), *Chem. Eng. Sci.* 15:260–269, for a circular
orifice: W = C ρ_b √g (D − k d)^{5/2}, ρ_b the flowing bulk density (taken
as 0.6 ρ_p, a random packing's). Since W^{2/5} is linear in D, a
least-squares line through the five rates gives both constants: C from its
slope, k from where it crosses zero. The literature's values for spheres:
C = 0.55–0.65 (Nedderman 1992, *Statics and Kinematics of Granular
Materials*, ch. 10; 0.58 is often quoted), k ≈ 1.5 (1–2.9 over the
materials Nedderman lists). Checked: C within 0.50–0.70 (the literature's
band widened by the fit's and the bulk density's uncertainty) and k within
1.0–2.0; each rate within 5 % of the fitted correlation (the counting
error of the ≈ 1,100 spheres in a window is 3 %).

Two things make a C at the top of that band expected here. Beverloo's
constants are for flat-bottomed bins, and a converging cone discharges
somewhat faster than a flat bottom with the same orifice (the hopper-angle
corrections Nedderman discusses, after Rose & Tanaka 1956). And the two
largest orifices leave the bin only 1.9 and 1.7 times their diameter, less
than the 2.5 or so usually asked for the bin's walls not to matter; they
are kept so that five sizes fit a 60 mm bin, and they lie on the same
line (right-hand plot).

{TABLE}

![Beverloo](figures/granular_beverloo.png)
"""

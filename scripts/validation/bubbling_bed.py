"""The reference paper's bubbling bed (cases/bubbling_bed: He et al. 2020,
section 3.1, after Muller et al. 2009) run long enough for time averages:
the void fraction across the width at 16.4 and 31.2 mm (the paper's Fig. 5),
the particles' vertical velocity at 15, 25 and 35 mm (Fig. 6), the bed
height, the pressure drop against the bed's weight and its dominant
frequency. Both CFD routes: the built-in solver (`winnow run`) and
winnowFoam (OpenFOAM v1912, `adapters/openfoam/run-coupled` on
cases/bubbling_bed_openfoam, the same DEM case file), one after the other."""
import csv
import math
import os
import subprocess
import sys

import numpy as np

from report import Check, save_figure
import vtk_frames

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tests", "openfoam"))
import foam_results  # noqa: E402  (winnowFoam's ASCII fields)

NAME = "bubbling_bed"
TITLE = "The reference paper's bubbling bed (He et al. 2020, Figs. 5-6): time averages"
TESTS = [("apps/winnow", None)]  # runs `winnow run` on cases/bubbling_bed

END_TIME = 12.0
START = 3.0  # s: averages from here, as the paper did (after the start-up)
VOID_HEIGHTS = [0.0164, 0.0312]  # m above the distributor (Fig. 5)
VELOCITY_HEIGHTS = [0.015, 0.025, 0.035]  # m (Fig. 6)
SLAB = 0.0015  # m: spheres within this of a height count for its velocity profile (one CFD cell, 3 mm, in all)
WIDTH, DEPTH = 0.044, 0.010
X_BINS = 11  # 4 mm bins across the width for the particle velocities
HEIGHT, CELLS = 0.120, (16, 4, 40)  # the column's height; both routes' grid (x, y, z), uniform
RHO_P, RHO_G, G = 1000.0, 1.205, 9.81
FOAM_WRITE = 0.05  # s between winnowFoam's written fields (the built-in's frames: every 0.01 s)
ROUTES = {"builtin": "built-in CFD", "winnowfoam": "winnowFoam (OpenFOAM v1912)"}
COLOURS = {"builtin": "C0", "winnowfoam": "C3"}


def run(ctx, threads):
    folder = ctx.data(NAME)
    os.makedirs(folder, exist_ok=True)
    winnow = os.path.join(ctx.build, "apps", "winnow")
    case = os.path.join(ctx.root, "cases", "bubbling_bed", "case.toml")
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), WINNOW_BUILD=ctx.build)
    results = {}
    with open(os.path.join(folder, "log.txt"), "w") as log:
        r = subprocess.run([winnow, "run", case, "-o", os.path.join(folder, "builtin"), "--end-time", str(END_TIME),
                            "--no-plots"], env=env, stdout=log, stderr=subprocess.STDOUT)
    results[f"winnow run cases/bubbling_bed/case.toml --end-time {END_TIME:g} (built-in CFD)"] = r.returncode == 0
    with open(os.path.join(folder, "log_winnowfoam.txt"), "w") as log:
        r = subprocess.run([os.path.join(ctx.root, "adapters", "openfoam", "run-coupled"),
                            os.path.join(ctx.root, "cases", "bubbling_bed_openfoam"), case,
                            "--run-dir", os.path.join(folder, "winnowfoam"), "--end-time", str(END_TIME),
                            "--write-interval", str(FOAM_WRITE)], env=env, stdout=log, stderr=subprocess.STDOUT)
    results[f"adapters/openfoam/run-coupled cases/bubbling_bed_openfoam --end-time {END_TIME:g} (winnowFoam)"] = \
        r.returncode == 0
    return results


def frames(out, kind, t0):
    return [(t, os.path.join(out, f)) for t, f in vtk_frames.frame_times(os.path.join(out, kind + ".pvd")) if t >= t0]


def builtin_void_frames(out):
    """(cell centres x, z; [(t, void fraction as (nz, ny, nx))]) of the
    built-in route's fluid frames from START."""
    fs = frames(out, "fluid", START)
    first = vtk_frames.read_arrays(fs[0][1], ["x", "z"])
    xc, zc = 0.5 * (first["x"][1:] + first["x"][:-1]), 0.5 * (first["z"][1:] + first["z"][:-1])
    fields = ((t, vtk_frames.read_arrays(path, ["void_fraction"])["void_fraction"].reshape(len(zc), -1, len(xc)))
              for t, path in fs)
    return xc, zc, fields


def foam_void_frames(run_dir):
    """The same for winnowFoam's written times: its blockMesh grid is the
    built-in one (16 x 4 x 40 uniform cells, x fastest, then y, then z)."""
    nx, ny, nz = CELLS
    xc = (np.arange(nx) + 0.5) * WIDTH / nx
    zc = (np.arange(nz) + 0.5) * HEIGHT / nz
    times = sorted(float(d) for d in os.listdir(run_dir) if _is_time(d) and float(d) >= START - 1e-9)

    def field(t):
        name = next(d for d in os.listdir(run_dir) if _is_time(d) and abs(float(d) - t) < 1e-9)
        values = np.array(foam_results.read_field(os.path.join(run_dir, name, "voidfraction")))
        if values.size != nx * ny * nz:
            raise RuntimeError(f"{run_dir}/{name}/voidfraction: {values.size} cells, not {nx * ny * nz}")
        return values.reshape(nz, ny, nx)
    return xc, zc, ((t, field(t)) for t in times)


def _is_time(name):
    try:
        float(name)
        return True
    except ValueError:
        return False


def void_profiles(xc, zc, fields):
    """Time-averaged void fraction across the width (averaged over the
    depth) at each of VOID_HEIGHTS, linear in z between cell centres; also
    the averages over the first and the second half of the window, and the
    width- and time-averaged profile against height."""
    fields = list(fields)
    nx, nz = len(xc), len(zc)
    sums = np.zeros((2, len(VOID_HEIGHTS), nx))
    counts = [0, 0]
    column = np.zeros(nz)
    mid = 0.5 * (START + fields[-1][0])
    for t, eps3 in fields:
        eps = eps3.mean(axis=1)
        half = 0 if t < mid else 1
        counts[half] += 1
        column += eps.mean(axis=1)
        for h, z in enumerate(VOID_HEIGHTS):
            k = int(np.searchsorted(zc, z)) - 1
            w = (z - zc[k]) / (zc[k + 1] - zc[k])
            sums[half, h] += (1 - w) * eps[k] + w * eps[k + 1]
    halves = sums / np.array(counts)[:, None, None]
    return xc, (sums[0] + sums[1]) / sum(counts), halves, zc, column / len(fields), len(fields)


def velocity_profiles(out):
    """Time-averaged vertical velocity of the spheres within SLAB of each of
    VELOCITY_HEIGHTS, in X_BINS bins across the width (a sphere-weighted
    mean, as a measurement of the moving particles gives); and per half."""
    fs = frames(out, "particles", START)
    edges = np.linspace(0.0, WIDTH, X_BINS + 1)
    vsum = np.zeros((2, len(VELOCITY_HEIGHTS), X_BINS))
    count = np.zeros((2, len(VELOCITY_HEIGHTS), X_BINS))
    mid = 0.5 * (START + fs[-1][0])
    for t, path in fs:
        a = vtk_frames.read_arrays(path, ["position", "velocity"])
        x, z, vz = a["position"][:, 0], a["position"][:, 2], a["velocity"][:, 2]
        b = np.clip(np.searchsorted(edges, x) - 1, 0, X_BINS - 1)
        half = 0 if t < mid else 1
        for h, zh in enumerate(VELOCITY_HEIGHTS):
            sel = np.abs(z - zh) < SLAB
            vsum[half, h] += np.bincount(b[sel], weights=vz[sel], minlength=X_BINS)
            count[half, h] += np.bincount(b[sel], minlength=X_BINS)
    return 0.5 * (edges[1:] + edges[:-1]), vsum.sum(axis=0) / count.sum(axis=0), vsum / count


def monitors(path, drop_key):
    with open(path) as f:
        rows = [r for r in csv.DictReader(f) if float(r["time_s"]) >= START]
    t = np.array([float(r["time_s"]) for r in rows])
    dp = np.array([float(r[drop_key]) for r in rows])
    height = np.array([float(r["bed_height_m"]) for r in rows])
    solid = float(rows[0]["solid_volume_m3"])
    return t, dp, height, solid


def wall_load(path):
    """The walls' vertical load on the spheres (wall_load.csv: mean force over
    each interval, stamped at its end), per area of the distributor, from START."""
    with open(path) as f:
        rows = [r for r in csv.DictReader(f) if float(r["time_s"]) > START + 1e-9]
    return (np.array([float(r["time_s"]) for r in rows]),
            np.array([float(r["mean_force_z_N"]) for r in rows]) / (WIDTH * DEPTH))


def blocks_of(t, v, blocks=10):
    """The means of v over `blocks` equal spans of START..END_TIME (by time, so
    two signals sampled differently share their blocks)."""
    edges = np.linspace(START, END_TIME, blocks + 1)
    return np.array([v[(t > edges[b]) & (t <= edges[b + 1])].mean() for b in range(blocks)])


def route_data(folder, route):
    """Void fraction frames, the particle frames' folder and the monitors of
    one route; both routes' monitors measure the drop between the inlet and
    outlet faces less the gas column's weight."""
    out = os.path.join(folder, route)
    if route == "builtin":
        return builtin_void_frames(out), out, monitors(os.path.join(out, "monitors.csv"), "bed_pressure_drop_Pa")
    return (foam_void_frames(out), os.path.join(out, "dem"),
            monitors(os.path.join(out, "postProcessing", "winnow", "0", "monitors.csv"),
                     "pressure_drop_less_gas_head_Pa"))


def block_mean(v, blocks=10):
    """Mean and its standard error from `blocks` consecutive block means
    (blocks of 0.5 s: longer than a bubble's passage, so nearly independent)."""
    n = len(v) // blocks
    means = np.array([v[i * n:(i + 1) * n].mean() for i in range(blocks)])
    return means.mean(), means.std(ddof=1) / math.sqrt(blocks)


def dominant_frequency(t, dp):
    """The peak of the pressure-drop spectrum between 0.5 and 20 Hz: Welch's
    average of the periodograms of 1 s segments (Hann window, half overlap)."""
    dt = float(np.median(np.diff(t)))
    seg = min(int(round(1.0 / dt)), len(dp) // 2)  # a shorter window (a trial run) gets shorter segments
    window = np.hanning(seg)
    spectra = []
    for s in range(0, len(dp) - seg + 1, seg // 2):
        x = dp[s:s + seg] - dp[s:s + seg].mean()
        spectra.append(np.abs(np.fft.rfft(x * window)) ** 2)
    freq = np.fft.rfftfreq(seg, dt)
    power = np.mean(spectra, axis=0)
    band = (freq >= 0.5) & (freq <= 20.0)
    return float(freq[band][np.argmax(power[band])]), freq, power


def outer_and_middle(x, profile, wall_width=0.006, middle_width=0.016):
    """Means of a profile within wall_width of either side wall and within
    middle_width / 2 of the centre line."""
    near = (x < wall_width) | (x > WIDTH - wall_width)
    middle = np.abs(x - 0.5 * WIDTH) < 0.5 * middle_width
    return float(profile[near].mean()), float(profile[middle].mean())


def route_results(folder, route):
    """Every time average the page shows, for one route."""
    (xc, zc, fields), particles, (t, dp, height, solid) = route_data(folder, route)
    r = {}
    r["xc"], r["eps"], r["eps_halves"], r["zc"], column, r["n_fluid"] = void_profiles(xc, zc, fields)
    r["xv"], r["vz"], r["vz_halves"] = velocity_profiles(particles)
    r["t"], r["dp"] = t, dp
    r["weight"] = solid * (RHO_P - RHO_G) * G / (WIDTH * DEPTH)
    r["dp_mean"], r["dp_se"] = block_mean(dp)
    # The momentum balance: what the gas does not carry of the bed's weight,
    # the distributor and the side walls do (docs/case-file.md, "Wall load").
    dem_out = particles
    tw, fw = wall_load(os.path.join(dem_out, "wall_load.csv"))
    r["wall_mean"] = float(fw.mean())
    both = blocks_of(t, dp) + blocks_of(tw - 0.5 * float(np.median(np.diff(tw))), fw)
    r["balance_mean"], r["balance_se"] = float(both.mean()), float(both.std(ddof=1) / math.sqrt(len(both)))
    r["h_mean"], r["h_se"] = block_mean(height)
    r["f_peak"], r["freq"], r["power"] = dominant_frequency(t, dp)
    # The bed's surface: where the time- and width-averaged solid fraction
    # falls to half of its value low in the bed (at 10 mm).
    zc, solid_col = r["zc"], 1.0 - column
    dense = float(np.interp(0.010, zc, solid_col))
    k = int(np.argmax((zc > 0.010) & (solid_col < 0.5 * dense)))
    r["surface"] = float(zc[k - 1] + (0.5 * dense - solid_col[k - 1]) * (zc[k] - zc[k - 1])
                         / (solid_col[k] - solid_col[k - 1]))
    r["settled"] = solid / (0.6 * WIDTH * DEPTH)  # the same spheres at a random packing's 0.6 solids
    return r


def route_checks(label, r):
    """One route's checks and the table's rows of features, from the numbers."""
    checks = [Check(f"{label}: momentum balance: mean bed pressure drop plus the walls' load per area, Pa "
                    f"(± {r['balance_se']:.1f} standard error of 10 block means)",
                    r["balance_mean"], r["weight"], max(3.0 * r["balance_se"] / r["weight"], 0.01),
                    reference_name="(buoyant weight per area)")]
    rows = []
    for h, z in enumerate(VOID_HEIGHTS):
        wall, middle = outer_and_middle(r["xc"], r["eps"][h])
        halves = [outer_and_middle(r["xc"], r["eps_halves"][s, h]) for s in range(2)]
        spread = abs((halves[0][1] - halves[0][0]) - (halves[1][1] - halves[1][0])) / 2
        rows.append((f"void fraction at {1e3 * z:.1f} mm", f"walls {wall:.3f}, middle {middle:.3f}",
                     f"{middle - wall:+.3f} (halves ± {spread:.3f})"))
        if h == 0:
            checks.append(Check(f"{label}: 16.4 mm: void fraction in the middle minus at the walls, less twice "
                                "its spread between the halves", middle - wall - 2 * spread, 0.0, 0.0,
                                at_least=True,
                                reference_name="(lower near the walls: Muller et al. 2009, He et al. 2020)"))
    for h, z in enumerate(VELOCITY_HEIGHTS):
        vz = r["vz"][h]
        wall, middle = outer_and_middle(r["xv"], vz, wall_width=0.008, middle_width=0.012)
        halves = [outer_and_middle(r["xv"], r["vz_halves"][s, h], 0.008, 0.012) for s in range(2)]
        spread_m = abs(halves[0][1] - halves[1][1]) / 2
        spread_w = abs(halves[0][0] - halves[1][0]) / 2
        rows.append((f"vertical particle velocity at {1e3 * z:.0f} mm, m/s",
                     f"walls {wall:+.3f}, middle {middle:+.3f}", f"halves ± {spread_w:.3f} / ± {spread_m:.3f}"))
        # The paper's "up-turning tails": the bin at a wall moving up relative to its inner neighbour.
        tails = [vz[0] - vz[1], vz[-1] - vz[-2]]
        rows.append((f"up-turning tail at the walls, {1e3 * z:.0f} mm (outer bin minus the next, m/s)",
                     f"left {tails[0]:+.3f}, right {tails[1]:+.3f}",
                     "turns up" if min(tails) > 0 else ("one side" if max(tails) > 0 else "no tail")))
        checks.append(Check(f"{label}: {1e3 * z:.0f} mm: mean vertical velocity in the middle, m/s, less twice "
                            "its spread", middle - 2 * spread_m, 0.0, 0.0, at_least=True,
                            reference_name="(rising in the centre)"))
        checks.append(Check(f"{label}: {1e3 * z:.0f} mm: mean downward velocity at the walls, m/s, less twice "
                            "its spread", -wall - 2 * spread_w, 0.0, 0.0, at_least=True,
                            reference_name="(falling at the walls)"))
    checks.append(Check(f"{label}: bed surface (half the dense solid fraction), m", r["surface"], 0.05, 0.2,
                        reference_name="(≈ 0.05 m expanded, Khawaja 2015)"))
    rows.append(("bed height (95 % of the solids below), m", f"{r['h_mean']:.4f} ± {r['h_se']:.4f}",
                 "the monitor's `bed_height_m`, block means"))
    rows.append(("bed surface (half the dense solid fraction), m", f"{r['surface']:.4f}",
                 "from the averaged void fraction against height"))
    rows.append(("settled height (0.6 solids), m", f"{r['settled']:.4f}", "≈ 0.03 m quoted"))
    rows.append(("mean bed pressure drop, Pa", f"{r['dp_mean']:.1f} ± {r['dp_se']:.1f}",
                 f"buoyant weight per area {r['weight']:.1f}"))
    rows.append(("the walls' mean vertical load per area (distributor and side walls), Pa", f"{r['wall_mean']:.2f}",
                 "wall_load.csv"))
    rows.append(("dominant pressure-drop frequency, Hz", f"{r['f_peak']:.2f}", "resolution 1 Hz (1 s segments)"))
    rows.append(("fluid frames averaged", f"{r['n_fluid']}", "every 0.01 s (built-in), "
                 f"{FOAM_WRITE:g} s (winnowFoam)"))
    return checks, rows


def plots(ctx, plt, results):
    fig, ax = plt.subplots(1, 2, figsize=(10.5, 4))
    for route, r in results.items():
        c = COLOURS[route]
        for h, z in enumerate(VOID_HEIGHTS):
            ax[h].plot(1e3 * r["xc"], r["eps"][h], c + "o-", label=f"{ROUTES[route]}, {START:g}–{END_TIME:g} s")
            for s in range(2):
                ax[h].plot(1e3 * r["xc"], r["eps_halves"][s, h], c + ":", alpha=0.6,
                           label="its two halves" if s == 0 else None)
    for h, z in enumerate(VOID_HEIGHTS):
        ax[h].set(xlabel="x across the width, mm", ylabel="time-averaged void fraction",
                  title=f"{1e3 * z:.1f} mm above the distributor (paper's Fig. 5{'ab'[h]})")
    save_figure(ctx, plt, fig, ax, "bubbling_bed_void.png")
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    for route, r in results.items():
        c = COLOURS[route]
        for h, z in enumerate(VELOCITY_HEIGHTS):
            ax[h].plot(1e3 * r["xv"], r["vz"][h], c + "o-", label=ROUTES[route])
            for s in range(2):
                ax[h].plot(1e3 * r["xv"], r["vz_halves"][s, h], c + ":", alpha=0.6,
                           label="its two halves" if s == 0 else None)
    for h, z in enumerate(VELOCITY_HEIGHTS):
        ax[h].axhline(0.0, color="k", lw=0.6)
        ax[h].set(xlabel="x across the width, mm", ylabel="mean vertical particle velocity, m/s",
                  title=f"{1e3 * z:.0f} mm (paper's Fig. 6{'abc'[h]})")
    save_figure(ctx, plt, fig, ax, "bubbling_bed_velocity.png", fontsize=7)
    fig, ax = plt.subplots(1, 2, figsize=(10.5, 4))
    for route, r in results.items():
        c = COLOURS[route]
        ax[0].plot(r["t"], r["dp"], c + "-", lw=0.4, alpha=0.8, label=ROUTES[route])
        ax[1].semilogy(r["freq"][1:], r["power"][1:], c + "-", label=f"{ROUTES[route]}: peak {r['f_peak']:.1f} Hz")
    ax[0].axhline(next(iter(results.values()))["weight"], color="k", ls="--", label="buoyant weight per area")
    ax[0].set(xlabel="t, s", ylabel="Pa", title="pressure drop across the bed")
    ax[1].set(xlim=(0, 20), xlabel="frequency, Hz", ylabel="power (arbitrary)",
              title="its spectrum (Welch, 1 s segments)")
    save_figure(ctx, plt, fig, ax, "bubbling_bed_pressure.png")


def page(ctx, plt):
    folder = ctx.data(NAME)
    results = {route: route_results(folder, route) for route in ROUTES}
    checks, table_rows = [], {}
    for route, r in results.items():
        c, rows = route_checks(ROUTES[route], r)
        checks += c
        table_rows[route] = rows
    plots(ctx, plt, results)
    table = ["| quantity | " + " | ".join(ROUTES.values()) + " | note |",
             "| --- | " + " | ".join("---" for _ in ROUTES) + " | --- |"]
    for k, (what, _, note) in enumerate(table_rows["builtin"]):
        values = [table_rows[route][k][1] for route in ROUTES]
        notes = [table_rows[route][k][2] for route in ROUTES]
        note = note if notes[0] == notes[1] else " / ".join(notes)
        table.append(f"| {what} | " + " | ".join(values) + f" | {note} |")
    body = BODY.replace("{TABLE}", "\n".join(table)).replace("{START}", f"{START:g}").replace("{END}", f"{END_TIME:g}")
    return body, checks


BODY = """
`cases/bubbling_bed` as committed (the quasi-2D bed of He et al. 2020,
section 3.1, after Muller et al. 2009, *Particuology* 7:297–306: 44 × 10 ×
120 mm, 9,240 spheres of 1.2 mm and 1000 kg/m³, air at 0.9 m/s through the
distributor; 16 × 4 × 40 cells), run to {END} s by both CFD routes, the
same DEM case file each time: `winnow run` with the built-in solver, and
winnowFoam (OpenFOAM v1912, PIMPLE, on `cases/bubbling_bed_openfoam`'s
blockMesh grid of the same cells) through `adapters/openfoam/run-coupled`.
Everything below is averaged over {START}–{END} s (the block
falls and packs in 0.1 s and bubbles from about 0.2 s; the paper, too,
starts its averages at 3 s), from the frames written every 0.01 s
(winnowFoam's gas fields every 0.05 s) and the monitors written every CFD
step. The paper ran 20 s (3–20 s averaged); these runs stop at {END} s to
keep the case's run time under an hour on two cores (about 2 minutes a
simulated second by the built-in route, 1.5 by winnowFoam's). **Convergence** is checked by
splitting the window in two halves: each profile is drawn for both halves
(dotted), and every feature below must exceed twice its difference between
the halves.

Muller et al.'s MRI data are published as figures only (no table), so the
comparison is with the features the paper reports (He et al. 2020, p. 16–17):
at 16.4 mm a **lower void fraction near the side walls**, where the bubbles
rising in the middle leave the solids; at 31.2 mm the paper's simulation
under-predicts the middle and over-predicts the walls against the
experiment; the particles **rise in the centre and fall at the walls**, with
tails turning up close to the walls at 15 and 25 mm. The expanded bed is
about 0.05 m from about 0.03 m settled (Khawaja 2015, quoting the
experiment); the surface here is taken where the averaged solid fraction
falls to half its value at 10 mm, and checked within 20 % of 0.05 m (the
quoted height has one significant figure, ± 10 %, and a bubbling surface's
definition moves it by as much again). The **momentum balance** is checked
instead of the pressure drop alone: over a long window the spheres' momentum
does not change, so the bed's buoyant weight is carried by the gas (the
pressure drop times the area) and by the walls (spheres resting on the
distributor, friction on the side walls), whose load the DEM measures
exactly (`wall_load.csv`, `[output] wall_load_interval` in the case). Their
sum per area must equal the buoyant weight per area within three standard
errors of its 10 block means (at least 1 %). The pressure drop alone must
fall short of the weight by what the walls carry: checking it against the
weight, as this page did before, passes a route that overstates its drop by
the walls' share (about 2 % here) and fails one that gets it right. The pressure signal's dominant frequency is
reported; there is no published value for this bed to compare it with.
Both routes are checked alike, each against the references (not against
each other: their beds bubble differently in detail, staggered against
collocated schemes, so only the averages can agree). The table says, from
the numbers, whether each feature is there: the
checks assert the wall-to-middle contrasts; the up-turning tails are
reported, not asserted (4 mm bins resolve them only in the bin at each
wall, and the paper gives them as a qualitative difference from earlier
simulations).

{TABLE}

![void fraction](figures/bubbling_bed_void.png)

![particle velocity](figures/bubbling_bed_velocity.png)

![pressure drop](figures/bubbling_bed_pressure.png)

Still to come: a longer window like the paper's 20 s.
"""

"""The reference paper's bubbling bed (cases/bubbling_bed: He et al. 2020,
section 3.1, after Muller et al. 2009) run long enough for time averages:
the void fraction across the width at 16.4 and 31.2 mm (the paper's Fig. 5),
the particles' vertical velocity at 15, 25 and 35 mm (Fig. 6), the bed
height, the pressure drop against the bed's weight and its dominant
frequency. The built-in CFD route; winnowFoam's is still to come."""
import csv
import math
import os
import subprocess

import numpy as np

from report import Check, save_figure
import vtk_frames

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
RHO_P, RHO_G, G = 1000.0, 1.205, 9.81


def run(ctx, threads):
    folder = ctx.data(NAME)
    os.makedirs(folder, exist_ok=True)
    winnow = os.path.join(ctx.build, "apps", "winnow")
    case = os.path.join(ctx.root, "cases", "bubbling_bed", "case.toml")
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    with open(os.path.join(folder, "log.txt"), "w") as log:
        r = subprocess.run([winnow, "run", case, "-o", os.path.join(folder, "builtin"), "--end-time", str(END_TIME),
                            "--no-plots"], env=env, stdout=log, stderr=subprocess.STDOUT)
    return {f"winnow run cases/bubbling_bed/case.toml --end-time {END_TIME:g} (built-in CFD)": r.returncode == 0}


def frames(out, kind, t0):
    return [(t, os.path.join(out, f)) for t, f in vtk_frames.frame_times(os.path.join(out, kind + ".pvd")) if t >= t0]


def void_profiles(out):
    """Time-averaged void fraction across the width (averaged over the
    depth) at each of VOID_HEIGHTS, linear in z between cell centres; also
    the averages over the first and the second half of the window, and the
    width- and time-averaged profile against height."""
    fs = frames(out, "fluid", START)
    first = vtk_frames.read_arrays(fs[0][1], ["x", "z"])
    xc, zc = 0.5 * (first["x"][1:] + first["x"][:-1]), 0.5 * (first["z"][1:] + first["z"][:-1])
    nx, nz = len(xc), len(zc)
    sums = np.zeros((2, len(VOID_HEIGHTS), nx))
    counts = [0, 0]
    column = np.zeros(nz)
    mid = 0.5 * (START + fs[-1][0])
    for t, path in fs:
        eps = vtk_frames.read_arrays(path, ["void_fraction"])["void_fraction"].reshape(nz, -1, nx).mean(axis=1)
        half = 0 if t < mid else 1
        counts[half] += 1
        column += eps.mean(axis=1)
        for h, z in enumerate(VOID_HEIGHTS):
            k = int(np.searchsorted(zc, z)) - 1
            w = (z - zc[k]) / (zc[k + 1] - zc[k])
            sums[half, h] += (1 - w) * eps[k] + w * eps[k + 1]
    halves = sums / np.array(counts)[:, None, None]
    return xc, (sums[0] + sums[1]) / sum(counts), halves, zc, column / len(fs), len(fs)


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


def monitors(out):
    with open(os.path.join(out, "monitors.csv")) as f:
        rows = [r for r in csv.DictReader(f) if float(r["time_s"]) >= START]
    t = np.array([float(r["time_s"]) for r in rows])
    dp = np.array([float(r["bed_pressure_drop_Pa"]) for r in rows])
    height = np.array([float(r["bed_height_m"]) for r in rows])
    solid = float(rows[0]["solid_volume_m3"])
    return t, dp, height, solid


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


def page(ctx, plt):
    out = os.path.join(ctx.data(NAME), "builtin")
    xc, eps, eps_halves, zc, column, n_fluid = void_profiles(out)
    xv, vz, vz_halves = velocity_profiles(out)
    t, dp, height, solid = monitors(out)
    weight = solid * (RHO_P - RHO_G) * G / (WIDTH * DEPTH)
    dp_mean, dp_se = block_mean(dp)
    h_mean, h_se = block_mean(height)
    f_peak, freq, power = dominant_frequency(t, dp)
    # The bed's surface: where the time- and width-averaged solid fraction
    # falls to half of its value low in the bed (at 10 mm).
    solid_col = 1.0 - column
    dense = float(np.interp(0.010, zc, solid_col))
    k = int(np.argmax((zc > 0.010) & (solid_col < 0.5 * dense)))
    surface = float(zc[k - 1] + (0.5 * dense - solid_col[k - 1]) * (zc[k] - zc[k - 1]) / (solid_col[k] - solid_col[k - 1]))
    settled = solid / (0.6 * WIDTH * DEPTH)  # the same spheres at a random packing's 0.6 solids

    checks = [Check(f"mean bed pressure drop, Pa (± {dp_se:.1f} standard error of 10 block means)", dp_mean, weight,
                    max(3.0 * dp_se / weight, 0.01), reference_name="(buoyant weight per area)")]
    feature_rows = []
    for h, z in enumerate(VOID_HEIGHTS):
        wall, middle = outer_and_middle(xc, eps[h])
        halves = [outer_and_middle(xc, eps_halves[s, h]) for s in range(2)]
        spread = abs((halves[0][1] - halves[0][0]) - (halves[1][1] - halves[1][0])) / 2
        feature_rows.append((f"void fraction at {1e3 * z:.1f} mm", f"walls {wall:.3f}, middle {middle:.3f}",
                             f"{middle - wall:+.3f} (halves ± {spread:.3f})"))
        if h == 0:
            checks.append(Check("16.4 mm: void fraction in the middle minus at the walls, less twice its "
                                "spread between the halves", middle - wall - 2 * spread, 0.0, 0.0, at_least=True,
                                reference_name="(lower near the walls: Muller et al. 2009, He et al. 2020)"))
    for h, z in enumerate(VELOCITY_HEIGHTS):
        wall, middle = outer_and_middle(xv, vz[h], wall_width=0.008, middle_width=0.012)
        halves = [outer_and_middle(xv, vz_halves[s, h], 0.008, 0.012) for s in range(2)]
        spread_m = abs(halves[0][1] - halves[1][1]) / 2
        spread_w = abs(halves[0][0] - halves[1][0]) / 2
        feature_rows.append((f"vertical particle velocity at {1e3 * z:.0f} mm, m/s",
                             f"walls {wall:+.3f}, middle {middle:+.3f}", f"halves ± {spread_w:.3f} / ± {spread_m:.3f}"))
        # The paper's "up-turning tails": the bin at a wall moving up relative to its inner neighbour.
        tails = [vz[h][0] - vz[h][1], vz[h][-1] - vz[h][-2]]
        feature_rows.append((f"up-turning tail at the walls, {1e3 * z:.0f} mm (outer bin minus the next, m/s)",
                             f"left {tails[0]:+.3f}, right {tails[1]:+.3f}",
                             "turns up" if min(tails) > 0 else ("one side" if max(tails) > 0 else "no tail")))
        checks.append(Check(f"{1e3 * z:.0f} mm: mean vertical velocity in the middle, m/s, less twice its spread",
                            middle - 2 * spread_m, 0.0, 0.0, at_least=True, reference_name="(rising in the centre)"))
        checks.append(Check(f"{1e3 * z:.0f} mm: mean downward velocity at the walls, m/s, less twice its spread",
                            -wall - 2 * spread_w, 0.0, 0.0, at_least=True, reference_name="(falling at the walls)"))
    checks.append(Check("bed surface (half the dense solid fraction), m", surface, 0.05, 0.2,
                        reference_name="(≈ 0.05 m expanded, Khawaja 2015)"))

    fig, ax = plt.subplots(1, 2, figsize=(10.5, 4))
    for h, z in enumerate(VOID_HEIGHTS):
        ax[h].plot(1e3 * xc, eps[h], "C0o-", label=f"Winnow, {START:g}–{END_TIME:g} s")
        for s, style in enumerate(["C1:", "C2:"]):
            ax[h].plot(1e3 * xc, eps_halves[s, h], style, label=f"half {s + 1} of the window")
        ax[h].set(xlabel="x across the width, mm", ylabel="time-averaged void fraction",
                  title=f"{1e3 * z:.1f} mm above the distributor (paper's Fig. 5{'ab'[h]})")
    save_figure(ctx, plt, fig, ax, "bubbling_bed_void.png")
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    for h, z in enumerate(VELOCITY_HEIGHTS):
        ax[h].plot(1e3 * xv, vz[h], "C0o-", label="Winnow")
        for s, style in enumerate(["C1:", "C2:"]):
            ax[h].plot(1e3 * xv, vz_halves[s, h], style, label=f"half {s + 1}")
        ax[h].axhline(0.0, color="k", lw=0.6)
        ax[h].set(xlabel="x across the width, mm", ylabel="mean vertical particle velocity, m/s",
                  title=f"{1e3 * z:.0f} mm (paper's Fig. 6{'abc'[h]})")
    save_figure(ctx, plt, fig, ax, "bubbling_bed_velocity.png")
    fig, ax = plt.subplots(1, 2, figsize=(10.5, 4))
    ax[0].plot(t, dp, "C0-", lw=0.4, label="bed pressure drop")
    ax[0].axhline(weight, color="k", ls="--", label="buoyant weight per area")
    ax[0].set(xlabel="t, s", ylabel="Pa", title="pressure drop across the bed")
    ax[1].semilogy(freq[1:], power[1:], "C0-", label="Welch spectrum, 1 s segments")
    ax[1].axvline(f_peak, color="C1", ls="--", label=f"peak {f_peak:.1f} Hz")
    ax[1].set(xlim=(0, 20), xlabel="frequency, Hz", ylabel="power (arbitrary)", title="its spectrum")
    save_figure(ctx, plt, fig, ax, "bubbling_bed_pressure.png")

    table = ["| quantity | value | note |", "| --- | --- | --- |"]
    table += [f"| {a} | {b} | {c} |" for a, b, c in feature_rows]
    table.append(f"| bed height (95 % of the solids below), m | {h_mean:.4f} ± {h_se:.4f} | the monitor's "
                 f"`bed_height_m`, block means |")
    table.append(f"| bed surface (half the dense solid fraction), m | {surface:.4f} | from the averaged void "
                 f"fraction against height |")
    table.append(f"| settled height (0.6 solids), m | {settled:.4f} | ≈ 0.03 m quoted |")
    table.append(f"| dominant pressure-drop frequency, Hz | {f_peak:.2f} | resolution 1 Hz (1 s segments) |")
    table.append(f"| fluid frames averaged | {n_fluid} | every 0.01 s |")
    body = BODY.replace("{TABLE}", "\n".join(table)).replace("{START}", f"{START:g}").replace("{END}", f"{END_TIME:g}")
    return body, checks


BODY = """
`cases/bubbling_bed` as committed (the quasi-2D bed of He et al. 2020,
section 3.1, after Muller et al. 2009, *Particuology* 7:297–306: 44 × 10 ×
120 mm, 9,240 spheres of 1.2 mm and 1000 kg/m³, air at 0.9 m/s through the
distributor; 16 × 4 × 40 cells), run by `winnow run` with the built-in CFD
to {END} s; everything below is averaged over {START}–{END} s (the block
falls and packs in 0.1 s and bubbles from about 0.2 s; the paper, too,
starts its averages at 3 s), from the frames written every 0.01 s and the
monitors written every CFD step. The paper ran 20 s (3–20 s averaged); this
run stops at {END} s to keep the report's run time near half an hour (about
2 minutes a simulated second on two cores). **Convergence** is checked by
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
definition moves it by as much again). The mean pressure drop must equal
the bed's buoyant weight per area within three standard errors of its 10
block means (at least 1 %). The pressure signal's dominant frequency is
reported; there is no published value for this bed to compare it with.
The table says, from the numbers, whether each feature is there: the
checks assert the wall-to-middle contrasts; the up-turning tails are
reported, not asserted (4 mm bins resolve them only in the bin at each
wall, and the paper gives them as a qualitative difference from earlier
simulations).

{TABLE}

![void fraction](figures/bubbling_bed_void.png)

![particle velocity](figures/bubbling_bed_velocity.png)

![pressure drop](figures/bubbling_bed_pressure.png)

Still to come: the same with winnowFoam (the OpenFOAM route), shown with
these, and a longer window like the paper's.
"""

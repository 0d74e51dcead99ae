#!/usr/bin/env python3
"""The gas-solid cyclone (cases/cyclone) coupled: winnowFoam + the DEM server.

Copies cases/cyclone into WORK/case (the source tree is not written to),
runs its Allrun there on the coarse mesh (make_mesh builds the OpenFOAM mesh
and the matching DEM walls), serially, for STEPS CFD steps of 5e-5 s (the
DEM sub-steps each 6 times), and checks with numbers:

  1. Feed: the particle count at every step equals mass_rate / m_sphere x t
     (45,836.6 spheres/s) within 2 spheres (the insertion's granularity:
     whole spheres, at DEM steps); none leaves in so short a run.
  2. Solid volume: the void fraction's sum (1 - eps) V equals the particles'
     volume, mass / 2500 kg/m^3, to 1e-9 relative (particle-shares mode).
  3. Gas continuity, eps-weighted: the final pressure corrector of every
     step leaves a mean |error| per cell below 1e-4 of the volume fraction
     the gas flow carries through the cyclone in a step, Q dt / V (Q the
     0.025 m^3/s inflow, V the mesh's volume from checkMesh): continuity to
     0.01 % of the throughput with the case's own pressure tolerance (1e-6).
  4. Every void fraction at the end lies in (0, 1], none NaN.
  5. A positive inlet-outlet pressure drop (monitors.csv) over the last
     half of the run, and below 10 x the Shepherd-Lapple estimate 1,920 Pa
     (nothing blew up). Only a sanity bound, on purpose: 60 steps (3 ms)
     are the gas's start-up, where the drop is still rising (measured
     198-311 Pa over the last half, against the steady k-epsilon drop of
     about 670 Pa in cases/cyclone/README.md), so no correlation applies
     yet; the steady drop against Shepherd-Lapple is the validation
     report's (issue 19), not this test's.
  6. Gas volume balance: the superficial flow out minus in (sum of alphaPhi
     on the patches, function objects superficialFlowIn/Out) integrated over
     the run equals the growth of the solid volume in the cells (the solids
     that came in displaced that much gas) within 5 %; the inflow is
     0.025 m^3/s (20 m/s x 1.25e-3 m^2) to 1e-6 relative.
  7. Restart: the same run in two halves, the second continued from the DEM
     server's checkpoint and winnowFoam's written time (Allrun --restart,
     run-coupled --restart). The second half writes its monitors from the
     restart time on, one row per step; at the end it has the same particle
     count and its pressure drop and solid volume agree with the straight
     run's within 1e-4 relative (the gas restarts from fields written with
     8 digits, so not bit for bit; the DEM side alone restarts bit for bit:
     tests/test_link.cpp). The server's outlets.csv has one row per
     [output] outlet_interval (1 ms) and one at the first half's end, each
     time once: 0.001, 0.0015, 0.002 and 0.003 s for 60 steps.
  8. The case's run_report.py on the restarted run (its two monitor files
     merged) reports one window per millisecond with the hold-up at each
     window's end equal to the monitors' particle count then, nothing
     collected yet, and the last window's mean pressure drop equal to the
     mean of the monitors' rows in it.
  9. Allrun --loading 1 (half the shipped feed) for 10 steps: the particle
     count follows 0.030 kg/s / m_sphere x t within 2 spheres, as in 1.
Exit status 0 when all hold; the figures are printed either way.
"""
import argparse
import csv
import glob
import json
import math
import os
import re
import shutil
import subprocess
import sys

from foam_results import continuity_errors, read_field

DENSITY = 2500.0                                   # case.toml [[material]] solids
SPHERE_MASS = DENSITY * math.pi / 6 * 1e-3 ** 3    # 1 mm sphere
FEED = 0.060 / SPHERE_MASS                         # case.toml [[insertion]] mass_rate
DT = 5e-5                                          # Allrun --coarse
Q_IN = 20.0 * 0.05 * 0.025                         # m^3/s
SHEPHERD_LAPPLE = 1920.0                           # Pa, cases/cyclone/README.md


def flow(run_dir, name):
    """{time: sum(alphaPhi)} from a surfaceFieldValue function object."""
    out = {}
    for path in glob.glob(os.path.join(run_dir, "postProcessing", name, "*", "surfaceFieldValue.dat")):
        with open(path) as f:
            for line in f:
                if line.startswith("#") or not line.strip():
                    continue
                t, v = line.split()[:2]
                out[round(float(t) / DT)] = float(v)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", required=True, help="the Winnow checkout")
    ap.add_argument("--work", required=True, help="scratch folder (build tree)")
    ap.add_argument("--steps", type=int, default=40)
    args = ap.parse_args()
    root = os.path.abspath(args.root)
    work = os.path.abspath(args.work)
    case = os.path.join(work, "case")
    run_dir = os.path.join(work, "run")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    src = os.path.join(root, "cases", "cyclone")
    shutil.copytree(src, case, ignore=shutil.ignore_patterns(
        "results", "polyMesh", "log.*", "walls.stl", "blockMeshDict", "__pycache__", "postProcessing"))
    end = args.steps * DT
    env = dict(os.environ, WINNOW_ROOT=root, OMP_NUM_THREADS="1")
    cmd = [os.path.join(case, "Allrun"), "--coarse", "--end-time", repr(end),
           "--write-interval", repr(end), "--run-dir", run_dir, "--timeout", "900"]
    print("running:", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, env=env)

    failures = []

    def check(ok, what):
        print(("ok    " if ok else "FAIL  ") + what, flush=True)
        if not ok:
            failures.append(what)

    with open(os.path.join(run_dir, "postProcessing/winnow/0/monitors.csv")) as f:
        rows = list(csv.DictReader(f))
    check(len(rows) == args.steps, f"monitors.csv: {len(rows)} rows for {args.steps} steps")

    # 1. The feed.
    worst = max(abs(int(r["particles"]) - FEED * float(r["time_s"])) for r in rows)
    last = rows[-1]
    check(worst <= 2.0, f"feed: particle count vs {FEED:.1f}/s x t, largest |difference| {worst:.2f} "
                        f"(tolerance 2); at t = {float(last['time_s']):g} s {last['particles']} "
                        f"vs {FEED * float(last['time_s']):.1f}")

    # 2. Solid volume.
    worst = 0.0
    for r in rows:
        vp = float(r["particle_mass_kg"]) / DENSITY
        vs = float(r["solid_volume_m3"])
        worst = max(worst, abs(vs - vp) / vp if vp > 0 else abs(vs))
    check(worst <= 1e-9, f"solid volume in the cells vs the particles', largest relative difference "
                         f"{worst:.3g} (tolerance 1e-9); last {float(last['solid_volume_m3']):.6g} m^3")

    # 3. Gas continuity.
    errors = continuity_errors(os.path.join(run_dir, "log.winnowFoam"))
    with open(os.path.join(run_dir, "case", "log.checkMesh")) as f:
        volume = float(re.search(r"Total volume = ([0-9.eE+-]+?)\.?\s", f.read()).group(1))
    throughput = Q_IN * DT / volume
    check(len(errors) == args.steps and max(errors) <= 1e-4 * throughput,
          f"continuity error after the last corrector over {len(errors)} steps: largest {max(errors):.3g}, "
          f"{max(errors) / throughput:.3g} of the throughput per step Q dt / V = {throughput:.3g} "
          f"(tolerance 1e-4 of it)")

    # 4. Void fraction range at the end.
    tdir = [d for d in os.listdir(run_dir) if re.fullmatch(r"[0-9.e+-]+", d) and d != "0"
            and abs(float(d) - end) < 0.5 * DT]
    eps = read_field(os.path.join(run_dir, tdir[0], "voidfraction")) if tdir else [math.nan]
    check(all(0 < e <= 1 for e in eps),
          f"void fraction at t = {end:g} s within (0, 1]: min {min(eps):.6g}, max {max(eps):.6g}")

    # 5. Pressure drop.
    drops = [float(r["pressure_drop_Pa"]) for r in rows[len(rows) // 2:]]
    check(all(0 < d < 10 * SHEPHERD_LAPPLE for d in drops) and not any(math.isnan(d) for d in drops),
          f"pressure drop inlet -> outlet over the last half: {min(drops):.4g} ... {max(drops):.4g} Pa "
          f"(positive, below 10 x {SHEPHERD_LAPPLE:g} Pa)")

    # 6. Gas volume balance.
    q_in, q_out = flow(run_dir, "superficialFlowIn"), flow(run_dir, "superficialFlowOut")
    steps = sorted(set(q_in) & set(q_out))
    check(len(steps) == args.steps, f"flow rates: {len(steps)} steps with both patches")
    if steps:
        inflow = [-q_in[s] for s in steps]
        worst = max(abs(q - Q_IN) / Q_IN for q in inflow)
        check(worst <= 1e-6, f"superficial gas inflow {inflow[-1]:.8g} m^3/s vs {Q_IN:g}, largest relative "
                             f"difference {worst:.3g} (tolerance 1e-6)")
        net = sum((q_out[s] + q_in[s]) * DT for s in steps)      # out - in, m^3
        grown = float(last["solid_volume_m3"])                   # solids at t = 0: none
        rel = abs(net - grown) / grown if grown > 0 else math.inf
        check(rel <= 0.05, f"gas volume: out - in over the run {net:.5g} m^3 vs the solids' growth "
                           f"{grown:.5g} m^3, relative difference {rel:.3g} (tolerance 0.05); "
                           f"last step out {q_out[steps[-1]]:.8g}, in {-q_in[steps[-1]]:.8g} m^3/s")

    # 7. Restart halfway.
    half = args.steps // 2
    run2 = os.path.join(work, "run_restart")
    allrun = [os.path.join(case, "Allrun"), "--coarse", "--write-interval", repr(half * DT), "--run-dir", run2,
              "--timeout", "900"]
    subprocess.run(allrun + ["--end-time", repr(half * DT)], check=True, env=env)
    subprocess.run(allrun + ["--end-time", repr(end), "--restart"], check=True, env=env)
    monitors = [d for d in glob.glob(os.path.join(run2, "postProcessing/winnow/*/monitors.csv"))
                if os.path.basename(os.path.dirname(d)) != "0"]
    second = list(csv.DictReader(open(monitors[0]))) if len(monitors) == 1 else []
    check(len(second) == args.steps - half,
          f"restart at step {half}: {len(second)} monitor rows in {monitors} for {args.steps - half} steps")
    if second:
        a, b = last, second[-1]
        check(a["particles"] == b["particles"] and abs(float(a["time_s"]) - float(b["time_s"])) < 0.5 * DT,
              f"restart: {b['particles']} particles at t = {float(b['time_s']):g} s vs {a['particles']} straight")
        for key in ("pressure_drop_Pa", "solid_volume_m3"):
            rel = abs(float(b[key]) - float(a[key])) / abs(float(a[key]))
            check(rel <= 1e-4, f"restart: {key} {float(b[key]):.9g} vs {float(a[key]):.9g} straight, "
                               f"relative difference {rel:.3g} (tolerance 1e-4)")
    with open(os.path.join(run2, "log.dem")) as f:
        check("restarted from" in f.read(), "restart: the DEM server says it restarted from the checkpoint")
    times = [float(r["time_s"]) for r in csv.DictReader(open(os.path.join(run2, "dem", "outlets.csv")))]
    expected = sorted({round(k * 1e-3, 9) for k in range(1, int(end / 1e-3 + 0.5) + 1)} | {round(half * DT, 9), round(end, 9)})
    check(len(times) == len(expected) and all(abs(a - b) < 0.5 * DT for a, b in zip(times, expected)),
          f"the server's outlets.csv: rows at {times} s (expected {expected})")

    # 8. The run report.
    report_json = os.path.join(work, "run_report.json")
    subprocess.run(["/usr/bin/python3", os.path.join(case, "run_report.py"), run2, "--window", "0.001",
                    "--json", report_json], check=True)
    report = json.load(open(report_json))
    windows = report["windows"]
    by_step = {round(float(r["time_s"]) / DT): r for r in rows}
    held_ok = all(w["held_up"] == int(by_step[round(w["t1"] / DT)]["particles"]) for w in windows)
    in_last = [float(r["pressure_drop_Pa"]) for r in rows if windows and float(r["time_s"]) > windows[-1]["t0"] + 1e-12]
    dp_ok = bool(windows) and bool(in_last) and \
        abs(windows[-1]["pressure_drop_Pa"] - sum(in_last) / len(in_last)) <= 1e-3 * abs(windows[-1]["pressure_drop_Pa"])
    check(len(windows) == round(end / 1e-3) and held_ok and report["collected"] == 0 and dp_ok,
          f"run_report.py: {len(windows)} windows, hold-ups {[w['held_up'] for w in windows]}, collected "
          f"{report['collected']}, last window's mean dP {windows[-1]['pressure_drop_Pa'] if windows else '-'} Pa "
          f"(the straight run's rows: {sum(in_last) / max(len(in_last), 1):.6g} Pa, tolerance 1e-3)")

    # 9. Another solids loading.
    run3 = os.path.join(work, "run_loading")
    steps3 = 10
    subprocess.run([os.path.join(case, "Allrun"), "--coarse", "--loading", "1", "--end-time", repr(steps3 * DT),
                    "--write-interval", repr(steps3 * DT), "--run-dir", run3, "--timeout", "900"], check=True, env=env)
    with open(os.path.join(run3, "postProcessing/winnow/0/monitors.csv")) as f:
        rows3 = list(csv.DictReader(f))
    worst = max((abs(int(r["particles"]) - 0.5 * FEED * float(r["time_s"])) for r in rows3), default=math.inf)
    check(len(rows3) == steps3 and worst <= 2.0,
          f"--loading 1: {len(rows3)} rows for {steps3} steps, particle count vs {0.5 * FEED:.1f}/s x t, "
          f"largest |difference| {worst:.2f} (tolerance 2)")

    if failures:
        print(f"{len(failures)} check(s) failed", file=sys.stderr)
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""The large fluidized bed (cases/large_bed, issue 15) through winnowFoam on
2 MPI ranks with a connection per rank, shortened so that it cannot rot: the
paper's bed made 16 times narrower on each side by its own generator
(make_bed.py --tiles 2: 5,184 spheres on a 24 d floor, the same depth,
height, cells and properties), settled by `winnow dem` and fluidized for 20
CFD steps by adapters/openfoam/run-coupled, as its README runs it.
tests/test_large_bed.cpp runs the same bed through `winnow run`; the checks
are the same:

  1. The poured bed's solid fraction (from the monitors' bed height and
     solid volume at step 2) is that of a poured bed of frictional spheres,
     0.50-0.64 (random loose to random close, less the looser layers at the
     walls and the top).
  2. Its pressure drop at step 2 is Ergun's for that void fraction within
     5 % (the drag law below eps = 0.8 is Ergun's, Gidaspow; the void
     fraction varies over the 3-cell-deep bed and Ergun is convex in it, a
     bias of about 58 sigma^2 at eps = 0.45, 2.3 % for sigma = 0.02, with a
     margin for the bed height's definition: tests/test_large_bed.cpp;
     measured +1.6 % here, +1.0 % by the built-in solver).
  3. At 2.6 m/s, above the Wen-Yu minimum fluidization velocity (1.76 m/s),
     the drag exceeds the bed's weight and it starts to rise: the pressure
     drop at the last step is above the weight per floor area, the mean
     vertical particle velocity is upward.
  4. Solid volume: the void fraction's sum (1 - eps) V equals the spheres'
     volume, mass / density, to 1e-9 (the particle-shares mode conserves it),
     and no sphere is lost.
Exit status 0 when all hold; the figures are printed either way.
"""
import argparse
import csv
import math
import os
import shutil
import subprocess
import sys

D, RHO_P, RHO_G, MU, U = 0.004, 2700.0, 1.225, 1.789e-5, 2.6  # cases/large_bed (Table 1)
SPHERES, FLOOR = 5184, 0.096  # make_bed.py --tiles 2: 72 x 72 x 16 spheres, a 24 d floor
STEPS = 20


def ergun(eps, length):
    """Ergun's pressure drop over a packed bed (docs/verification-references.md), Pa."""
    return length * (150 * MU * U * (1 - eps) ** 2 / (eps ** 3 * D ** 2) + 1.75 * RHO_G * U ** 2 * (1 - eps) / (eps ** 3 * D))


def run(cmd, log):
    print("running:", " ".join(cmd), flush=True)
    with open(log, "w") as f:
        status = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT).returncode
    if status != 0:
        with open(log) as f:
            sys.stderr.write(f.read()[-4000:])
        raise SystemExit(f"{cmd[0]} exited with status {status} ({log})")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    build = os.environ.get("WINNOW_BUILD", os.path.join(args.root, "build"))
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    run([sys.executable, os.path.join(args.root, "cases/large_bed/make_bed.py"), "--tiles", "2",
         "--cfd-steps", str(STEPS), "--out", args.work], os.path.join(args.work, "make_bed.log"))
    run([os.path.join(build, "apps/winnow"), "dem", os.path.join(args.work, "settle.toml")],
        os.path.join(args.work, "settle.log"))
    run_dir = os.path.join(args.work, "run")
    run([os.path.join(args.root, "adapters/openfoam/run-coupled"), os.path.join(args.work, "openfoam"),
         os.path.join(args.work, "case.toml"), "--run-dir", run_dir, "--np", "2", "--mode", "direct",
         "--timeout", "900"], os.path.join(args.work, "run-coupled.log"))
    with open(os.path.join(run_dir, "postProcessing/winnow/0/monitors.csv")) as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]

    failures = []

    def check(ok, what):
        print(("ok    " if ok else "FAIL  ") + what, flush=True)
        if not ok:
            failures.append(what)

    check(len(rows) == STEPS, f"monitors: {len(rows)} rows for {STEPS} CFD steps")
    if len(rows) < 2:
        return 1
    area = FLOOR * FLOOR
    height, solid = rows[1]["bed_height_m"], rows[1]["solid_volume_m3"]
    fraction = solid / (area * height)
    check(0.50 < fraction < 0.64, f"1. solid fraction of the poured bed at step 2: {fraction:.4f} (0.50-0.64), "
                                  f"bed height {1000 * height:.2f} mm")
    dp, expected = rows[1]["pressure_drop_less_gas_head_Pa"], ergun(1 - fraction, height)
    check(abs(dp / expected - 1) <= 0.05, f"2. pressure drop at step 2 {dp:.1f} Pa, Ergun {expected:.1f} Pa for "
                                           f"eps = {1 - fraction:.4f}: ratio {dp / expected:.4f} (tolerance 0.05)")
    weight = SPHERES * RHO_P * math.pi / 6 * D ** 3 * 9.81 / area
    last = rows[-1]
    check(last["pressure_drop_less_gas_head_Pa"] > weight,
          f"3. pressure drop at step {STEPS} {last['pressure_drop_less_gas_head_Pa']:.1f} Pa > the bed's weight "
          f"{weight:.1f} Pa per floor area")
    check(last["mean_particle_velocity_z_m_s"] > 0,
          f"3. mean vertical particle velocity at step {STEPS}: {last['mean_particle_velocity_z_m_s']:.4g} m/s (> 0)")
    worst = max(abs(r["solid_volume_m3"] - r["particle_mass_kg"] / RHO_P) / (r["particle_mass_kg"] / RHO_P)
                for r in rows)
    check(worst <= 1e-9, f"4. solid volume in the cells vs the spheres', largest relative difference {worst:.3g} "
                         f"(tolerance 1e-9)")
    check(all(r["particles"] == SPHERES for r in rows), f"4. {SPHERES} spheres at every step")
    check(os.path.exists(os.path.join(run_dir, "dem/dem_timing.json")), "the DEM server wrote dem/dem_timing.json")
    if failures:
        print(f"{len(failures)} check(s) failed", file=sys.stderr)
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())

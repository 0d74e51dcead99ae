#!/usr/bin/env python3
"""winnowFoam's packed bed and minimum fluidization (issue 7), the bed of
tests/test_fluidization.cpp (1,280 beads of 1.2 mm, 1000 kg/m^3, in air,
periodic in x and y: no side walls carry any of its weight) on the OpenFOAM
mesh in tests/openfoam/fluidized_bed.

Below minimum fluidization the bed is a packed bed: from its pressure drops
at 0.10 and 0.20 m/s (mean over 0.25-0.35 s, after it has settled),
dP = a U + b U^2 (Ergun's form), the velocity where dP reaches the buoyant
weight per area W/A is the bed's minimum fluidization velocity. Checks:
  * dP(0.20) < W/A: the bed is still packed there;
  * U_mf within 10 % of Wen & Yu (1966), Re_mf = sqrt(33.7^2 + 0.0408 Ar) - 33.7
    (docs/verification-references.md): 0.338 m/s here. Why 10 %: the
    pressure drops are steady and the two-point fit is exact for Ergun's
    form, which is the drag law's (Gidaspow's Ergun branch), so what is
    measured is Ergun's U_mf at the bed's settled packing. Wen & Yu's
    constants are Ergun's at eps_mf ~ 0.41 and U_mf ~ eps^3/(1 - eps) moves
    9 % per 0.01 of eps: the built-in solver's test, whose two points share
    one packing (an inlet schedule), holds that to 5 %
    (tests/test_fluidization.cpp). Here the two points are two runs, each
    settling its own packing, and two pours move the fitted U_mf by up to
    5 % more (the built-in test measured that between two seeds); 5 + 5 %.
    (Measured: +3.2 %. The former 15 % let the drag be 15 % off.)
Exit status 0 when both hold; the figures are printed either way.
"""
import argparse
import csv
import math
import os
import re
import shutil
import subprocess
import sys

D, RHO_P, RHO_G, MU, G = 1.2e-3, 1000.0, 1.205, 1.8e-5, 9.81
BEADS, SIDE = 8 * 8 * 20, 0.012
UMF_TOLERANCE = 0.10  # against Wen & Yu; the reasoning is in the docstring


def weight_per_area():
    return BEADS * math.pi / 6 * D ** 3 * (RHO_P - RHO_G) * G / SIDE ** 2


def wen_yu():
    ar = RHO_G * (RHO_P - RHO_G) * G * D ** 3 / MU ** 2
    return (math.sqrt(33.7 ** 2 + 0.0408 * ar) - 33.7) * MU / (RHO_G * D)


def mean_pressure_drop(root, work, u, end, average_from):
    here = os.path.dirname(os.path.abspath(__file__))
    case = os.path.join(work, f"case_u{u:g}")
    shutil.rmtree(case, ignore_errors=True)
    shutil.copytree(os.path.join(here, "fluidized_bed"), case)
    path = os.path.join(case, "0", "U")
    with open(path) as f:
        text = f.read()
    text, n = re.subn(r"(inlet\s*\{\s*type fixedValue; value uniform \(0 0 )[^)]*\)", rf"\g<1>{u!r})", text)
    if n != 1:
        raise SystemExit(f"{path}: no inlet velocity to set")
    with open(path, "w") as f:
        f.write(text)
    run_dir = os.path.join(work, f"run_u{u:g}")
    cmd = [os.path.join(root, "adapters/openfoam/run-coupled"), case, os.path.join(case, "case.toml"),
           "--run-dir", run_dir, "--end-time", repr(end), "--write-interval", repr(end), "--timeout", "1200"]
    print("running:", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)
    with open(os.path.join(run_dir, "postProcessing/winnow/0/monitors.csv")) as f:
        drops = [float(r["pressure_drop_less_gas_head_Pa"]) for r in csv.DictReader(f)
                 if float(r["time_s"]) >= average_from - 1e-12]
    return sum(drops) / len(drops)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    u1, u2 = 0.10, 0.20
    dp1 = mean_pressure_drop(args.root, args.work, u1, 0.35, 0.25)
    dp2 = mean_pressure_drop(args.root, args.work, u2, 0.35, 0.25)
    b = (dp2 / u2 - dp1 / u1) / (u2 - u1)
    a = dp1 / u1 - b * u1
    w = weight_per_area()
    umf = (-a + math.sqrt(a * a + 4 * b * w)) / (2 * b) if b > 0 else w / a
    ref = wen_yu()
    print(f"packed bed: dP {dp1:.2f} Pa at {u1} m/s, {dp2:.2f} Pa at {u2} m/s; W/A {w:.2f} Pa")
    print(f"U_mf {umf:.4f} m/s, Wen-Yu {ref:.4f} m/s ({100 * (umf / ref - 1):+.1f} %; tolerance {100 * UMF_TOLERANCE:g} %)")
    ok = dp2 < w and abs(umf / ref - 1) <= UMF_TOLERANCE
    print("all checks passed" if ok else "FAIL", flush=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

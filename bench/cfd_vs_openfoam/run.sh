#!/usr/bin/env bash
# Side-by-side benchmark (issue 6): Winnow's built-in CFD solver (bench/cfd_timing) vs
# OpenFOAM v1912's pimpleFoam (Debian 12's `openfoam` package) on the same 3-d lid-driven
# cavity at Re = 100: same N^3 Cartesian mesh, same time step, same number of steps from rest,
# one momentum predictor per step in both (one pressure solve in Winnow, 2 PISO correctors in
# OpenFOAM, which diverges with 1), on P cores (Winnow: OpenMP x P; OpenFOAM: P MPI ranks,
# decomposePar method simple along z). See bench/README.md.
#
# usage: bench/cfd_vs_openfoam/run.sh [--cells N] [--steps S] [--warmup W] [--dt DT] [--np P]
#            [--pressure-tolerance T] [--momentum-tolerance T] [--foam-p-tolerance T]
#            [--foam-u-tolerance T] [--u-solver smoothSolver|PBiCGStab] [--foam-correctors C]
#            [--foam-p-reltol T] [--repeats R] [--busy K]
#            [--build DIR] [--timeout SECONDS] [--keep]
#   --cells N              cells along each axis (default 48: 110,592 cells)
#   --steps S              timed steps (default 50); W warm-up steps before them (default 5)
#   --dt DT                time step (default Courant 0.5 at the lid: 0.5 (0.1/N) / 1 m/s)
#   --np P                 cores: Winnow OMP_NUM_THREADS and OpenFOAM MPI ranks (default 2)
#   --pressure-tolerance   Winnow's relative pressure residual |b - A p'|/|b| (default 1e-8)
#   --momentum-tolerance   Winnow's relative momentum residual (default 1e-10)
#   --foam-p-tolerance     OpenFOAM GAMG tolerance on its normalised residual, relTol 0 (default 1e-10:
#                          leaves the same continuity error as Winnow's 1e-8, see bench/README.md)
#   --foam-u-tolerance     OpenFOAM U tolerance, relTol 0 (default 1e-10)
#   --u-solver             OpenFOAM U solver: smoothSolver (symGaussSeidel, default) or PBiCGStab (DILU)
#   --foam-correctors C    PISO pressure correctors per step (default 2: with 1, pimpleFoam diverges
#                          at 48^3 and Courant 0.5, see bench/README.md)
#   --foam-p-reltol T      relTol of the pressure solves before the last corrector (default 0.01;
#                          the last one, pFinal, always has relTol 0)
#   --repeats R            run both codes R times, alternating; figures are the medians (default 1)
#   --busy K               a deliberately loaded machine: K busy loops (`yes > /dev/null`) run beside
#                          both codes' runs, stopped before the result is read (default 0)
#   --build DIR            Winnow build directory holding bench/cfd_timing (default build)
#   --timeout SECONDS      bound on each OpenFOAM/Winnow command (default 3600)
#   --keep                 keep the scratch directory (its path is logged)
#
# Installs `openfoam` (and `openmpi-bin`) with apt-get if pimpleFoam (mpirun) is missing;
# touches nothing else outside its own mktemp directory. stdout: ONE JSON line; logs on stderr.
# Only the ratio is meaningful on a shared machine, not the absolute times.
set -euo pipefail

log() { printf '[cfd_vs_openfoam] %s\n' "$*" >&2; }
die() { log "error: $*"; exit 1; }

cells=48
steps=50
warmup=5
dt=
np=2
ptol=1e-8
mtol=1e-10
foam_ptol=1e-10
foam_utol=1e-10
usolver=smoothSolver
correctors=2
foam_p_reltol=0.01
repeats=1
busy=0
build=build
tmo=3600
keep=0

while [[ $# -gt 0 ]]; do
  case "$1" in
    --cells)              cells=${2:?--cells needs a value}; shift 2 ;;
    --steps)              steps=${2:?--steps needs a value}; shift 2 ;;
    --warmup)             warmup=${2:?--warmup needs a value}; shift 2 ;;
    --dt)                 dt=${2:?--dt needs a value}; shift 2 ;;
    --np)                 np=${2:?--np needs a value}; shift 2 ;;
    --pressure-tolerance) ptol=${2:?--pressure-tolerance needs a value}; shift 2 ;;
    --momentum-tolerance) mtol=${2:?--momentum-tolerance needs a value}; shift 2 ;;
    --foam-p-tolerance)   foam_ptol=${2:?--foam-p-tolerance needs a value}; shift 2 ;;
    --foam-u-tolerance)   foam_utol=${2:?--foam-u-tolerance needs a value}; shift 2 ;;
    --u-solver)           usolver=${2:?--u-solver needs a value}; shift 2 ;;
    --foam-correctors)    correctors=${2:?--foam-correctors needs a value}; shift 2 ;;
    --foam-p-reltol)      foam_p_reltol=${2:?--foam-p-reltol needs a value}; shift 2 ;;
    --repeats)            repeats=${2:?--repeats needs a value}; shift 2 ;;
    --busy)               busy=${2:?--busy needs a value}; shift 2 ;;
    --build)              build=${2:?--build needs a value}; shift 2 ;;
    --timeout)            tmo=${2:?--timeout needs a value}; shift 2 ;;
    --keep)               keep=1; shift ;;
    -h|--help)            awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0" >&2; exit 0 ;;
    *) die "unknown option: $1 (see --help)" ;;
  esac
done
for v in cells steps warmup np repeats tmo correctors busy; do
  [[ ${!v} =~ ^[0-9]+$ ]] || die "--$v must be a non-negative integer, got '${!v}'"
done
[[ $cells -ge 2 ]] || die "--cells must be >= 2"
[[ $warmup -ge 1 ]] || die "--warmup must be >= 1 (OpenFOAM's first step includes its start-up)"
[[ $steps -ge 2 ]] || die "--steps must be >= 2 (OpenFOAM's last step also writes the fields and is not timed)"
[[ $np -ge 1 && $repeats -ge 1 && $tmo -ge 1 && $correctors -ge 1 ]] || die "--np, --repeats, --timeout and --foam-correctors must be >= 1"
num='^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?$'
for v in ptol mtol foam_ptol foam_utol foam_p_reltol; do [[ ${!v} =~ $num ]] || die "tolerance '${!v}' is not a number"; done
[[ -z $dt || $dt =~ $num ]] || die "--dt '$dt' is not a number"
case "$usolver" in smoothSolver|PBiCGStab) ;; *) die "--u-solver must be smoothSolver or PBiCGStab" ;; esac
[[ -z $dt ]] && dt=$(python3 -c "print(repr(0.5 * (0.1 / $cells) / 1.0))")
total=$((warmup + steps))
end_time=$(python3 -c "print(repr($total * $dt))")

here=$(cd "$(dirname "$0")" && pwd)
root=$(git -C "$here" rev-parse --show-toplevel 2>/dev/null) || root=$(cd "$here/../.." && pwd)
commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
dirty=false
[[ -z $(git -C "$root" status --porcelain 2>/dev/null || true) ]] || dirty=true
if [[ $build != /* && ! -d $build && -d $root/$build ]]; then build="$root/$build"; fi
cfd_timing="$build/bench/cfd_timing"
[[ -x $cfd_timing ]] || die "$cfd_timing not found or not executable (build the cfd_timing target, or pass --build)"
cfd_timing=$(cd "$(dirname "$cfd_timing")" && pwd)/cfd_timing
command -v python3 >/dev/null 2>&1 || die "python3 is needed to parse the logs"
command -v timeout >/dev/null 2>&1 || die "coreutils' timeout is needed"

# ---- OpenFOAM (+ Open MPI) install, idempotent ----------------------------------------------
need=()
command -v pimpleFoam >/dev/null 2>&1 || need+=(openfoam)
command -v mpirun     >/dev/null 2>&1 || need+=(openmpi-bin)
if [[ ${#need[@]} -gt 0 ]]; then
  log "installing ${need[*]} with apt-get (a few minutes)"
  sudo=()
  [[ $(id -u) -eq 0 ]] || sudo=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  timeout 900 "${sudo[@]}" apt-get update -qq >&2 || die "apt-get update failed or timed out"
  timeout 1800 "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${need[@]}" >&2 \
    || die "apt-get install ${need[*]} failed or timed out"
fi
for c in pimpleFoam blockMesh decomposePar reconstructPar mpirun; do
  command -v "$c" >/dev/null 2>&1 || die "$c still not on PATH after installing openfoam/openmpi-bin"
done

# Debian's binaries need no etc/bashrc (which fails under set -eu), only $USER and a
# WM_PROJECT_DIR whose etc/ holds controlDict (adapters/openfoam/README.md).
export USER="${USER:-$(id -un)}"
if [[ -z ${WM_PROJECT_DIR:-} || ! -f ${WM_PROJECT_DIR:-/nonexistent}/etc/controlDict ]]; then
  export WM_PROJECT_DIR=/usr/share/openfoam
fi
[[ -f $WM_PROJECT_DIR/etc/controlDict ]] || die "no OpenFOAM etc/controlDict under $WM_PROJECT_DIR"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
foam_version=$(dpkg-query -W -f='${Version}' openfoam 2>/dev/null || echo unknown)

work=$(mktemp -d "${TMPDIR:-/tmp}/cfd_vs_openfoam.XXXXXX")
busy_pids=()
stop_busy() {
  local pid
  for pid in "${busy_pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  busy_pids=()
}
cleanup() {
  stop_busy
  [[ $keep -eq 1 ]] || rm -rf "$work"
}
trap cleanup EXIT
[[ $keep -eq 0 ]] || log "scratch directory (kept): $work"
load_before=$(cut -d' ' -f1-3 /proc/loadavg)

# ---- the OpenFOAM case ----------------------------------------------------------------------
case_dir="$work/cavity"
mkdir -p "$case_dir/0" "$case_dir/constant" "$case_dir/system"
hdr() { printf 'FoamFile { version 2.0; format ascii; class %s; object %s; }\n' "$1" "$2"; }
{ hdr dictionary blockMeshDict; cat <<EOF
convertToMeters 1;
vertices ((0 0 0) (0.1 0 0) (0.1 0.1 0) (0 0.1 0) (0 0 0.1) (0.1 0 0.1) (0.1 0.1 0.1) (0 0.1 0.1));
blocks (hex (0 1 2 3 4 5 6 7) ($cells $cells $cells) simpleGrading (1 1 1));
boundary
(
    movingWall { type wall; faces ((3 7 6 2)); }
    fixedWalls { type wall; faces ((0 4 7 3) (2 6 5 1) (1 5 4 0) (0 3 2 1) (4 5 6 7)); }
);
EOF
} > "$case_dir/system/blockMeshDict"
{ hdr volVectorField U; cat <<EOF
dimensions [0 1 -1 0 0 0 0];
internalField uniform (0 0 0);
boundaryField
{
    movingWall { type fixedValue; value uniform (1 0 0); }
    fixedWalls { type noSlip; }
}
EOF
} > "$case_dir/0/U"
{ hdr volScalarField p; cat <<EOF
dimensions [0 2 -2 0 0 0 0];
internalField uniform 0;
boundaryField
{
    movingWall { type zeroGradient; }
    fixedWalls { type zeroGradient; }
}
EOF
} > "$case_dir/0/p"
{ hdr dictionary transportProperties; echo 'transportModel Newtonian;'; echo 'nu 1e-3;'; } \
  > "$case_dir/constant/transportProperties"
{ hdr dictionary turbulenceProperties; echo 'simulationType laminar;'; } \
  > "$case_dir/constant/turbulenceProperties"
{ hdr dictionary controlDict; cat <<EOF
application pimpleFoam;
startFrom startTime;
startTime 0;
stopAt endTime;
endTime $end_time;
deltaT $dt;
adjustTimeStep no;
writeControl timeStep;
writeInterval $total;
purgeWrite 0;
writeFormat ascii;
writePrecision 12;
writeCompression off;
timeFormat general;
timePrecision 12;
runTimeModifiable false;
EOF
} > "$case_dir/system/controlDict"
{ hdr dictionary fvSchemes; cat <<EOF
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes
{
    default none;
    div(phi,U) Gauss vanLeerV;
    div((nuEff*dev2(T(grad(U))))) Gauss linear;
}
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
EOF
} > "$case_dir/system/fvSchemes"
if [[ $usolver == smoothSolver ]]; then
  usolve="solver smoothSolver; smoother symGaussSeidel; nSweeps 1;"
else
  usolve="solver PBiCGStab; preconditioner DILU;"
fi
{ hdr dictionary fvSolution; cat <<EOF
solvers
{
    p
    {
        solver GAMG; smoother GaussSeidel; nPreSweeps 0; nPostSweeps 2;
        agglomerator faceAreaPair; nCellsInCoarsestLevel 10; mergeLevels 1; cacheAgglomeration true;
        tolerance $foam_ptol; relTol $foam_p_reltol; maxIter 1000;
    }
    pFinal { \$p; relTol 0; }
    "(U|UFinal)" { $usolve tolerance $foam_utol; relTol 0; maxIter 1000; }
}
PIMPLE
{
    momentumPredictor yes;
    nOuterCorrectors 1;
    nCorrectors $correctors;
    nNonOrthogonalCorrectors 0;
    pRefCell 0;
    pRefValue 0;
}
EOF
} > "$case_dir/system/fvSolution"
{ hdr dictionary decomposeParDict; cat <<EOF
numberOfSubdomains $np;
method simple;
coeffs { n (1 1 $np); delta 0.001; }
EOF
} > "$case_dir/system/decomposeParDict"

foam() {  # foam NAME CMD...: run an OpenFOAM utility in the case, bounded, log to NAME.log
  local name=$1; shift
  (cd "$case_dir" && timeout --kill-after=20 "$tmo" "$@" >"$name.log" 2>&1) \
    || { tail -n 30 "$case_dir/$name.log" >&2; die "$name failed or timed out after $tmo s (log above)"; }
}
log "OpenFOAM $foam_version: blockMesh ${cells}^3"
foam blockMesh blockMesh
[[ $np -gt 1 ]] && { log "decomposePar: $np subdomains (simple, along z)"; foam decomposePar decomposePar -force; }

# pimpleFoam's stdout with a wall-clock stamp on each line (time.monotonic()), so the timed steps
# are measured in wall time as Winnow's are; ExecutionTime (rank 0's CPU time) is parsed too.
stamp() {
  python3 -u -c '
import sys, time
out = open(sys.argv[1], "w")
for line in iter(sys.stdin.readline, ""):
    out.write("%.6f %s" % (time.monotonic(), line)); out.flush()
' "$1"
}
run_foam() {  # run_foam I: one pimpleFoam run, log pimple.I.log
  local i=$1 rc=0
  if [[ $np -gt 1 ]]; then
    (cd "$case_dir" && OMP_NUM_THREADS=1 timeout --kill-after=20 "$tmo" \
       mpirun --allow-run-as-root --oversubscribe --bind-to none -np "$np" pimpleFoam -parallel 2>&1 \
       | stamp "pimple.$i.log") || rc=$?
  else
    (cd "$case_dir" && OMP_NUM_THREADS=1 timeout --kill-after=20 "$tmo" pimpleFoam 2>&1 \
       | stamp "pimple.$i.log") || rc=$?
  fi
  [[ $rc -eq 0 ]] || { cut -d' ' -f2- "$case_dir/pimple.$i.log" | tail -n 30 >&2; die "pimpleFoam failed (rc $rc) or timed out after $tmo s (log above)"; }
  grep -q '^[0-9.]* End' "$case_dir/pimple.$i.log" || die "pimpleFoam did not reach End (see $case_dir/pimple.$i.log, --keep)"
}
run_winnow() {  # run_winnow I: one cfd_timing run, JSON in winnow.I.json
  local i=$1
  OMP_NUM_THREADS=$np timeout --kill-after=20 "$tmo" "$cfd_timing" --cells "$cells" --steps "$steps" \
      --warmup "$warmup" --dt "$dt" --pressure-tolerance "$ptol" --momentum-tolerance "$mtol" \
      --centreline "$work/winnow_centreline.csv" >"$work/winnow.$i.out" 2>"$work/winnow.$i.err" \
    || { cat "$work/winnow.$i.err" >&2; die "cfd_timing failed or timed out"; }
  grep -E '^\{' "$work/winnow.$i.out" | tail -n 1 >"$work/winnow.$i.json"
  [[ -s $work/winnow.$i.json ]] || die "cfd_timing printed no JSON line: $(cat "$work/winnow.$i.out")"
}

if [[ $busy -gt 0 ]]; then
  log "a loaded machine: $busy busy loop(s) (yes > /dev/null) beside both codes"
  for ((b = 0; b < busy; ++b)); do
    yes >/dev/null &
    busy_pids+=($!)
  done
fi
for ((i = 1; i <= repeats; ++i)); do
  log "run $i/$repeats: Winnow cfd_timing, OMP_NUM_THREADS=$np, ${cells}^3, $warmup + $steps steps, dt $dt"
  run_winnow "$i"
  log "  Winnow: $(cat "$work/winnow.$i.json")"
  log "run $i/$repeats: pimpleFoam on $np rank(s), endTime $end_time ($total steps)"
  run_foam "$i"
done
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
stop_busy

if [[ $np -gt 1 ]]; then
  log "reconstructPar -latestTime"
  foam reconstructPar reconstructPar -latestTime
fi

# ---- result -------------------------------------------------------------------------------
python3 - "$work" "$case_dir" "$repeats" "$cells" "$steps" "$warmup" "$dt" "$np" "$ptol" "$mtol" \
  "$foam_ptol" "$foam_utol" "$usolver" "$commit" "$dirty" "$foam_version" "$load_before" "$load_after" \
  "$correctors" "$foam_p_reltol" "$busy" <<'EOF'
import json, os, re, statistics, sys, datetime
(work, case, repeats, n, steps, warmup, dt, np_, ptol, mtol, foam_ptol, foam_utol, usolver, commit, dirty,
 foam_version, load_before, load_after, correctors, foam_p_reltol, busy) = sys.argv[1:]
repeats, n, steps, warmup, np_ = int(repeats), int(n), int(steps), int(warmup), int(np_)
dt = float(dt)
cells = n ** 3
total = warmup + steps

def fail(msg):
    print("[cfd_vs_openfoam] error: " + msg, file=sys.stderr); sys.exit(1)

# Winnow
wj = [json.load(open(os.path.join(work, "winnow.%d.json" % i))) for i in range(1, repeats + 1)]
w_ns = statistics.median(w["ns_per_cell_step"] for w in wj)

# OpenFOAM: per step (a "Time = t" line starts it, "ExecutionTime = ..." ends it) the wall stamp at
# its end, rank 0's CPU time, GAMG iterations for p, iterations for Ux+Uy+Uz, continuity "sum local".
def parse(path):
    st = []
    cur = None
    for line in open(path, errors="replace"):
        stamp, _, text = line.partition(" ")
        text = text.strip()
        if text.startswith("Time = "):
            cur = {"p": 0, "p_solves": 0, "u": 0, "cont": None, "p_final": None}
        elif cur is None:
            continue
        elif "Solving for p" in text:
            m = re.search(r"Final residual = ([0-9.eE+-]+), No Iterations (\d+)", text)
            cur["p"] += int(m.group(2)); cur["p_final"] = float(m.group(1)); cur["p_solves"] += 1
        elif re.search(r"Solving for U[xyz]", text):
            cur["u"] += int(re.search(r"No Iterations (\d+)", text).group(1))
        elif text.startswith("time step continuity errors"):
            cur["cont"] = float(re.search(r"sum local = ([0-9.eE+-]+)", text).group(1))
        elif text.startswith("ExecutionTime"):
            cur["wall"] = float(stamp)
            cur["cpu"] = float(re.search(r"ExecutionTime = ([0-9.eE+-]+)", text).group(1))
            st.append(cur); cur = None
    return st

runs = []
for i in range(1, repeats + 1):
    st = parse(os.path.join(case, "pimple.%d.log" % i))
    if len(st) != total:
        fail("pimpleFoam log %d has %d complete steps, expected %d" % (i, len(st), total))
    # Timed: from the end of the last warm-up step to the end of the step before the last (the last
    # one also writes the fields): steps - 1 steps.
    a, b = st[warmup - 1] if warmup > 0 else None, st[total - 2]
    t0w = a["wall"] if a else None
    if a is None:
        fail("--warmup 0 is not supported for OpenFOAM (its first step includes start-up)")
    timed = st[warmup:total - 1]
    runs.append({
        "seconds": b["wall"] - a["wall"],
        "cpu_seconds": b["cpu"] - a["cpu"],
        "p_it": sum(s["p"] for s in timed) / len(timed),
        "p_it_max": max(s["p"] for s in timed),
        "p_solves": sum(s["p_solves"] for s in timed) / len(timed),
        "u_it": sum(s["u"] for s in timed) / len(timed),
        "cont": st[-1]["cont"],
        "p_final": max(s["p_final"] for s in timed),
    })
f_steps = steps - 1
f_sec = statistics.median(r["seconds"] for r in runs)
f_ns = 1e9 * f_sec / f_steps / cells

# Centreline: OpenFOAM's reconstructed (or serial) final U, cells in blockMesh order i + n (j + n k),
# the same order as Winnow's; the same mean over the cells nearest each line.
times = [d for d in os.listdir(case) if re.fullmatch(r"[0-9.eE+-]+", d) and float(d) > 0]
if not times:
    fail("no final time directory in the OpenFOAM case")
last = max(times, key=float)
if abs(float(last) - total * dt) > 0.5 * dt:
    fail("OpenFOAM's last time %s is not the end time %g" % (last, total * dt))
text = open(os.path.join(case, last, "U")).read()
m = re.search(r"internalField\s+nonuniform\s+List<vector>\s*(\d+)\s*\(", text)
if not m or int(m.group(1)) != cells:
    fail("cannot read %d cell values from %s/U" % (cells, last))
vals = re.findall(r"\(([-0-9.eE+]+) ([-0-9.eE+]+) ([-0-9.eE+]+)\)", text[m.end():])[:cells]
U = [(float(x), float(y), float(z)) for x, y, z in vals]
cx = [n // 2] if n % 2 else [n // 2 - 1, n // 2]
idx = lambda i, j, k: i + n * (j + n * k)
foam_ux = [sum(U[idx(i, j, k)][0] for i in cx for k in cx) / len(cx) ** 2 for j in range(n)]
foam_uy = [sum(U[idx(i, j, k)][1] for j in cx for k in cx) / len(cx) ** 2 for i in range(n)]
win_ux, win_uy = [], []
for line in open(os.path.join(work, "winnow_centreline.csv")):
    if line.startswith("#"):
        continue
    kind, _, v = line.strip().split(",")
    (win_ux if kind == "ux_y" else win_uy).append(float(v))
du = max(abs(a - b) for a, b in zip(win_ux, foam_ux))
dv = max(abs(a - b) for a, b in zip(win_uy, foam_uy))
scale = max(max(abs(x) for x in foam_ux), max(abs(x) for x in foam_uy))
w = wj[-1]
out = {
    "case": "cavity3d_re100",
    "mesh": [n, n, n],
    "cells": cells,
    "dt": dt,
    "courant_lid": dt * 1.0 / (0.1 / n),
    "warmup_steps": warmup,
    "steps": steps,
    "end_time": total * dt,
    "cores": np_,
    "winnow_ns_per_cell_step": round(w_ns, 1),
    "openfoam_ns_per_cell_step": round(f_ns, 1),
    "ratio": round(f_ns / w_ns, 3),
    "winnow_seconds": [w["seconds"] for w in wj],
    "winnow_timed_steps": steps,
    "openfoam_seconds": [round(r["seconds"], 4) for r in runs],
    "openfoam_cpu_seconds_rank0": [round(r["cpu_seconds"], 2) for r in runs],
    "openfoam_timed_steps": f_steps,
    "winnow_pressure_iterations_per_step": w["pressure_iterations_per_step"],
    "openfoam_pressure_iterations_per_step": round(runs[-1]["p_it"], 2),
    "winnow_pressure_solves_per_step": 1,
    "openfoam_pressure_solves_per_step": runs[-1]["p_solves"],
    "winnow_momentum_iterations_per_step": w["momentum_iterations_per_step"],
    "openfoam_momentum_iterations_per_step": round(runs[-1]["u_it"], 2),
    "winnow_continuity_sum_local": w["continuity_sum_local"],
    "openfoam_continuity_sum_local": runs[-1]["cont"],
    "winnow_settings": {"pressure": w["pressure_solver"], "pressure_tolerance": float(ptol),
                        "momentum": "jacobi-bicgstab", "momentum_tolerance": float(mtol),
                        "convection": "upwind + deferred correction to van Leer", "threads": w["threads"]},
    "openfoam_settings": {"solver": "pimpleFoam", "version": foam_version, "ranks": np_,
                          "decomposition": "simple (1 1 %d)" % np_,
                          "nOuterCorrectors": 1, "nCorrectors": int(correctors), "momentumPredictor": True,
                          "p": "GAMG GaussSeidel", "p_tolerance": float(foam_ptol), "p_relTol_before_last_corrector": float(foam_p_reltol), "pFinal_relTol": 0,
                          "U": usolver + (" symGaussSeidel" if usolver == "smoothSolver" else " DILU"),
                          "U_tolerance": float(foam_utol), "U_relTol": 0, "div(phi,U)": "Gauss vanLeerV",
                          "ddt": "Euler", "max_p_final_residual": runs[-1]["p_final"]},
    "same_results": {"max_abs_du_vertical_centreline": round(du, 6),
                     "max_abs_dv_horizontal_centreline": round(dv, 6),
                     "max_abs_centreline_velocity": round(scale, 6),
                     "rms_du_vertical_centreline": round((sum((a - b) ** 2 for a, b in zip(win_ux, foam_ux)) / n) ** 0.5, 6),
                     "rms_dv_horizontal_centreline": round((sum((a - b) ** 2 for a, b in zip(win_uy, foam_uy)) / n) ** 0.5, 6),
                     "winnow_ux_min": round(min(win_ux), 6), "openfoam_ux_min": round(min(foam_ux), 6),
                     "winnow_uy_min": round(min(win_uy), 6), "openfoam_uy_min": round(min(foam_uy), 6),
                     "winnow_uy_max": round(max(win_uy), 6), "openfoam_uy_max": round(max(foam_uy), 6)},
    "load_before": load_before, "load_after": load_after, "busy_loops": int(busy),
    "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
    "commit": commit,
    "commit_dirty": json.loads(dirty),
}
print(json.dumps(out))
EOF

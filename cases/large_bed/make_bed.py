#!/usr/bin/env python3
"""Writes the case files of the reference paper's large fluidized bed
(He et al. 2020, section 3.2, Table 1), or of the same bed made wider or
narrower for a scale study (bench/scale) or a short test:

  settle.toml  `winnow dem`: a jittered lattice falls into the box and
               settles; its checkpoint (settled/checkpoint.wnc) is the
               coupled run's initial state
  case.toml    `winnow run`: the settled bed fluidized by air at 2.6 m/s
  openfoam/    the same gas side for winnowFoam (OpenFOAM v1912, run by
               adapters/openfoam/run-coupled with case.toml as the DEM side):
               blockMesh's grid of the same cells, the same inlet, outlet,
               walls, gas and time step, decomposed for 2 MPI ranks

The paper's bed: 384 d x 384 d x 192 d with d = 4 mm, 1,327,104 spheres, a
128 x 128 x 64 grid of cells of 3 d. A narrower or wider bed keeps the
depth (16 lattice layers, which settle to about 8 d), the height, the cell
size and every property, and scales the floor: a square of 12 m d on a
side holds 1296 m^2 spheres on (4 m)^2 x 64 cells (m = 32: the paper's).

Usage: make_bed.py [--spheres N | --tiles M] [--out DIR] [--cfd-steps K] [--checkpoint FILE]
"""
import argparse
import math
import os
import sys

D = 0.004  # m, sphere diameter (Table 1)
LAYERS = 16  # lattice layers: 288 x 288 x 16 = 1,327,104 at the paper's width
HEIGHT = 192  # box height in d
PAPER_TILES = 32
DT = 6e-5  # s, the DEM and the CFD step (Table 1)

MATERIALS = """[[material]]
name = "spheres"
young_modulus = 1.0e7     # Pa
poisson_ratio = 0.3
density = 2700.0          # kg/m^3
restitution = {e}
friction = 0.3
rolling_friction = 0.01

[[material]]
name = "walls"
young_modulus = 1.0e7
poisson_ratio = 0.3
density = 2700.0          # unused for walls
restitution = {e}
friction = 0.3
rolling_friction = 0.01

[contact]
rolling_resistance = "constant_torque"

[[wall]]
type = "box"
material = "walls"
min = [0.0, 0.0, 0.0]
max = [{w:.6g}, {w:.6g}, {h:.6g}]
"""

SETTLE = """# The initial state of the large fluidized bed (He et al. 2020, section 3.2):
# {n:,} spheres of 4 mm on a jittered {rows} x {rows} x {layers} lattice fall into a
# {wmm:.0f} x {wmm:.0f} x {hmm:.0f} mm box and settle. Made by make_bed.py; run with
#   winnow dem settle.toml
# (README.md says how long it takes). Restitution is 0.3 here, not the
# paper's 0.9, so that the pour comes to rest sooner: only the packing is
# kept (case.toml takes the positions, with its own materials).

[simulation]
end_time = 0.25           # s: the lattice lands by about 0.1 s, then settles
time_step = {dt:g}           # s (Table 1)

{materials}
[[lattice]]
material = "spheres"
diameter = {d:g}
count = [{rows}, {rows}, {layers}]
spacing = {s:.9g}     # 4/3 d: {rows} spheres span the floor
origin = [{o:.9g}, {o:.9g}, {o:.9g}]
jitter = 0.0004
seed = 3

[output]
directory = "settled"     # checkpoint.wnc at the end: case.toml starts from it
interval = 0              # frames: the first and the last
progress_interval = 10
"""

CASE = """# The large fluidized bed of He et al. (2020), section 3.2 and Table 1:
# {n:,} spheres of 4 mm (2700 kg/m^3, E 1e7 Pa, nu 0.3, e 0.9, mu 0.3,
# mu_r 0.01) settled in a {wmm:.0f} x {wmm:.0f} x {hmm:.0f} mm box, air (1.225 kg/m^3,
# 1.789e-5 Pa s) entering at 2.6 m/s through the bottom, a pressure outlet
# at the top, no-slip walls, a {cx} x {cx} x {cz} grid (cells of 3 d), dt = 6e-5 s
# for the DEM and the CFD. Made by make_bed.py; first settle the bed
# (winnow dem settle.toml), then run with
#   winnow run case.toml
# README.md says what to expect and how long it takes.

[simulation]
end_time = {end:.9g}          # s: {steps} CFD steps (the paper averages its timings over 1000)
time_step = {dt:g}           # s: one DEM step per CFD step

{materials}
[[particles]]
checkpoint = "{checkpoint}"   # written by `winnow dem settle.toml`
keep_velocities = false

[coupling]
drag_law = "gidaspow"
cell_mode = "particle_shares"
drag_void_fraction = "cell"

[cfd]
min = [0.0, 0.0, 0.0]
max = [{w:.6g}, {w:.6g}, {h:.6g}]
cells = [{cx}, {cx}, {cz}]     # cells of 3 d = 12 mm
time_step = {dt:g}           # s
density = 1.225           # air, kg/m^3
viscosity = 1.789e-5      # Pa s

[cfd.boundary.zmin]
type = "velocity_inlet"
velocity = [0.0, 0.0, 2.6]  # m/s, superficial

[cfd.boundary.zmax]
type = "pressure_outlet"
pressure = 0.0

[output]
directory = "results"
interval = {frames:.9g}          # s between frames (fluid and particles)
progress_interval = 10
"""


def foam_header(what, cls, obj):
    return f"""/*--------------------------------*- C++ -*----------------------------------*\\
  Winnow: {what} (the large bed, made by ../make_bed.py)
\\*---------------------------------------------------------------------------*/
FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    object      {obj};
}}
"""


# The OpenFOAM side, file by file: (path, what, class, body). The schemes,
# solvers and boundary conditions are cases/bubbling_bed_openfoam's.
FOAM = [
    ("system/controlDict", "run control", "dictionary", """application     winnowFoam;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         {end:.9g};    // {steps} CFD steps, as case.toml
deltaT          {dt:g};        // Table 1: one DEM step per CFD step
writeControl    adjustableRunTime;
writeInterval   {frames:.9g};
purgeWrite      0;
writeFormat     binary;      // {cells:,} cells: ASCII fields would be large and slow
writePrecision  12;
writeCompression off;
timeFormat      general;
timePrecision   8;
runTimeModifiable false;
"""),
    ("system/blockMeshDict", "the box and its cells", "dictionary", """// {wmm:.0f} x {wmm:.0f} x {hmm:.0f} mm, as case.toml [cfd]: cells of 3 d = 12 mm.
convertToMeters 0.001;

vertices
(
    (0 0 0) ({wmm:.0f} 0 0) ({wmm:.0f} {wmm:.0f} 0) (0 {wmm:.0f} 0)
    (0 0 {hmm:.0f}) ({wmm:.0f} 0 {hmm:.0f}) ({wmm:.0f} {wmm:.0f} {hmm:.0f}) (0 {wmm:.0f} {hmm:.0f})
);

blocks
(
    hex (0 1 2 3 4 5 6 7) ({cx} {cx} {cz}) simpleGrading (1 1 1)
);

boundary
(
    inlet  {{ type patch; faces ((0 3 2 1)); }}
    outlet {{ type patch; faces ((4 5 6 7)); }}
    walls
    {{
        type wall;
        faces ((0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2));
    }}
);
"""),
    ("system/decomposeParDict", "2 ranks", "dictionary", """numberOfSubdomains 2;
method          simple;   // Debian's scotch decomposition is a stub
coeffs          {{ n (2 1 1); }}
"""),
    ("system/fvSchemes", "discretisation", "dictionary", """ddtSchemes      {{ default Euler; }}
gradSchemes     {{ default Gauss linear; }}
divSchemes
{{
    default         none;
    div(alphaPhi,U) Gauss limitedLinearV 1;
    div(((voidfraction*nuEff)*dev2(T(grad(U))))) Gauss linear;
}}
laplacianSchemes {{ default Gauss linear corrected; }}
interpolationSchemes {{ default linear; }}
snGradSchemes   {{ default corrected; }}
"""),
    ("system/fvSolution", "solvers", "dictionary", """solvers
{{
    p
    {{
        solver          GAMG;
        smoother        DIC;
        tolerance       1e-10;
        relTol          0.01;
    }}
    pFinal
    {{
        $p;
        relTol          0;
    }}
    "(U|UFinal)"
    {{
        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       1e-10;
        relTol          0;
    }}
}}

PIMPLE
{{
    momentumPredictor   yes;
    nOuterCorrectors    1;
    nCorrectors         2;
    nNonOrthogonalCorrectors 0;
}}
"""),
    ("constant/g", "gravity", "uniformDimensionedVectorField", """dimensions      [0 1 -2 0 0 0 0];
value           (0 0 -9.81);
"""),
    ("constant/transportProperties", "the gas", "dictionary", """transportModel  Newtonian;
rho             1.225;      // kg/m^3, air (Table 1), as case.toml [cfd] density
nu              {nu:.6g}; // m^2/s: 1.789e-5 Pa s / 1.225 kg/m^3
"""),
    ("constant/turbulenceProperties", "laminar gas", "dictionary", """simulationType  laminar;
"""),
    ("constant/winnowProperties", "the link to the DEM server (adapters/openfoam/README.md)", "dictionary",
     """// run-coupled starts `winnow dem serve ../case.toml` and sets addressFile
// and parallelMode (its --mode: direct, one connection per rank, for this bed).
addressFile     "server.address";
parallelMode    direct;
timeout         1200;        // s, any single wait on the server (a step of the full bed takes seconds)

monitors
{{
    pressurePatches (inlet outlet);  // bed pressure drop between these two
}}
"""),
    ("0/U", "interstitial gas velocity", "volVectorField", """dimensions      [0 1 -1 0 0 0 0];
internalField   uniform (0 0 0);
boundaryField
{{
    inlet  {{ type fixedValue; value uniform (0 0 2.6); }}  // superficial: eps = 1 there
    outlet {{ type pressureInletOutletVelocity; value uniform (0 0 0); }}
    walls  {{ type noSlip; }}
}}
"""),
    ("0/p", "kinematic pressure", "volScalarField", """dimensions      [0 2 -2 0 0 0 0];
internalField   uniform 0;
boundaryField
{{
    inlet  {{ type fixedFluxPressure; value uniform 0; }}
    outlet {{ type fixedValue; value uniform 0; }}
    walls  {{ type fixedFluxPressure; value uniform 0; }}
}}
"""),
    ("0/voidfraction", "gas volume fraction", "volScalarField", """dimensions      [0 0 0 0 0 0 0];
internalField   uniform 1;
boundaryField
{{
    inlet  {{ type fixedValue; value uniform 1; }}  // gas enters below the bed
    outlet {{ type zeroGradient; }}
    walls  {{ type zeroGradient; }}
}}
"""),
]


def write_openfoam(out, values):
    for path, what, cls, body in FOAM:
        target = os.path.join(out, "openfoam", path)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        with open(target, "w") as f:
            f.write(foam_header(what, cls, os.path.basename(path)) + body.format(**values))


def bed(tiles):
    rows = 9 * tiles  # spheres per side: 0.75 x the width in d
    width = 12 * tiles  # in d
    return rows, width, rows * rows * LAYERS


def tiles_for(spheres):
    return max(1, round(math.sqrt(spheres / (81.0 * LAYERS))))


def write(out, tiles, cfd_steps, checkpoint="settled/checkpoint.wnc"):
    rows, width, n = bed(tiles)
    w, h = width * D, HEIGHT * D
    s = 4.0 * D / 3.0
    common = dict(n=n, rows=rows, layers=LAYERS, w=w, h=h, wmm=1000 * w, hmm=1000 * h, dt=DT, d=D)
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "settle.toml"), "w") as f:
        f.write(SETTLE.format(materials=MATERIALS.format(e=0.3, w=w, h=h), s=s, o=s / 2.0, **common))
    end = cfd_steps * DT
    with open(os.path.join(out, "case.toml"), "w") as f:
        f.write(CASE.format(materials=MATERIALS.format(e=0.9, w=w, h=h), cx=width // 3, cz=HEIGHT // 3, end=end,
                            steps=cfd_steps, frames=end / 3.0, checkpoint=checkpoint, **common))
    cx, cz = width // 3, HEIGHT // 3
    write_openfoam(out, dict(common, end=end, steps=cfd_steps, frames=end / 3.0, cx=cx, cz=cz, cells=cx * cx * cz,
                             nu=1.789e-5 / 1.225))
    return n


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    g = p.add_mutually_exclusive_group()
    g.add_argument("--spheres", type=int, help="about this many spheres (the nearest bed of the family)")
    g.add_argument("--tiles", type=int, help=f"floor of 12 x TILES diameters on a side ({PAPER_TILES}: the paper's)")
    p.add_argument("--out", default=os.path.dirname(os.path.abspath(__file__)), help="folder to write (default: here)")
    p.add_argument("--cfd-steps", type=int, default=1000, help="CFD steps of case.toml (default 1000, as the paper)")
    p.add_argument("--checkpoint", default="settled/checkpoint.wnc",
                   help="the settled bed case.toml starts from, relative to it (default: what settle.toml writes)")
    a = p.parse_args(argv[1:])
    tiles = a.tiles if a.tiles else tiles_for(a.spheres) if a.spheres else PAPER_TILES
    if tiles < 1 or a.cfd_steps < 1:
        p.error("--tiles, --spheres and --cfd-steps must be positive")
    n = write(a.out, tiles, a.cfd_steps, a.checkpoint)
    rows, width, _ = bed(tiles)
    print(f"make_bed: {n:,} spheres ({rows} x {rows} x {LAYERS}), floor {width} d = {width * D * 1000:.0f} mm, "
          f"{width // 3} x {width // 3} x {HEIGHT // 3} cells, {a.cfd_steps} CFD steps -> {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

#!/usr/bin/env python3
"""Writes hopper.stl: a flat-bottomed bin's worth of conical hopper as one
triangle mesh, in millimetres (the case scales it by 0.001).

A vertical cylinder of diameter D from z = H_cone to z = H_cone + H_cyl on
top of a cone narrowing to an orifice of diameter D_o at z = 0; the cone's
half-angle from the vertical follows from the heights. N segments around.
Run: python3 make_hopper.py [N]  (the committed hopper.stl uses N = 48).
Other hoppers of the same 30-degree cone and bin (scripts/validation's
Beverloo sweep): --orifice MM, --cylinder MM (the bin's height), --out PATH.
"""
import argparse
import math

D, HALF_ANGLE = 60.0, 30.0  # mm, degrees from the vertical
ap = argparse.ArgumentParser()
ap.add_argument("segments", nargs="?", type=int, default=48)
ap.add_argument("--orifice", type=float, default=24.0, help="orifice diameter, mm")
ap.add_argument("--cylinder", type=float, default=70.0, help="height of the bin above the cone, mm")
ap.add_argument("--out", default="hopper.stl")
a = ap.parse_args()
N, D_O, H_CYL = a.segments, a.orifice, a.cylinder
# Rounded to 0.01 mm, as the committed hopper.stl's 31.18 mm cone was.
H_CONE = round((D - D_O) / 2.0 / math.tan(math.radians(HALF_ANGLE)), 2)


def ring(radius, z):
    return [(radius * math.cos(2 * math.pi * k / N), radius * math.sin(2 * math.pi * k / N), z) for k in range(N)]


def band(lower, upper):
    """Two triangles per segment between two rings."""
    tris = []
    for k in range(N):
        a, b = lower[k], lower[(k + 1) % N]
        c, d = upper[(k + 1) % N], upper[k]
        tris += [(a, b, c), (a, c, d)]
    return tris


orifice, shoulder, rim = ring(D_O / 2, 0.0), ring(D / 2, H_CONE), ring(D / 2, H_CONE + H_CYL)
triangles = band(orifice, shoulder) + band(shoulder, rim)
with open(a.out, "w") as out:
    out.write("solid hopper\n")
    for tri in triangles:
        out.write("  facet normal 0 0 0\n    outer loop\n")
        for x, y, z in tri:
            out.write(f"      vertex {x:.6f} {y:.6f} {z:.6f}\n")
        out.write("    endloop\n  endfacet\n")
    out.write("endsolid hopper\n")
print(f"{a.out}: {len(triangles)} triangles")

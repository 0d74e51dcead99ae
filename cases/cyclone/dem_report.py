#!/usr/bin/env python3
"""Particle count, hold-up and separation efficiency of a cyclone DEM run.

    python3 dem_report.py OUTPUT_DIR [--mass-rate 0.06] [--diameter 1e-3] [--density 2500] [--png FILE]

Reads OUTPUT_DIR/particles.pvd (the particles_*.vtp frames Winnow writes:
raw appended binary) and OUTPUT_DIR/outlets.csv (per-outlet counts and
masses). For each frame: the number of spheres in the cyclone, against the
number fed (mass_rate x t / sphere mass), where they are (duct, cylinder,
cone) and how fast they move; at the end: what the outlets took and the
separation efficiency dust / (dust + escaped). Standard library only, but
--png FILE (a side and a top view of the last frame's spheres) needs
matplotlib (Debian: python3-matplotlib).
"""
import argparse
import csv
import math
import os
import re
import struct

TYPES = {"Int64": ("q", 8), "Int32": ("i", 4), "Float64": ("d", 8), "Float32": ("f", 4), "UInt64": ("Q", 8)}


def read_vtp(path):
    data = open(path, "rb").read()
    head_end = data.index(b"<AppendedData")
    head = data[:head_end].decode()
    start = data.index(b"_", head_end) + 1
    n = int(re.search(r'NumberOfPoints="(\d+)"', head).group(1))
    arrays = {}
    for m in re.finditer(r'<DataArray type="(\w+)" Name="(\w+)" NumberOfComponents="(\d+)" format="appended" offset="(\d+)"', head):
        typ, name, nc, off = m.group(1), m.group(2), int(m.group(3)), int(m.group(4))
        code, size = TYPES[typ]
        pos = start + off
        nbytes = struct.unpack_from("<Q", data, pos)[0]
        vals = struct.unpack_from(f"<{nbytes // size}{code}", data, pos + 8)
        arrays[name] = [vals[i * nc:(i + 1) * nc] for i in range(len(vals) // nc)] if nc > 1 else list(vals)
    return n, arrays


def frames(out):
    text = open(os.path.join(out, "particles.pvd")).read()
    return [(float(t), os.path.join(out, f)) for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', text)]


def plot_frame(frame, png, D):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t, path = frame
    n, arr = read_vtp(path)
    pos = arr.get("position", [])
    fig, ax = plt.subplots(1, 2, figsize=(10, 7))
    ax[0].scatter([p[0] for p in pos], [p[2] for p in pos], s=0.3, c="k")
    ax[0].set(aspect="equal", xlabel="x (m)", ylabel="z (m)", title=f"side view, t = {t:.3f} s, {n} spheres")
    top = [p for p in pos if p[2] > 2 * D]
    ax[1].scatter([p[0] for p in top], [p[1] for p in top], s=0.3, c="k")
    ax[1].set(aspect="equal", xlabel="x (m)", ylabel="y (m)", title=f"top view of the cylinder (z > {2 * D:g} m)")
    fig.savefig(png, dpi=80, bbox_inches="tight")
    print(f"wrote {png}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--mass-rate", type=float, default=0.06)
    ap.add_argument("--diameter", type=float, default=1e-3)
    ap.add_argument("--density", type=float, default=2500.0)
    ap.add_argument("--D", type=float, default=0.1)
    ap.add_argument("--every", type=int, default=1, help="report every n-th frame")
    ap.add_argument("--png", help="plot the last frame's spheres (side view, top view of the cylinder) to this file")
    a = ap.parse_args()
    m_p = a.density * math.pi / 6 * a.diameter ** 3
    rate = a.mass_rate / m_p
    D = a.D
    x_join = -D * math.sqrt(3) / 4
    print(f"sphere mass {m_p:.4e} kg, feed {a.mass_rate} kg/s = {rate:.0f} spheres/s")
    print("   t (s)   in cyclone   fed (expected)   duct   cylinder   cone   mean |v| (m/s)   mean v_z   max id")
    fr = frames(a.out)
    for i, (t, f) in enumerate(fr):
        if i % a.every and i != len(fr) - 1:
            continue
        n, arr = read_vtp(f)
        pos, vel = arr.get("position", []), arr.get("velocity", [])
        duct = sum(1 for p in pos if p[0] < x_join and p[1] > D / 4)
        cone = sum(1 for p in pos if p[2] < 2 * D)
        cyl = n - duct - cone
        sp = sum(math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2) for v in vel) / n if n else 0.0
        vz = sum(v[2] for v in vel) / n if n else 0.0
        ids = arr.get("id", [])
        print(f"  {t:7.4f}   {n:9d}   {rate * t:12.1f}   {duct:6d}   {cyl:7d}   {cone:5d}   {sp:12.2f}   {vz:9.2f}   "
              f"{max(ids) if ids else -1}")
    if a.png and fr:
        plot_frame(fr[-1], a.png, D)
    csv_path = os.path.join(a.out, "outlets.csv")
    if os.path.exists(csv_path):
        rows = list(csv.DictReader(open(csv_path)))
        if rows:
            last = rows[-1]
            names = [k[:-len("_total_count")] for k in last if k.endswith("_total_count")]
            t = float(last[next(iter(last))])
            print(f"outlets at t = {t:.4f} s (outlets.csv, {len(rows)} rows):")
            for nm in names:
                print(f"  {nm:14s} total {int(float(last[nm + '_total_count'])):8d} spheres, "
                      f"{float(last[nm + '_total_mass_kg']):.4e} kg")
            dust = float(last.get("dust_total_count", 0))
            esc = float(last.get("escaped_total_count", 0))
            if dust + esc > 0:
                print(f"separation efficiency dust / (dust + escaped) = {dust / (dust + esc):.4f} "
                      f"(by count; {int(dust)} collected, {int(esc)} escaped)")
            else:
                print("separation efficiency: no sphere has left through the dust or gas outlet yet")
            # collection rate over the last 20% of the rows, against the feed
            k0 = int(0.8 * len(rows))
            if len(rows) - k0 >= 2 and "dust_total_count" in last:
                t0 = float(rows[k0][next(iter(last))])
                d0 = float(rows[k0]["dust_total_count"])
                if t > t0:
                    print(f"collection rate over t in [{t0:.3f}, {t:.3f}] s: {(dust - d0) / (t - t0):.0f} spheres/s "
                          f"(feed {rate:.0f}/s: steady once they match)")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Separation efficiency, pressure drop and particle count over time of a
coupled cyclone run (Allrun), window by window.

    python3 run_report.py RUN_DIR [--window 0.05] [--mass-rate 0.06] [--json FILE]

Reads RUN_DIR/postProcessing/winnow/*/monitors.csv (winnowFoam, one file
per start or restart: where they overlap, the later start wins) and
RUN_DIR/dem/outlets.csv (the DEM server: spheres taken by each outlet).
For each window of simulated time it prints: the spheres held up in the
cyclone at its end, the feed, collection (dust outlet) and escape (gas
outlet) rates in spheres/s, the window's separation efficiency
dust / (dust + escaped) and the collected fraction of the feed, and the
mean inlet -> outlet pressure drop. At the end: the totals and whether the
last window is steady (collection plus escape within 10 % of the feed and the
hold-up changing by less than 5 % over the window). Standard library only.
"""
import argparse
import bisect
import csv
import glob
import json
import math
import os
import sys


def monitors(run):
    """Rows of every monitors.csv, ordered by time, a restart's rows replacing the earlier run's."""
    files = glob.glob(os.path.join(run, "postProcessing", "winnow", "*", "monitors.csv"))
    files.sort(key=lambda f: float(os.path.basename(os.path.dirname(f))))
    rows = []
    for f in files:
        start = float(os.path.basename(os.path.dirname(f)))
        rows = [r for r in rows if float(r["time_s"]) <= start * (1 + 1e-9) + 1e-12]
        rows += list(csv.DictReader(open(f)))
    return rows


def outlet_totals(run):
    """(times, {outlet: [total count at each time]}) from dem/outlets.csv."""
    path = os.path.join(run, "dem", "outlets.csv")
    if not os.path.exists(path):
        return [0.0], {}
    rows = list(csv.DictReader(open(path)))
    names = [k[:-len("_total_count")] for k in (rows[0] if rows else {}) if k.endswith("_total_count")]
    times = [0.0] + [float(r["time_s"]) for r in rows]
    return times, {n: [0] + [int(r[n + "_total_count"]) for r in rows] for n in names}


def total_at(times, counts, t):
    """The outlet's total at the last row at or before t."""
    k = bisect.bisect_right(times, t * (1 + 1e-9) + 1e-12) - 1
    return counts[max(k, 0)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--window", type=float, default=0.05, help="s of simulated time per row")
    ap.add_argument("--mass-rate", type=float, default=0.06, help="feed, kg/s (case.toml)")
    ap.add_argument("--diameter", type=float, default=1e-3)
    ap.add_argument("--density", type=float, default=2500.0)
    ap.add_argument("--json", help="also write the rows to this file")
    a = ap.parse_args()
    rows = monitors(a.run)
    if not rows:
        sys.exit(f"run_report: no postProcessing/winnow/*/monitors.csv in {a.run}")
    feed = a.mass_rate / (a.density * math.pi / 6 * a.diameter ** 3)
    times, totals = outlet_totals(a.run)
    dust, esc = totals.get("dust", [0] * len(times)), totals.get("escaped", [0] * len(times))
    t_mon = [float(r["time_s"]) for r in rows]
    t_end = t_mon[-1]
    n_win = max(1, int(t_end / a.window + 1e-9))
    print(f"feed {a.mass_rate} kg/s = {feed:.0f} spheres/s; {len(rows)} CFD steps to t = {t_end:.4f} s; "
          f"outlets.csv to t = {times[-1]:.4f} s")
    print("  window (s)       held up   collected/s   escaped/s   efficiency   collected/fed   mean dP (Pa)")
    out = []
    for w in range(n_win):
        t0, t1 = w * a.window, min((w + 1) * a.window, t_end)
        inside = [r for r, t in zip(rows, t_mon) if t0 < t <= t1 + 1e-12]
        if not inside:
            continue
        d = total_at(times, dust, t1) - total_at(times, dust, t0)
        e = total_at(times, esc, t1) - total_at(times, esc, t0)
        span = t1 - t0
        held0 = int(rows[bisect.bisect_right(t_mon, t0 + 1e-12) - 1]["particles"]) if t0 > 0 else 0
        held = int(inside[-1]["particles"])
        dp = sum(float(r["pressure_drop_Pa"]) for r in inside) / len(inside)
        eff = d / (d + e) if d + e > 0 else math.nan
        row = {"t0": t0, "t1": t1, "held_up": held, "held_up_start": held0, "collected_per_s": d / span,
               "escaped_per_s": e / span, "efficiency": eff, "collected_over_fed": d / (feed * span),
               "pressure_drop_Pa": dp}
        out.append(row)
        eff_text = f"{eff:10.4f}" if d + e > 0 else "         -"
        print(f"  {t0:5.3f}-{t1:5.3f}   {held:11d}   {d / span:11.0f}   {e / span:9.0f}   {eff_text}   "
              f"{d / (feed * span):13.3f}   {dp:12.1f}")
    d_all, e_all = total_at(times, dust, t_end), total_at(times, esc, t_end)
    print(f"totals at t = {t_end:.4f} s: fed {feed * t_end:.0f}, collected {d_all}, escaped {e_all}, "
          f"held up {rows[-1]['particles']}")
    if d_all + e_all:
        print(f"separation efficiency over the whole run: {d_all / (d_all + e_all):.4f} (by count)")
    last = out[-1]
    leaving = last["collected_per_s"] + last["escaped_per_s"]
    steady = abs(leaving - feed) <= 0.1 * feed and \
        abs(last["held_up"] - last["held_up_start"]) <= 0.05 * max(last["held_up"], 1)
    print(f"last window {last['t0']:.3f}-{last['t1']:.3f} s: leaving {leaving:.0f}/s vs feed {feed:.0f}/s, hold-up "
          f"{last['held_up_start']} -> {last['held_up']}: {'steady' if steady else 'not steady yet'}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"feed_per_s": feed, "windows": out, "collected": d_all, "escaped": e_all,
                       "steady": steady}, f, indent=1)


if __name__ == "__main__":
    main()

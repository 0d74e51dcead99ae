#!/usr/bin/env python3
"""Charts of Winnow's timing reports, after the reference paper's Figs. 7-8
(He et al. 2020): where a coupled CFD step goes, and how the cost grows with
the particle count.

  plot_timing.py breakdown OUT.png REPORT.json [REPORT.json ...]
      one stacked bar per report (timing.json of `winnow run`, or
      dem_timing.json of `winnow dem serve`): mean seconds per CFD step,
      split into the report's parts (docs/performance.md, "Timing reports")
  plot_timing.py scale OUT.png SCALE.json
      bench/scale's output: ns per particle-step (DEM only, and coupled) and
      the coupled step's parts against the particle count
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

# Parts in the order the paper stacks them; grouped colours per stage.
GROUPS = [
    ("cfd.", "tab:blue"),
    ("dem.", "tab:orange"),
    ("coupling.", "tab:green"),
    ("exchange.", "tab:red"),
    ("output", "tab:purple"),
    ("other", "tab:gray"),
]


def colour(part):
    for prefix, c in GROUPS:
        if part.startswith(prefix):
            return c
    return "black"


def ordered_parts(reports):
    names = []
    for r in reports:
        for p in r["parts"]:
            if p not in names:
                names.append(p)
    rank = {prefix: k for k, (prefix, _) in enumerate(GROUPS)}
    return sorted(names, key=lambda p: next((rank[g] for g, _ in GROUPS if p.startswith(g)), len(GROUPS)))


def breakdown(out_png, paths):
    reports = [json.load(open(p)) for p in paths]
    parts = [p for p in ordered_parts(reports) if any(r["parts"].get(p, {}).get("mean_seconds", 0.0) > 0 for r in reports)]
    fig, ax = plt.subplots(figsize=(10, 2.2 + 0.9 * len(reports)), dpi=120)
    labels = [f"{os.path.basename(os.path.dirname(os.path.abspath(p)))}/{os.path.basename(p)}\n"
              f"{int(r.get('particles', 0)):,} particles, {int(r.get('cells', 0)):,} cells" for p, r in zip(paths, reports)]
    left = [0.0] * len(reports)
    shades = {}
    for part in parts:
        widths = [r["parts"].get(part, {}).get("mean_seconds", 0.0) for r in reports]
        c = colour(part)
        shades[c] = shades.get(c, 0) + 1
        alpha = max(0.35, 1.0 - 0.12 * (shades[c] - 1))
        ax.barh(labels, widths, left=left, color=c, alpha=alpha, edgecolor="white", label=part)
        left = [a + b for a, b in zip(left, widths)]
    ax.set_xlabel("mean wall time per CFD step (s)")
    ax.set_title("where a coupled step goes (after He et al. 2020, Fig. 7)")
    ax.legend(fontsize=7, ncol=1 + len(parts) // 12, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    fig.savefig(out_png, bbox_inches="tight")
    print(f"plot_timing: wrote {out_png}")


def scale(out_png, path):
    data = json.load(open(path))
    runs = data["runs"]
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4), dpi=120)
    for kind, marker in (("dem", "o"), ("coupled", "s")):
        pts = sorted((r["particles"], r["ns_per_particle_step"]) for r in runs if r["kind"] == kind)
        if pts:
            a.plot([p for p, _ in pts], [v for _, v in pts], marker=marker, label=kind)
    a.set_xscale("log")
    a.set_xlabel("particles")
    a.set_ylabel("ns per particle-step")
    a.set_title("cost per particle-step (after Fig. 8)")
    a.legend()
    coupled = sorted((r for r in runs if r["kind"] == "coupled"), key=lambda r: r["particles"])
    if coupled:
        parts = ordered_parts(coupled)
        bottom = [0.0] * len(coupled)
        x = [f"{r['particles'] / 1e6:.2g} M" for r in coupled]
        for part in parts:
            h = [r["parts"].get(part, {}).get("mean_seconds", 0.0) for r in coupled]
            b.bar(x, h, bottom=bottom, color=colour(part), edgecolor="white", label=part)
            bottom = [u + v for u, v in zip(bottom, h)]
        b.set_ylabel("s per CFD step")
        b.set_title("coupled step by part")
        b.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(out_png)
    print(f"plot_timing: wrote {out_png}")


def main(argv):
    if len(argv) >= 4 and argv[1] == "breakdown":
        breakdown(argv[2], argv[3:])
        return 0
    if len(argv) == 4 and argv[1] == "scale":
        scale(argv[2], argv[3])
        return 0
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))

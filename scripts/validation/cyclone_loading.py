"""The coupled cyclone over a solids loading sweep (cases/cyclone, Lapple
geometry, coarse mesh, winnowFoam k-epsilon + `winnow dem serve`): the
pressure drop against the loading, the collection efficiency and the strands
at solid-to-gas mass loadings 0.5, 1 and 2, each run from empty to a
macroscopic steady state by the case's own Allrun (--loading L). The three
runs go side by side, each DEM server on one thread and winnowFoam serial:
one run alternates between its server and winnowFoam, so one run alone
leaves a core idle while winnowFoam steps, and three side by side keep both
cores busy without oversubscribing an OpenMP team.

Run time on the two-core development machine: 5,883 s (98 min) for the
three side by side, at 59cd5cf, with the `cyclone` case's two gas-only runs
beside them for the first 56 minutes (`scripts/validate --only
cyclone,cyclone_loading --jobs 2`) and a build beside them for about 15.

WINNOW_CYCLONE_SWEEP_END (s; default ENDS below) shortens every run for a smoke
test of this script; a page made so is not the report's."""
import json
import os
import subprocess

from cyclone import RHO, U_IN, openfoam_env, pressure_drop
from report import Check, save_figure

NAME = "cyclone_loading"
TITLE = "The coupled cyclone: pressure drop, collection and strands over a solids loading sweep"
TESTS = []  # runs cases/cyclone/Allrun, which builds its own mesh

LOADINGS = (0.5, 1.0, 2.0)  # solid-to-gas mass ratios (the shipped case feeds 2)
# s, per loading: steady from about 0.75 s at loading 2 (first spheres out at
# 0.57 s); at loading 0.5 none had reached the dust outlet at 1 s (the
# strands descend more slowly, as the paper reports): first guesses for the
# lower loadings, which the steady check judges.
ENDS = {0.5: 2.0, 1.0: 1.5, 2.0: 1.0}
_SMOKE = os.environ.get("WINNOW_CYCLONE_SWEEP_END")
END = {x: float(_SMOKE) if _SMOKE else ENDS[x] for x in LOADINGS}
STEADY = 0.2  # s, the window the steady figures are averaged over, at the end of each run
GAS_FLOW = RHO * U_IN * 0.05 * 0.025  # kg/s of air through the 50 x 25 mm inlet
SPHERE = 2500.0 * 3.141592653589793 / 6 * 1e-3 ** 3  # kg, a 1 mm sphere of 2500 kg/m3


def run_dir(ctx, loading):
    return os.path.join(ctx.data(NAME), f"loading_{loading:g}")


def run(ctx, threads):
    os.makedirs(ctx.data(NAME), exist_ok=True)
    openfoam_env(ctx)
    # One DEM thread a run: the runs side by side fill the cores (docstring).
    env = dict(os.environ, WINNOW_BUILD=ctx.build, OMP_NUM_THREADS="1")
    env.pop("WM_PROJECT_DIR", None)  # Allrun sources the build's environment itself
    allrun = os.path.join(ctx.root, "cases", "cyclone", "Allrun")
    started = {}
    for loading in LOADINGS:
        out = run_dir(ctx, loading)
        cmd = [allrun, "--coarse", "--loading", f"{loading:g}", "--end-time", f"{END[loading]:g}", "--run-dir", out]
        log = open(out + ".log", "w")
        started[loading] = (subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT), log)
    results = {}
    for loading, (process, log) in started.items():
        ok = process.wait() == 0
        log.close()
        results[f"Allrun --coarse --loading {loading:g} --end-time {END[loading]:g}"] = ok
        if ok:
            report_run(ctx, loading)
    return results


def report_run(ctx, loading):
    """The steady-state table (run_report.py) and the strands' picture
    (dem_report.py) of one finished run."""
    out = run_dir(ctx, loading)
    report = [os.path.join(ctx.root, "cases", "cyclone", "run_report.py"), out, "--window", f"{STEADY:g}",
              "--mass-rate", f"{loading * GAS_FLOW:g}", "--json", out + ".json"]
    subprocess.run(["/usr/bin/python3"] + report, stdout=subprocess.DEVNULL, check=True)
    strands = [os.path.join(ctx.root, "cases", "cyclone", "dem_report.py"), os.path.join(out, "dem"),
               "--mass-rate", f"{loading * GAS_FLOW:g}", "--png", ctx.figure(f"cyclone_strands_{loading:g}.png")]
    subprocess.run(["/usr/bin/python3"] + strands, stdout=subprocess.DEVNULL, check=True)


def steady_figures(ctx, loading):
    """The last window of run_report.py (STEADY s long) and the mean pressure
    drop over it from the monitors."""
    with open(run_dir(ctx, loading) + ".json") as f:
        r = json.load(f)
    return r, r["windows"][-1]


def gas_only_drop(ctx):
    """The gas-only k-epsilon run's mean pressure drop over its last 0.1 s
    (the cyclone page's run on the same mesh), or None if it is not there."""
    folder = os.path.join(ctx.data("cyclone"), "kEpsilon")
    if not os.path.isdir(folder):
        return None
    dp = pressure_drop(folder)
    end = dp[-1][0]
    last = [p for t, p in dp if t > end - 0.1 + 1e-9]
    return sum(last) / len(last)


def page(ctx, plt):
    rows, checks, series = [], [], {}
    gas = gas_only_drop(ctx)
    for loading in LOADINGS:
        report, last = steady_figures(ctx, loading)
        feed = report["feed_per_s"]
        leaving = last["collected_per_s"] + last["escaped_per_s"]
        taken = report["collected"] + report["escaped"]
        efficiency = report["collected"] / taken if taken else 0.0
        series[loading] = (last["pressure_drop_Pa"], last["held_up"])
        checks += [
            Check(f"loading {loading:g}: steady, spheres leaving per s over the last {STEADY:g} s against the feed",
                  leaving, feed, 0.1, reference_name="(the feed)"),
            Check(f"loading {loading:g}: separation efficiency by count over the run", efficiency, 1.0, 0.01,
                  reference_name="(a 1 mm sphere is far above the cut size)")]
        ratio = f"{last['pressure_drop_Pa'] / gas:.2f}" if gas else "-"
        rows.append(f"| {loading:g} | {loading * GAS_FLOW:.3f} | {feed:,.0f} | {last['held_up']:,} | "
                    f"{leaving:,.0f} | {efficiency:.4f} | {last['pressure_drop_Pa']:.0f} | {ratio} |")
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    xs = list(LOADINGS)
    ax[0].plot(xs, [series[x][0] for x in xs], "o-", label=f"coupled, mean over the last {STEADY:g} s")
    if gas:
        ax[0].plot([0.0], [gas], "s", color="k", label="gas only (k-ε, same mesh)")
    ax[0].set(xlabel="solid-to-gas mass loading", ylabel="static pressure drop inlet → outlet, Pa",
              title="pressure drop against loading", xlim=(-0.1, 2.2))
    ax[1].plot(xs, [series[x][1] for x in xs], "o-", label="spheres held up at the end")
    ax[1].set(xlabel="solid-to-gas mass loading", ylabel="spheres", title="hold-up against loading")
    save_figure(ctx, plt, fig, ax, "cyclone_loading.png", fontsize=7)
    pictures = "\n".join(f"![Strands at loading {x:g}](figures/cyclone_strands_{x:g}.png)" for x in xs)
    gas_text = f"{gas:.0f} Pa" if gas else "not available (run the `cyclone` case first)"
    unsteady = [unsteady_note(ctx, x) for x in xs if not steady_figures(ctx, x)[0]["steady"]]
    ends = ", ".join(f"{END[x]:g} s at loading {x:g}" for x in LOADINGS)
    body = BODY.format(table="\n".join(rows), end=ends, steady=STEADY, gas=gas_text, pictures=pictures)
    return body + "".join(unsteady), checks


def unsteady_note(ctx, loading):
    """What the windows before the last say about a run the steady check
    refuses: the leaving rate of each of the last three windows and their
    mean against the feed."""
    report, _ = steady_figures(ctx, loading)
    last = report["windows"][-3:]
    rates = [w["collected_per_s"] + w["escaped_per_s"] for w in last]
    mean = sum(rates) / len(rates)
    held = ", ".join(f"{w['held_up']:,}" for w in last)
    return (f"\n**Loading {loading:g} is not steady by the check's measure.** The spheres leave in bursts: "
            f"the last three {STEADY:g} s windows ({last[0]['t0']:g}-{last[-1]['t1']:g} s) saw "
            f"{', '.join(f'{r:,.0f}' for r in rates)} a second leave against a feed of "
            f"{report['feed_per_s']:,.0f} (their mean {100 * (mean / report['feed_per_s'] - 1):+.1f} %), the hold-up "
            f"at their ends {held}: it has stopped growing, but swings from window to window by more than the "
            f"{0.1 * report['feed_per_s'] * STEADY:,.0f} spheres a 10 % rate error over {STEADY:g} s allows. "
            f"The check is left as it was set; a longer run (or window) at this loading is what would "
            f"settle it.\n")


BODY = """
`cases/cyclone` with solids: the Lapple cyclone of the `cyclone` page on its
coarse mesh (11,060 cells), air at 20 m/s through winnowFoam (k-ε, Δt 5·10⁻⁵
s) and 1 mm spheres of 2500 kg/m³ fed with it through the inlet at 3 m/s,
the DEM six sub-steps per CFD step (`cases/cyclone/README.md`). Each
loading L is one run from empty ({end}), `cases/cyclone/Allrun
--coarse --loading L` (the feed's mass rate L × 0.030 kg/s); the figures are
means over the last {steady:g} s (`cases/cyclone/run_report.py`), the
strands the spheres of the last frame (`cases/cyclone/dem_report.py`).

The reference paper (He et al. 2020, section 3.3, Figs. 11–12) runs loadings
2, 4, 6 and 8 with 1 mm spheres on the cyclone of Wang et al. (2006) and Chu
et al. (2011, *Chem. Eng. Sci.* 66, 834) and reports features, not numbers:
the strand is more pronounced, steeper and wider as the loading grows, and
the steady state comes after about 0.7 s at loading 2. Measured cyclones at
loadings of order 1 run below their clean-gas pressure drop (the strands
take momentum out of the swirl; Chu et al. 2011 find the drop first rises,
then falls with the loading). The checks: each run has
reached its steady state (as many spheres leaving as fed, within 10 %, as
`run_report.py` decides), and none escapes (1 mm spheres are three orders
above this cyclone's cut size). The gas-only pressure drop on the same mesh:
{gas}.

| loading | feed, kg/s | spheres/s | held up at the end | leaving, spheres/s | efficiency | ΔP, Pa | ΔP / gas only |
| --- | --- | --- | --- | --- | --- | --- | --- |
{table}

![Pressure drop and hold-up against loading](figures/cyclone_loading.png)

{pictures}
"""

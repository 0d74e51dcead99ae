"""What the hopper cases share: the steady discharge rate read from an
outlet's cumulative mass, and Beverloo's constants fitted to the rates
(Beverloo et al. 1961, Chem. Eng. Sci. 15:260-269; docs/validation/granular.md
and slot_hopper.md state the forms)."""
import csv
import math


def steady_rate(path, fill_mass, lo, hi):
    """The discharge rate, kg/s, from an outlets.csv: a least-squares line
    through the cumulative mass against time while a fraction lo to hi of
    the fill (fill_mass, kg) has left. Returns (rate, mass out at the end,
    rows in the window)."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    t = [float(r["time_s"]) for r in rows]
    m = [float(r["orifice_total_mass_kg"]) for r in rows]
    pts = [(a, b) for a, b in zip(t, m) if lo * fill_mass <= b <= hi * fill_mass]
    if len(pts) < 4:
        raise RuntimeError(f"{path}: too few rows in the steady window ({len(pts)})")
    n = len(pts)
    mt, mm = sum(p[0] for p in pts) / n, sum(p[1] for p in pts) / n
    slope = sum((p[0] - mt) * (p[1] - mm) for p in pts) / sum((p[0] - mt) ** 2 for p in pts)
    return slope, m[-1], n


def fit_power_law(xs, ws, exponent, scale, d_p):
    """C and k of W = C scale (x - k d_p)^exponent (Beverloo: exponent 5/2
    and scale rho_b sqrt(g) for a circular orifice of diameter x; 3/2 and
    rho_b sqrt(g) L for a slot of width x and length L), from a
    least-squares line through W^(1/exponent) against x, with their
    standard errors. Returns (c, k, se_c, se_k, slope, intercept, the
    transformed rates)."""
    ys = [w ** (1.0 / exponent) for w in ws]
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    icpt = my - slope * mx
    c = slope ** exponent / scale
    k = -icpt / (slope * d_p)
    s2 = sum((y - icpt - slope * x) ** 2 for x, y in zip(xs, ys)) / (n - 2)
    se_slope = math.sqrt(s2 / sxx)
    se_icpt = math.sqrt(s2 * (1.0 / n + mx * mx / sxx))
    se_c = exponent * c * se_slope / slope  # C is proportional to slope^exponent
    se_k = abs(k) * math.sqrt((se_icpt / icpt) ** 2 + (se_slope / slope) ** 2)
    return c, k, se_c, se_k, slope, icpt, ys

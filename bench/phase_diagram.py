#!/usr/bin/env python3
"""Reads the sweep tables behind docs/phase-diagram.md and prints what that
page states: where each regime lies, the onset frequency of circulation per
alpha, where the tangential and radial flows reverse, and sinusoids fitted to
omega_t(alpha) and omega_r(alpha) at fixed f with the phase lag between them.

    /usr/bin/python3 bench/phase_diagram.py GRID/sweep.csv [--cuts CUTS/sweep.csv]
        [--fits docs/data/phase_diagram_fits.csv] [--figure docs/images/omega_vs_alpha.png]
        [--large LARGE/sweep.csv] [--large-csv docs/data/phase_diagram_n15000.csv]

GRID is the full map (`panflow sweep --f 5:55:15 --alpha 0:360:24 ...`), CUTS
an optional sweep at the frequencies of the fits (`--f 15,25.5,40 --alpha
0:360:24`); without CUTS the fits use the grid's rows nearest to 15, 25.5
and 40 Hz. LARGE is a sweep of the N = 15000 scene at some of the grid's
points; each is printed beside the grid's point. The fit is weighted least squares of

    omega(alpha) = c + a cos(alpha) + b sin(alpha) = c + A cos(alpha - phi)

with weights 1 / SE^2 (the SE of each point, which includes the seed-to-seed
spread when the sweep ran replicas); A >= 0 and phi in [0, 360) deg. The
phase lag is phi_r - phi_t reduced to (-180, 180]. Needs numpy (and
matplotlib for --figure): Debian's /usr/bin/python3 after scripts/setup.
"""
import argparse
import csv
import math
import sys

import numpy as np

CIRCULATING = ("toroidal", "two-roll", "gas")


def read_sweep(path):
    with open(path, newline="") as f:
        lines = [line for line in f if not line.startswith("#")]
    rows = []
    for r in csv.DictReader(lines):
        for key in ("frequency", "alpha_deg", "omega_t", "omega_t_se", "omega_r", "omega_r_se",
                    "com_height", "granular_temperature", "temperature_g_sigma", "confidence"):
            r[key] = float(r[key]) if r.get(key) not in (None, "", "-") else math.nan
        rows.append(r)
    return rows


def grid_of(rows):
    fs = sorted({r["frequency"] for r in rows})
    alphas = sorted({r["alpha_deg"] for r in rows})
    at = {(r["frequency"], r["alpha_deg"]): r for r in rows}
    return fs, alphas, at


def fit_sinusoid(alpha_deg, value, se, harmonics=3):
    """Weighted least squares of c + sum_k (a_k cos k alpha + b_k sin k alpha),
    k = 1..harmonics; returns c, the first harmonic's A and phi with their
    standard errors, the higher harmonics' amplitudes, chi^2 per degree of
    freedom and the coefficients (for the curve)."""
    x = np.radians(np.asarray(alpha_deg))
    y = np.asarray(value)
    w = 1.0 / np.maximum(np.asarray(se), 1e-12) ** 2
    design = harmonic_design(x, harmonics)
    normal = design.T @ (design * w[:, None])
    cov = np.linalg.inv(normal)
    coef = cov @ (design.T @ (w * y))
    chi2 = float(np.sum(w * (y - design @ coef) ** 2))
    dof = max(len(x) - design.shape[1], 1)
    c, a, b = coef[0], coef[1], coef[2]
    amplitude = math.hypot(a, b)
    phi = math.degrees(math.atan2(b, a)) % 360.0
    # Errors of A and phi by linear propagation from (a, b).
    ja = np.zeros(len(coef))
    jp = np.zeros(len(coef))
    if amplitude > 0:
        ja[1:3] = [a / amplitude, b / amplitude]
        jp[1:3] = np.array([-b, a]) / amplitude**2
    return {
        "offset": c, "offset_se": math.sqrt(cov[0, 0]),
        "amplitude": amplitude, "amplitude_se": math.sqrt(ja @ cov @ ja),
        "phase_deg": phi, "phase_se_deg": math.degrees(math.sqrt(jp @ cov @ jp)),
        "higher": [math.hypot(coef[2 * k - 1], coef[2 * k]) for k in range(2, harmonics + 1)],
        "chi2_per_dof": chi2 / dof, "points": len(x), "coef": coef, "harmonics": harmonics,
    }


def harmonic_design(x, harmonics):
    columns = [np.ones_like(x)]
    for k in range(1, harmonics + 1):
        columns += [np.cos(k * x), np.sin(k * x)]
    return np.column_stack(columns)


def zero_crossings(xs, ys):
    """Linear-interpolated sign changes of ys over xs (cyclic in alpha)."""
    out = []
    n = len(xs)
    for i in range(n):
        j = (i + 1) % n
        y0, y1 = ys[i], ys[j]
        if not (np.isfinite(y0) and np.isfinite(y1)) or y0 == 0 or (y0 > 0) == (y1 > 0):
            continue
        x0, x1 = xs[i], xs[j] if j > i else xs[j] + 360.0
        out.append(((x0 - y0 * (x1 - x0) / (y1 - y0)) % 360.0, "+ to -" if y0 > 0 else "- to +"))
    return out


def onset(fs, alpha, at):
    """Lowest f at which the bed circulates (toroidal, two-roll or gas) at this
    alpha, after the last heap below it; half-way between the two grid rows."""
    last_heap = None
    for f in fs:
        r = at.get((f, alpha))
        if r is None or r["status"] != "completed":
            continue
        if r["regime"] == "heap":
            last_heap = f
        elif r["regime"] in CIRCULATING and last_heap is not None:
            return 0.5 * (last_heap + f), last_heap, f
    return math.nan, last_heap, None


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("grid")
    p.add_argument("--cuts")
    p.add_argument("--fits")
    p.add_argument("--figure")
    p.add_argument("--large")
    p.add_argument("--large-csv")
    p.add_argument("--harmonics", type=int, default=3,
                   help="harmonics of alpha in the fit (the first one's A and phi are reported)")
    args = p.parse_args()

    rows = read_sweep(args.grid)
    fs, alphas, at = grid_of(rows)
    print(f"grid: {len(fs)} frequencies x {len(alphas)} phase shifts, {len(rows)} points")
    failed = [r for r in rows if r["status"] != "completed"]
    print(f"failed: {len(failed)}" + "".join(
        f"\n  {r['frequency']:g} Hz / {r['alpha_deg']:g} deg" for r in failed))

    print("\n## Regimes (rows: f [Hz]; columns: alpha from "
          f"{alphas[0]:g} to {alphas[-1]:g} deg; H heap, T toroidal, 2 two-roll, G gas, "
          "? borderline, x failed)")
    letter = {"heap": "H", "toroidal": "T", "two-roll": "2", "gas": "G", "borderline": "?"}
    counts = {}
    for f in reversed(fs):
        line = ""
        for a in alphas:
            r = at.get((f, a))
            label = "x" if r is None or r["status"] != "completed" else letter.get(r["regime"], "-")
            counts[label] = counts.get(label, 0) + 1
            line += label
        print(f"{f:6.2f} {line}")
    print("counts:", ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))

    print("\n## Onset of circulation per alpha (half-way between the last heap and the "
          "first circulating row)")
    onsets = []
    for a in alphas:
        mid, below, above = onset(fs, a, at)
        onsets.append(mid)
        print(f"alpha {a:6.1f}: " + (f"{mid:.1f} Hz ({below:.2f} -> {above:.2f})"
                                     if np.isfinite(mid) else f"none (last heap {below})"))
    finite = [o for o in onsets if np.isfinite(o)]
    if finite:
        print(f"onset range {min(finite):.1f}-{max(finite):.1f} Hz, mean {np.mean(finite):.1f}")

    print("\n## Reversals along alpha at each f (zero crossings of omega_t / omega_r)")
    for f in fs:
        wt = [at[(f, a)]["omega_t"] if (f, a) in at else math.nan for a in alphas]
        wr = [at[(f, a)]["omega_r"] if (f, a) in at else math.nan for a in alphas]
        ct = ", ".join(f"{x:.0f} ({s})" for x, s in zero_crossings(alphas, wt)) or "none"
        cr = ", ".join(f"{x:.0f} ({s})" for x, s in zero_crossings(alphas, wr)) or "none"
        print(f"{f:6.2f} Hz: omega_t {ct}; omega_r {cr}")

    cut_rows = read_sweep(args.cuts) if args.cuts else rows
    cfs, calphas, cat = grid_of(cut_rows)
    fits = []
    print(f"\n## Fits omega(alpha) = c + A cos(alpha - phi) + harmonics 2..{args.harmonics}")
    for target in (15.0, 25.5, 40.0):
        f = min(cfs, key=lambda x: abs(x - target))
        pts = [cat[(f, a)] for a in calphas if (f, a) in cat and cat[(f, a)]["status"] == "completed"]
        if len(pts) < 4:
            continue
        result = {"frequency": f}
        for name in ("omega_t", "omega_r"):
            fit = fit_sinusoid([r["alpha_deg"] for r in pts], [r[name] for r in pts],
                               [r[name + "_se"] for r in pts], args.harmonics)
            result[name] = fit
            print(f"{f:6.2f} Hz {name}: c = {fit['offset']:+.4f} ± {fit['offset_se']:.4f}, "
                  f"A = {fit['amplitude']:.4f} ± {fit['amplitude_se']:.4f} rad/s, "
                  f"phi = {fit['phase_deg']:.1f} ± {fit['phase_se_deg']:.1f} deg, "
                  f"higher A = {', '.join(f'{h:.3f}' for h in fit['higher']) or '-'}, "
                  f"chi2/dof = {fit['chi2_per_dof']:.2f} ({fit['points']} points)")
        lag = (result["omega_r"]["phase_deg"] - result["omega_t"]["phase_deg"] + 180) % 360 - 180
        lag_se = math.hypot(result["omega_r"]["phase_se_deg"], result["omega_t"]["phase_se_deg"])
        result["lag"], result["lag_se"] = lag, lag_se
        print(f"{f:6.2f} Hz phase lag phi_r - phi_t = {lag:+.1f} ± {lag_se:.1f} deg")
        result["points"] = pts
        fits.append(result)

    if args.large:
        print("\n## N = 15000 against the grid (N = 2175) at the same (f, alpha)")
        large = read_sweep(args.large)
        out_rows = []
        for r in large:
            g = min(rows, key=lambda q: abs(q["frequency"] - r["frequency"]) +
                    abs(q["alpha_deg"] - r["alpha_deg"]))
            print(f"{r['frequency']:6.2f} Hz / {r['alpha_deg']:5.1f} deg: N = 15000 {r['regime']:10s} "
                  f"omega_t {r['omega_t']:+.3f} ± {r['omega_t_se']:.3f}, omega_r {r['omega_r']:+.3f} "
                  f"± {r['omega_r_se']:.3f}; N = 2175 {g['regime']:10s} omega_t {g['omega_t']:+.3f} "
                  f"± {g['omega_t_se']:.3f}, omega_r {g['omega_r']:+.3f} ± {g['omega_r_se']:.3f}")
            out_rows.append([f"{r['frequency']:.6g}", f"{r['alpha_deg']:g}", r["regime"],
                             f"{r['omega_t']:.6g}", f"{r['omega_t_se']:.3g}", f"{r['omega_r']:.6g}",
                             f"{r['omega_r_se']:.3g}", g["regime"], f"{g['omega_t']:.6g}",
                             f"{g['omega_t_se']:.3g}", f"{g['omega_r']:.6g}",
                             f"{g['omega_r_se']:.3g}"])
        if args.large_csv:
            with open(args.large_csv, "w", newline="") as out:
                out.write("# N = 15000 (scenes/large_15000.toml) against the default scene's grid "
                          "point (bench/phase_diagram.py); omega in rad/s\n")
                w = csv.writer(out, lineterminator="\n")
                w.writerow(["frequency", "alpha_deg", "regime_15000", "omega_t_15000",
                            "omega_t_se_15000", "omega_r_15000", "omega_r_se_15000",
                            "regime_2175", "omega_t_2175", "omega_t_se_2175", "omega_r_2175",
                            "omega_r_se_2175"])
                w.writerows(out_rows)

    if args.fits and fits:
        with open(args.fits, "w", newline="") as out:
            out.write(f"# fits omega(alpha) = c + A cos(alpha - phi) + harmonics 2..{args.harmonics} "
                      "(bench/phase_diagram.py; A, phi: the first harmonic; amplitude_k: the "
                      "k-th); units: c, A in rad/s, phi in deg\n")
            w = csv.writer(out, lineterminator="\n")
            w.writerow(["frequency", "measure", "offset", "offset_se", "amplitude",
                        "amplitude_se", "phase_deg", "phase_se_deg"] +
                       [f"amplitude_{k}" for k in range(2, args.harmonics + 1)] +
                       ["chi2_per_dof", "points", "lag_r_minus_t_deg", "lag_se_deg"])
            for res in fits:
                for name in ("omega_t", "omega_r"):
                    fit = res[name]
                    w.writerow([f"{res['frequency']:g}", name] +
                               [f"{fit[k]:.6g}" for k in ("offset", "offset_se", "amplitude",
                                                          "amplitude_se", "phase_deg",
                                                          "phase_se_deg")] +
                               [f"{h:.6g}" for h in fit["higher"]] +
                               [f"{fit['chi2_per_dof']:.6g}"] +
                               [fit["points"], f"{res['lag']:.4g}", f"{res['lag_se']:.3g}"])
    if args.figure and fits:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, len(fits), figsize=(4.2 * len(fits), 3.6), sharey=True)
        axes = np.atleast_1d(axes)
        grid = np.linspace(0, 360, 181)
        for ax, res in zip(axes, fits):
            for name, colour, label in (("omega_t", "tab:blue", r"$\omega_t$"),
                                        ("omega_r", "tab:red", r"$\omega_r$")):
                pts = res["points"]
                ax.errorbar([r["alpha_deg"] for r in pts], [r[name] for r in pts],
                            yerr=[r[name + "_se"] for r in pts], fmt="o", ms=3, color=colour,
                            label=label)
                fit = res[name]
                ax.plot(grid, harmonic_design(np.radians(grid), fit["harmonics"]) @ fit["coef"],
                        color=colour, lw=1)
                ax.plot(grid, fit["offset"] + fit["amplitude"] *
                        np.cos(np.radians(grid - fit["phase_deg"])), color=colour, lw=0.8,
                        ls="--")
            ax.axhline(0, color="0.6", lw=0.6)
            ax.set_title(f"f = {res['frequency']:.1f} Hz, lag {res['lag']:+.0f}°")
            ax.set_xlabel(r"phase shift $\alpha$ [deg]")
            ax.set_xticks(range(0, 361, 90))
        axes[0].set_ylabel("rad/s (docs/model.md M5)")
        axes[0].legend(loc="best", fontsize=8)
        fig.tight_layout()
        fig.savefig(args.figure, dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""How much does the soft-sphere DEM's circulation depend on its spring? Runs
the default scene at one state point (25.5 Hz, 144 deg unless --point) with
engine.method = "dem" at a range of normal stiffnesses k_n (the time step
follows k_n: dt = t_c / dem.steps_per_contact, t_c = pi sqrt(m / 2 k_n)), and
the exact event-driven engine at the same point and seeds, and writes per run
the period-averaged omega_t, omega_r with their standard errors, the time
step, the deepest overlap and the cost (docs/accuracy.md, "The DEM's spring").

    /usr/bin/python3 bench/dem_stiffness.py PANFLOW [--duration 4] [--seeds 1]
        [--stiffness 1e4,2e4,...] [--extra SEED:K,...] [--point 25.5/144] [--jobs 1]
        [--out /tmp/panflow-dem-stiffness] [--csv docs/data/dem_stiffness.csv]
        [--figure docs/images/dem_stiffness.png]

A run already made (its summary.toml in --out) is read, not run again, so the
table can be grown a few runs at a time. Needs matplotlib for the figure
(Debian's /usr/bin/python3 after scripts/setup).
"""
import argparse
import math
import os
import re

from study_runs import run_all, simulate_once, write_table

MASS = 0.9e-3  # kg, the default scene's particle (docs/model.md M4)
DEFAULT_STIFFNESS = [1e4, 2e4, 6e4, 2e5, 6e5, 2e6]


def error_of(summary_text, key):
    """The standard error written after '+-' in the comment of `key`."""
    m = re.search(rf"^{key} = \S+\s+# rad/s, \+- (\S+)", summary_text, re.M)
    return float(m.group(1)) if m else math.nan


def run(binary, method, stiffness, seed, point, duration, out_root):
    f, alpha = point
    name = "event_driven" if method == "event-driven" else f"dem_k{stiffness:.3g}"
    out = os.path.join(out_root, f"{name}_f{f:g}_a{alpha:g}_seed{seed}_d{duration:g}")
    settings = [f"drive.frequency={f:g}", f"drive.phase_shift_deg={alpha:g}", f"run.seed={seed}",
                "output.snapshots=false", "output.measures=false", f"engine.method={method}"]
    if method == "dem":
        settings.append(f"dem.stiffness={stiffness:g}")
    sm, text = simulate_once(binary, out, duration, settings)
    row = {"method": method, "stiffness": stiffness if method == "dem" else "",
           "frequency": f, "alpha_deg": alpha, "seed": seed, "duration": duration,
           "status": sm["status"], "wall_seconds": sm.get("wall_time", math.nan)}
    if method == "dem":
        row["time_step"] = sm.get("dem_time_step", math.pi * math.sqrt(MASS / 2 / stiffness) / 25)
        row["contact_time"] = sm.get("dem_contact_time", math.nan)
        row["max_overlap_sigma"] = sm.get("dem_max_overlap", math.nan)
    if sm["status"] != "completed":
        row["failure"] = sm.get("failure", "")
        return row
    m = sm["measures"]
    row.update({"omega_t": m["omega_t_period"], "omega_t_se": error_of(text, "omega_t_period"),
                "omega_r": m["omega_r_period"], "omega_r_se": error_of(text, "omega_r_period")})
    return row


COLUMNS = ["method", "stiffness", "time_step", "contact_time", "frequency", "alpha_deg", "seed",
           "duration", "status", "omega_t", "omega_t_se", "omega_r", "omega_r_se",
           "max_overlap_sigma", "wall_seconds", "failure"]


def figure(rows, path, point):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    seeds = sorted({r["seed"] for r in rows})
    for ax, key, label in zip(axes, ["omega_r", "omega_t"], ["ω_r", "ω_t"]):
        for s_i, seed in enumerate(seeds):
            colour = f"C{s_i}"
            dem = sorted((r for r in rows if r["method"] == "dem" and r["seed"] == seed
                          and r["status"] == "completed"), key=lambda r: r["stiffness"])
            if dem:
                ax.errorbar([r["stiffness"] for r in dem], [r[key] for r in dem],
                            yerr=[r[key + "_se"] for r in dem], marker="o", color=colour,
                            capsize=3, label=f"DEM, seed {seed}")
            for r in rows:
                if r["method"] == "event-driven" and r["seed"] == seed and \
                        r["status"] == "completed":
                    ax.axhspan(r[key] - r[key + "_se"], r[key] + r[key + "_se"], color=colour,
                               alpha=0.2)
                    ax.axhline(r[key], color=colour, ls="--", lw=1,
                               label=f"event-driven, seed {seed} (±1 SE)")
        ax.set_xscale("log")
        ax.set_xlabel("normal stiffness k_n [N/m] (dt = t_c/25 follows it)")
        ax.set_ylabel(f"period-averaged {label} [rad/s]")
        ax.legend(fontsize=7)
    fig.suptitle(f"The DEM's circulation against its spring: default scene, {point[0]:g} Hz, "
                 f"α = {point[1]:g}°", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("panflow")
    ap.add_argument("--duration", type=float, default=4)
    ap.add_argument("--seeds", default="1", help="comma-separated run.seed values")
    ap.add_argument("--stiffness", default=",".join(f"{k:g}" for k in DEFAULT_STIFFNESS))
    ap.add_argument("--extra", default="",
                    help="further DEM runs as seed:stiffness,... (their seeds also run "
                         "event-driven)")
    ap.add_argument("--point", default="25.5/144",
                    help="f/alpha, or several f/alpha,... (then no figure)")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--out", default="/tmp/panflow-dem-stiffness")
    ap.add_argument("--csv", default="docs/data/dem_stiffness.csv")
    ap.add_argument("--figure", default="docs/images/dem_stiffness.png")
    args = ap.parse_args()
    points = [tuple(float(x) for x in p.split("/")) for p in args.point.split(",")]
    seeds = [int(s) for s in args.seeds.split(",")]
    stiffness = [float(k) for k in args.stiffness.split(",")]
    extra = [(int(e.split(":")[0]), float(e.split(":")[1])) for e in args.extra.split(",") if e]
    all_seeds = seeds + sorted({s for s, _ in extra} - set(seeds))
    jobs = [(m, k, s, p) for p in points
            for m, k, s in [("event-driven", 0.0, s) for s in all_seeds] +
            [("dem", k, s) for s in seeds for k in stiffness] + [("dem", k, s) for s, k in extra]]
    rows = run_all(lambda *j: run(args.panflow, *j, args.duration, args.out), jobs, args.jobs)
    extra_arg = f" --extra {args.extra}" if args.extra else ""
    write_table(args.csv,
                [f"bench/dem_stiffness.py {args.panflow} --duration {args.duration:g} "
                 f"--seeds {args.seeds} --stiffness {args.stiffness}{extra_arg} "
                 f"--point {args.point}: default scene, averages after 2 s of drive",
                 "stiffness in N/m, time_step and contact_time in s, omega in rad/s "
                 "(period-averaged, +- block-average standard errors), overlap in sigma"],
                COLUMNS, rows)
    if len(points) == 1:
        figure(rows, args.figure, points[0])
    for r in rows:
        print(r["frequency"], r["alpha_deg"], r["method"], r["stiffness"], "seed", r["seed"],
              r["status"],
              *(f"{k}={r[k]:.4g}" for k in ("time_step", "omega_t", "omega_t_se", "omega_r",
                                            "omega_r_se", "max_overlap_sigma", "wall_seconds")
                if k in r and r[k] != ""), r.get("failure", "")[:160])


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""What brings the gas state into 30-48 Hz? Runs the default scene with one
model setting changed at a time (lid height, open top, epsilon, epsilon_b,
the low-speed branch of e(v), the TC time, A_c) at a few state points, and
writes per run the far-above fraction, the height profile (mean, 90th
percentile, fraction above half the lid height), the granular temperature
and the period-averaged omega_t, omega_r (docs/model-choices.md, "The gas
state").

    /usr/bin/python3 bench/gas_study.py PANFLOW [--duration 3] [--jobs 2]
        [--out /tmp/panflow-gas-study] [--csv docs/data/gas_study.csv]
        [--figure docs/images/gas_study.png] [--only LABEL,...]

A run already made (its summary.toml in --out) is read, not run again.
Needs numpy and matplotlib (Debian's /usr/bin/python3 after scripts/setup)
and the panflow Python package (python/, found next to this script).
"""
import argparse
import math
import os
import sys
import tomllib

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import panflow  # noqa: E402
from study_runs import run_all, simulate_once, write_table  # noqa: E402

SIGMA = 11.5e-3
# One change at a time from the default scene (label, --set values).
SETTINGS = [
    ("default", []),
    ("lid 40 sigma", ["physics.lid_height=40 sigma"]),
    ("lid 80 sigma", ["physics.lid_height=80 sigma"]),
    ("open top", ["physics.lid=false"]),
    ("epsilon 0.8", ["physics.restitution=0.8"]),
    ("epsilon 0.9", ["physics.restitution=0.9"]),
    ("epsilon_b 0.9", ["physics.bottom_restitution=0.9"]),
    ("epsilon_b 0.95", ["physics.bottom_restitution=0.95"]),
    ("constant e", ["physics.velocity_dependent_restitution=false"]),
    ("tc 1e-5", ["physics.tc_time=1e-5"]),
    ("tc 5e-5", ["physics.tc_time=5e-5"]),
    ("A_c 1 sigma", ["physics.orbit_radius=1 sigma"]),
]
POINTS = [(30, 0), (40, 0), (48, 0), (30, 144), (40, 144), (48, 144)]


def slug(text):
    return "".join(c if c.isalnum() else "_" for c in text)


def height_profile(path, alpha_deg, orbit_radius, tilt_deg, bed_depth, lid_height, after):
    """Centre heights above the bottom plane n(t).x = A_c sin(gamma) cos(alpha) of
    every frame after drive time `after`: mean, 90th percentile, fraction above 2 H
    and above half the lid height (in sigma and fractions)."""
    s = panflow.read_snapshots(path)
    gamma, alpha = math.radians(tilt_deg), math.radians(alpha_deg)
    d = orbit_radius * math.sin(gamma) * math.cos(alpha)
    heights = []
    for k in np.nonzero(s.drive_time >= after)[0]:
        phi = s.pan_phase[k] - alpha
        n = np.array([math.sin(gamma) * math.cos(phi), math.sin(gamma) * math.sin(phi),
                      math.cos(gamma)])
        heights.append(s.position[k] @ n - d)
    h = np.concatenate(heights) / SIGMA
    half_lid = lid_height / SIGMA / 2 if lid_height else 10.0
    return {"height_mean": h.mean(), "height_p90": np.percentile(h, 90),
            "height_p99": np.percentile(h, 99), "far_2H": np.mean(h > 2 * bed_depth / SIGMA),
            "above_half_lid": np.mean(h > half_lid)}


def run(binary, label, extra, f, alpha, duration, out_root):
    out = os.path.join(out_root, f"{slug(label)}_f{f}_a{alpha}")
    sm, _ = simulate_once(binary, out, duration,
                          [f"drive.frequency={f}", f"drive.phase_shift_deg={alpha}",
                           "output.measures=false", "output.snapshot_stride=10", *extra])
    with open(os.path.join(out, "scene.resolved.toml"), "rb") as fh:
        scene = tomllib.load(fh)
    row = {"setting": label, "frequency": f, "alpha_deg": alpha, "status": sm["status"],
           "regime": sm.get("classification", {}).get("regime", "")}
    if sm["status"] != "completed":
        row["failure"] = sm.get("failure", "")
        return row
    m = sm["measures"]
    ph = scene["physics"]
    n, radius = ph["particles"], ph["pan_radius"]
    bed_depth = n * SIGMA**3 / (6 * radius**2 * 0.58)
    lid = ph["lid_height"] if ph["lid"] else None
    row.update(height_profile(os.path.join(out, "snapshots.pfs"), alpha, ph["orbit_radius"],
                              ph["tilt_deg"], bed_depth, lid, duration / 2))
    row.update({"far_fraction": m["far_fraction"], "temperature_over_g_sigma":
                m["granular_temperature"] / (9.81 * SIGMA), "omega_t": m["omega_t_period"],
                "omega_r": m["omega_r_period"], "wall_seconds": sm["wall_time"]})
    return row


COLUMNS = ["setting", "frequency", "alpha_deg", "status", "regime", "far_fraction", "far_2H",
           "above_half_lid", "height_mean", "height_p90", "height_p99",
           "temperature_over_g_sigma", "omega_t", "omega_r", "wall_seconds", "failure"]


def figure(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), sharey=False)
    labels = [s for s, _ in SETTINGS]
    x = np.arange(len(labels))
    width = 0.13
    for j, (f, a) in enumerate(POINTS):
        pick = {r["setting"]: r for r in rows if r["frequency"] == f and r["alpha_deg"] == a
                and r["status"] == "completed"}
        for ax, key in zip(axes, ["height_p90", "far_fraction", "temperature_over_g_sigma"]):
            y = [pick[l][key] if l in pick else np.nan for l in labels]
            ax.bar(x + (j - 2.5) * width, y, width, label=f"{f} Hz, {a}°")
    axes[0].set_ylabel("90th percentile of the centre height [σ]")
    axes[1].set_ylabel("far-above fraction (centre > 2 H)")
    axes[1].axhline(0.2, color="k", lw=0.8, ls="--")
    axes[1].text(0.2, 0.21, "gas threshold 0.2", fontsize=8)
    axes[2].set_ylabel("granular temperature / (g σ)")
    axes[2].set_yscale("log")
    for ax in axes:
        ax.set_xticks(x)
        ax.set_xticklabels(labels, rotation=60, ha="right", fontsize=8)
    axes[0].legend(fontsize=7, ncol=2)
    fig.suptitle("The gas state: one model setting changed at a time from the default scene "
                 "(N = 2175, lid 20σ)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("panflow")
    ap.add_argument("--duration", type=float, default=3)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="/tmp/panflow-gas-study")
    ap.add_argument("--csv", default="docs/data/gas_study.csv")
    ap.add_argument("--figure", default="docs/images/gas_study.png")
    ap.add_argument("--only", default="", help="comma-separated setting labels")
    ap.add_argument("--points", default="", help="f/alpha,... (default: 30, 40, 48 Hz at 0 and 144 deg)")
    args = ap.parse_args()
    if args.points:
        POINTS[:] = [tuple(float(x) for x in p.split("/")) for p in args.points.split(",")]
    only = set(args.only.split(",")) if args.only else None
    jobs = [(label, extra, f, a) for label, extra in SETTINGS if not only or label in only
            for f, a in POINTS]
    rows = run_all(lambda *j: run(args.panflow, *j, args.duration, args.out), jobs, args.jobs)
    write_table(args.csv,
                [f"bench/gas_study.py {args.panflow}: {args.duration} s of drive per run, "
                 "averages over its second half, seed 1",
                 "heights in sigma above the bottom plane; temperature in units of g sigma; "
                 "omega in rad/s (period-averaged)"], COLUMNS, rows)
    figure(rows, args.figure)
    for r in rows:
        print(r["setting"], r["frequency"], r["alpha_deg"], r["status"], r["regime"],
              *(f"{k}={r[k]:.3g}" for k in ("far_fraction", "height_mean", "height_p90",
                                            "temperature_over_g_sigma", "omega_r") if k in r))


if __name__ == "__main__":
    main()

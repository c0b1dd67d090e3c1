#!/usr/bin/env python3
"""Runs two panflow binaries (an older engine and this one) on the same state
points and seeds and prints, per point, the period-averaged omega_t, omega_r,
the bed height (com_height) and the regime of each, with the difference in
combined standard errors (docs/benchmarks.md, "Exactness").

    bench/compare_engines.py OLD_PANFLOW NEW_PANFLOW [--seeds 1,2] [--jobs 2]
        [--points 25.5/144,27/0,10/144] [--duration 4] [--out DIR]
        [--new-set KEY=VALUE]...   (an approximation on the new runs only)
"""
import argparse
import concurrent.futures
import math
import os
import subprocess
import sys
import tomllib


def run(binary, f, alpha, seed, duration, out, extra=()):
    summary = os.path.join(out, "summary.toml")
    if os.path.exists(summary):  # done before (same folder = same binary and point)
        with open(summary, "rb") as fh:
            done = tomllib.load(fh)
        if done.get("status") in ("completed", "failed"):
            return done
    os.makedirs(out, exist_ok=True)
    cmd = [binary, "simulate", "-q", "--duration", str(duration), "--out", out,
           "--set", f"drive.frequency={f}", "--set", f"drive.phase_shift_deg={alpha}",
           "--set", f"run.seed={seed}", "--set", "output.snapshots=false"]
    for kv in extra:
        cmd += ["--set", kv]
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(summary, "rb") as fh:  # a failed run still writes its summary
        return tomllib.load(fh)


def errors_of(path):
    """The '+- x' standard errors that summary.toml keeps in its comments."""
    errs = {}
    for line in open(path):
        if "=" in line and "+-" in line:
            key = line.split("=")[0].strip()
            try:
                errs[key] = float(line.split("+-")[1].split()[0].rstrip(","))
            except ValueError:
                pass
    return errs


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--seeds", default="1,2")
    ap.add_argument("--points", default="25.5/144,27/0,10/144")
    ap.add_argument("--duration", type=float, default=4)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="/tmp/panflow-compare")
    ap.add_argument("--new-set", action="append", default=[],
                    help="KEY=VALUE applied to the new runs only (e.g. an approximation)")
    ap.add_argument("--old-tag", default="old", help="folder prefix of the old runs (reused if complete)")
    ap.add_argument("--new-tag", default="new", help="folder prefix of the new runs (reused if complete)")
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
    points = [tuple(float(x) for x in p.split("/")) for p in a.points.split(",")]
    jobs, started = {}, {}
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        for f, alpha in points:
            for seed in seeds:
                for tag, binary in (("old", a.old), ("new", a.new)):
                    prefix = a.old_tag if tag == "old" else a.new_tag
                    out = os.path.join(a.out, f"{prefix}_f{f:g}_a{alpha:g}_s{seed}")
                    if out in started:  # the same run twice (--old-tag = --new-tag)
                        jobs[(f, alpha, seed, tag)] = started[out]
                        continue
                    started[out] = jobs[(f, alpha, seed, tag)] = (
                        pool.submit(run, binary, f, alpha, seed, a.duration, out,
                                    a.new_set if tag == "new" else ()), out)
    keys = [("omega_t_period", "omega_t [rad/s]"), ("omega_r_period", "omega_r [rad/s]"),
            ("com_height", "bed height [m]")]
    print("| f [Hz] / alpha [deg] | seed | quantity | old | new | difference / combined SE |")
    print("|---|---:|---|---:|---:|---:|")
    worst = 0.0
    for f, alpha in points:
        for seed in seeds:
            res = {}
            for tag in ("old", "new"):
                fut, out = jobs[(f, alpha, seed, tag)]
                res[tag] = (fut.result(), errors_of(os.path.join(out, "summary.toml")))
            failed = [t for t in ("old", "new") if res[t][0].get("status") != "completed"]
            if failed:
                for t in failed:
                    print(f"| {f:g} / {alpha:g} | {seed} | {t} run failed | "
                          f"{res[t][0].get('failure', '')[:120]} | | |")
                continue
            for key, label in keys:
                vals = [res[t][0]["measures"][key] for t in ("old", "new")]
                ses = [res[t][1].get(key, float("nan")) for t in ("old", "new")]
                z = abs(vals[0] - vals[1]) / math.hypot(*ses)
                worst = max(worst, z)
                print(f"| {f:g} / {alpha:g} | {seed} | {label} | {vals[0]:.4g} ± {ses[0]:.2g} | "
                      f"{vals[1]:.4g} ± {ses[1]:.2g} | {z:.2f} |")
            regimes = [res[t][0]["classification"]["regime"] for t in ("old", "new")]
            print(f"| {f:g} / {alpha:g} | {seed} | regime | {regimes[0]} | {regimes[1]} | "
                  f"{'same' if regimes[0] == regimes[1] else 'DIFFERENT'} |")
            cost = [res[t][0]["wall_seconds_per_simulated_second"] for t in ("old", "new")]
            print(f"| {f:g} / {alpha:g} | {seed} | wall s per simulated s | {cost[0]:.3g} | "
                  f"{cost[1]:.3g} | old / new = {cost[0] / cost[1]:.2f} |")
    print(f"\nlargest difference: {worst:.2f} combined standard errors")
    # Seeds as replicas: the mean over seeds of each engine, with the standard
    # error from the spread between seeds (block errors of one run understate
    # the spread of a chaotic trajectory, docs/sweep.md).
    if len(seeds) > 1:
        print("\n| f [Hz] / alpha [deg] | quantity | old: mean over seeds | new: mean over seeds | "
              "difference / combined SE of the means |")
        print("|---|---|---:|---:|---:|")
        for f, alpha in points:
            for key, label in keys:
                stats = []
                for tag in ("old", "new"):
                    runs = [jobs[(f, alpha, s, tag)][0].result() for s in seeds]
                    xs = [r["measures"][key] for r in runs if r.get("status") == "completed"]
                    if len(xs) < 2:
                        stats.append((float("nan"), float("nan")))
                        continue
                    m = sum(xs) / len(xs)
                    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1))
                    stats.append((m, sd / math.sqrt(len(xs))))
                z = abs(stats[0][0] - stats[1][0]) / math.hypot(stats[0][1], stats[1][1])
                print(f"| {f:g} / {alpha:g} | {label} | {stats[0][0]:.4g} ± {stats[0][1]:.2g} | "
                      f"{stats[1][0]:.4g} ± {stats[1][1]:.2g} | {z:.2f} |")
            n_ok = [sum(jobs[(f, alpha, s, t)][0].result().get("status") == "completed"
                        for s in seeds) for t in ("old", "new")]
            print(f"| {f:g} / {alpha:g} | completed runs | {n_ok[0]} of {len(seeds)} | "
                  f"{n_ok[1]} of {len(seeds)} | |")


if __name__ == "__main__":
    sys.exit(main())

"""What the study scripts of bench/ share: one `panflow simulate` per run into
its own folder (read back, not run again, when its summary.toml is there), a
pool that runs a list of them, and the CSV table they write (comment lines
naming the command, then the rows, floats to 4 significant digits)."""
import concurrent.futures
import csv
import os
import subprocess
import tomllib


def simulate_once(binary, out, duration, settings):
    """Runs `binary simulate` with `--set` for each of `settings` into `out`
    unless its summary.toml exists; returns (summary as a dict, its text)."""
    summary = os.path.join(out, "summary.toml")
    if not os.path.exists(summary):
        os.makedirs(out, exist_ok=True)
        cmd = [binary, "simulate", "-q", "--duration", str(duration), "--out", out]
        for kv in settings:
            cmd += ["--set", kv]
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(summary, "rb") as fh:
        text = fh.read().decode()
    return tomllib.loads(text), text


def run_all(run, jobs, workers):
    """run(*job) for every job, `workers` at a time, results in job order."""
    with concurrent.futures.ThreadPoolExecutor(workers) as pool:
        return list(pool.map(lambda job: run(*job), jobs))


def write_table(path, comments, columns, rows):
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    with open(path, "w", newline="") as fh:
        for line in comments:
            fh.write(f"# {line}\n")
        w = csv.DictWriter(fh, columns, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in r.items()})

"""Shared fixtures: a small run of panflow (snapshots.pfs and its CSVs),
made once per test session. PANFLOW names the binary (scripts/test sets it);
the default is the release build of this checkout."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))  # the package in place, as a user may use it

PANFLOW = Path(os.environ.get("PANFLOW", ROOT / "build/release/src/app/panflow"))

# 150 particles, 0.05 s settle + 0.06 s drive, every snapshot (1 ms) kept.
SMALL_RUN = ["--duration", "0.06", "--set", "physics.particles=150", "--set",
             "run.settle_time=0.05", "--set", "output.snapshot_stride=1", "-q"]


def panflow(*args, check=True):
    """Runs panflow; returns the CompletedProcess (text output)."""
    result = subprocess.run([str(PANFLOW), *map(str, args)], capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"panflow {' '.join(map(str, args))} failed ({result.returncode}):\n"
                             f"{result.stderr}")
    return result


@pytest.fixture(scope="session")
def run_dir(tmp_path_factory):
    if not PANFLOW.exists():
        pytest.fail(f"panflow binary {PANFLOW} not found: build it first (or set PANFLOW)")
    out = tmp_path_factory.mktemp("run")
    panflow("simulate", *SMALL_RUN, "--out", out)
    return out


@pytest.fixture(scope="session")
def pfs(run_dir):
    return run_dir / "snapshots.pfs"

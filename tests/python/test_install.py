"""`cmake --install` puts panflow in bin/ and the scenes and the Python
package in share/panflow/, and what it installs works from there."""

import os
import shutil
import subprocess
import sys

import pytest

from conftest import PANFLOW, ROOT


def test_install_tree(tmp_path):
    cmake = shutil.which("cmake")
    build = PANFLOW.parents[2]  # build/<preset>/src/app/panflow
    if cmake is None or not (build / "cmake_install.cmake").exists():
        pytest.skip("no cmake build tree to install from")
    subprocess.run([cmake, "--install", str(build), "--prefix", str(tmp_path)], check=True,
                   capture_output=True)
    exe = tmp_path / "bin/panflow"
    version = subprocess.run([str(exe), "--version"], capture_output=True, text=True, check=True)
    assert version.stdout.startswith("panflow ")
    share = tmp_path / "share/panflow"
    scenes = sorted(p.name for p in (share / "scenes").glob("*.toml"))
    assert scenes == sorted(p.name for p in (ROOT / "scenes").glob("*.toml"))
    # A scene that inherits (base = "default.toml") resolves from the installed folder.
    out = tmp_path / "run"
    subprocess.run([str(exe), "simulate", str(share / "scenes/low_8hz.toml"), "--duration", "0.01",
                    "--set", "physics.particles=50", "--set", "run.settle_time=0.01", "--out",
                    str(out), "-q"], check=True, capture_output=True)
    env = dict(os.environ, PYTHONPATH=str(share / "python"))
    check = subprocess.run(
        [sys.executable, "-c",
         "import panflow, sys; s = panflow.read_snapshots(sys.argv[1]); "
         "print(panflow.__file__, len(s), s.header.frequency)", str(out / "snapshots.pfs")],
        env=env, capture_output=True, text=True, check=True, cwd=tmp_path)
    path, frames, frequency = check.stdout.split()
    assert path.startswith(str(share / "python/panflow"))
    assert int(frames) > 0 and float(frequency) == 8

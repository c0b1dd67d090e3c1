"""panflow export and output.trajectory, read back by the tools users open
them with: ASE (extended XYZ), VTK (the .pvd and each .vtp) and LAMMPS
(read_dump). The reference values come from the .pfs through the Python
reader."""

import math
import shutil
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import panflow as pf
from conftest import SMALL_RUN, panflow


@pytest.fixture(scope="session")
def snapshots(pfs):
    return pf.read_snapshots(pfs)


def test_extxyz_read_by_ase(pfs, snapshots, tmp_path):
    ase_io = pytest.importorskip("ase.io")
    panflow("export", pfs, "--format", "extxyz", "--frames", "::4", "--out", tmp_path, "-q")
    frames = ase_io.read(tmp_path / "snapshots.extxyz", index=":")
    indices = range(0, len(snapshots), 4)
    assert len(frames) == len(indices)
    for atoms, k in zip(frames, indices):
        assert atoms.info["frame"] == k
        assert atoms.info["Time"] == snapshots.time[k]
        assert atoms.info["drive_time"] == snapshots.drive_time[k]
        np.testing.assert_array_equal(atoms.positions, snapshots.position[k])
        np.testing.assert_array_equal(atoms.arrays["velo"], snapshots.velocity[k])
        np.testing.assert_array_equal(atoms.arrays["spin"], snapshots.spin[k])
        np.testing.assert_array_equal(atoms.arrays["id"], np.arange(1, len(atoms) + 1))
        assert np.all(atoms.arrays["radius"] == snapshots.header.sigma / 2)


def _pan_centre_and_normal(h, drive_time):
    # M1, written out here independently of the C++: C orbits, n precesses
    # behind by alpha; before the drive the pan rests in its pose at 0.
    wt = 2 * math.pi * h.frequency * max(drive_time, 0.0)
    phi = wt - h.phase_shift
    centre = h.orbit_radius * np.array([math.cos(wt), math.sin(wt), 0.0])
    normal = np.array([math.sin(h.tilt) * math.cos(phi), math.sin(h.tilt) * math.sin(phi),
                       math.cos(h.tilt)])
    return centre, normal


def test_vtk_series_read_by_vtk(pfs, snapshots, tmp_path):
    vtk = pytest.importorskip("vtkmodules.all")
    from vtkmodules.util.numpy_support import vtk_to_numpy

    panflow("export", pfs, "--format", "vtk", "--frames", "10::25", "--out", tmp_path, "-q")
    # The collection through VTK's own XML parser.
    parser = vtk.vtkXMLDataParser()
    parser.SetFileName(str(tmp_path / "snapshots.pvd"))
    assert parser.Parse() == 1
    collection = parser.GetRootElement().FindNestedElementWithName("Collection")
    datasets = [collection.GetNestedElement(i) for i in range(collection.GetNumberOfNestedElements())]
    indices = list(range(10, len(snapshots), 25))
    assert len(datasets) == 2 * len(indices)
    h = snapshots.header
    for j, k in enumerate(indices):
        particles, pan = datasets[2 * j], datasets[2 * j + 1]
        assert float(particles.GetAttribute("timestep")) == snapshots.time[k]
        assert particles.GetAttribute("part") == "0" and pan.GetAttribute("part") == "1"

        reader = vtk.vtkXMLPolyDataReader()
        reader.SetFileName(str(tmp_path / particles.GetAttribute("file")))
        reader.Update()
        poly = reader.GetOutput()
        assert poly.GetNumberOfPoints() == h.particle_count == poly.GetNumberOfVerts()
        np.testing.assert_array_equal(vtk_to_numpy(poly.GetPoints().GetData()), snapshots.position[k])
        point_data = poly.GetPointData()
        np.testing.assert_array_equal(vtk_to_numpy(point_data.GetArray("velocity")),
                                      snapshots.velocity[k])
        np.testing.assert_array_equal(vtk_to_numpy(point_data.GetArray("spin")), snapshots.spin[k])
        assert np.all(vtk_to_numpy(point_data.GetArray("radius")) == h.sigma / 2)
        assert poly.GetFieldData().GetArray("drive_time").GetValue(0) == snapshots.drive_time[k]

        reader = vtk.vtkXMLPolyDataReader()
        reader.SetFileName(str(tmp_path / pan.GetAttribute("file")))
        reader.Update()
        mesh = reader.GetOutput()
        part = vtk_to_numpy(mesh.GetCellData().GetArray("part"))
        assert sorted(set(part)) == [0, 1, 2]  # bottom, side wall, lid
        points = vtk_to_numpy(mesh.GetPoints().GetData())
        bottom_cell = mesh.GetCell(int(np.flatnonzero(part == 0)[0]))
        ids = [bottom_cell.GetPointId(i) for i in range(bottom_cell.GetNumberOfPoints())]
        bottom = points[ids]
        centre, normal = _pan_centre_and_normal(h, snapshots.drive_time[k])
        # The disc: radius R about C, in the plane through C normal to n ...
        np.testing.assert_allclose(np.linalg.norm(bottom - centre, axis=1), h.pan_radius, rtol=1e-12)
        np.testing.assert_allclose((bottom - centre) @ normal, 0, atol=1e-15)
        # ... so its own normal is tilted by gamma from the vertical.
        fitted = np.cross(bottom[len(ids) // 4] - bottom[0], bottom[len(ids) // 2] - bottom[0])
        fitted /= np.linalg.norm(fitted)
        assert math.degrees(math.acos(fitted[2])) == pytest.approx(math.degrees(h.tilt), rel=1e-9)


@pytest.mark.slow
def test_lammps_dump_read_by_read_dump(pfs, snapshots, tmp_path):
    lmp = shutil.which("lmp")
    if lmp is None:
        pytest.skip("LAMMPS (lmp) not installed")
    panflow("export", pfs, "--format", "lammps", "--frames", "-3:", "--out", tmp_path, "-q")
    last = len(snapshots) - 1
    script = tmp_path / "in.read"
    script.write_text(f"""units si
atom_style sphere
boundary f f f
region everywhere block -1 1 -1 1 -1 1
create_box 1 everywhere
read_dump snapshots.lammpstrj {last} x y z vx vy vz box yes add yes
write_dump all custom back.dump id x y z vx vy vz modify sort id format float %.17g
""")
    result = subprocess.run([lmp, "-in", script.name, "-log", "none", "-screen", "none"],
                            cwd=tmp_path, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    lines = (tmp_path / "back.dump").read_text().splitlines()
    assert int(lines[lines.index("ITEM: NUMBER OF ATOMS") + 1]) == snapshots.header.particle_count
    start = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
    atoms = np.array([[float(v) for v in line.split()] for line in lines[start:]])
    np.testing.assert_array_equal(atoms[:, 0], np.arange(1, snapshots.header.particle_count + 1))
    np.testing.assert_array_equal(atoms[:, 1:4], snapshots.position[last])
    np.testing.assert_array_equal(atoms[:, 4:7], snapshots.velocity[last])


def test_export_refuses_bad_input(pfs, tmp_path):
    r = panflow("export", pfs, "--format", "xyz", "--out", tmp_path, check=False)
    assert r.returncode == 1 and '"xyz" is not a format (valid: extxyz, lammps, vtk)' in r.stderr
    r = panflow("export", pfs, "--format", "vtk", "--frames", "5:2", "--out", tmp_path, check=False)
    assert r.returncode == 1 and '"5:2" selects no frame' in r.stderr
    r = panflow("export", pfs, "--format", "vtk", "--frames", "::0", "--out", tmp_path, check=False)
    assert r.returncode == 1 and "STEP must be at least 1" in r.stderr
    cut = tmp_path / "cut.pfs"
    cut.write_bytes(pfs.read_bytes()[:-7])
    r = panflow("export", cut, "--format", "extxyz", "--out", tmp_path, check=False)
    assert r.returncode == 1 and f"snapshot file {cut}: truncated" in r.stderr
    assert not list(tmp_path.glob("cut.extxyz*")) and not (tmp_path / "snapshots.pvd").exists()
    header = pf.read_snapshots(pfs).header
    if header.version >= 2:  # a damaged frame: the export stops there, leaving nothing
        damaged = bytearray(pfs.read_bytes())
        damaged[header.header_size + 3 * header.frame_size + 100] ^= 0x10
        bad = tmp_path / "bad.pfs"
        bad.write_bytes(bytes(damaged))
        r = panflow("export", bad, "--format", "vtk", "--out", tmp_path, check=False)
        assert r.returncode == 1 and f"snapshot file {bad}: frame 3: checksum mismatch" in r.stderr
        assert not (tmp_path / "bad.pvd").exists() and not (tmp_path / "bad").exists()
        assert not list(tmp_path.glob("bad.tmp.*"))


def test_run_writes_the_trajectory_itself(tmp_path, pfs):
    panflow("simulate", *SMALL_RUN, "--set", 'output.trajectory="extxyz"', "--set",
            "output.snapshot_stride=5", "--out", tmp_path)
    s = pf.read_snapshots(tmp_path / "snapshots.pfs")
    ase_io = pytest.importorskip("ase.io")
    frames = ase_io.read(tmp_path / "trajectory.extxyz", index=":")
    assert len(frames) == len(s) > 10
    np.testing.assert_array_equal(frames[-1].positions, s.position[-1])
    assert frames[-1].info["panflow"].startswith("panflow ")
    assert "scene: fnv1a64:" in frames[-1].info["panflow"]
    bad = panflow("simulate", *SMALL_RUN, "--set", 'output.trajectory="pdb"', "--out", tmp_path,
                  check=False)
    assert bad.returncode == 1
    assert 'output.trajectory = "pdb" is not valid: must be one of "none", "extxyz", "lammps", "vtk"' \
        in bad.stderr

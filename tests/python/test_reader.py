"""The Python reader (python/panflow) against files panflow wrote."""

import shutil
import struct
import tomllib
import zlib

import numpy as np
import pytest

import panflow


def test_header_matches_the_resolved_scene(run_dir, pfs):
    s = panflow.read_snapshots(pfs)
    resolved = (run_dir / "scene.resolved.toml").read_text()
    assert s.header.scene_text == resolved
    scene = tomllib.loads(resolved)
    assert s.header.particle_count == scene["physics"]["particles"] == 150
    assert s.header.frequency == scene["drive"]["frequency"]
    assert s.header.tilt == pytest.approx(np.radians(scene["physics"]["tilt_deg"]), rel=1e-12)
    assert s.header.sigma == pytest.approx(0.0115, rel=1e-12)


def test_frames_match_measures_csv(run_dir, pfs):
    # measures.csv has a row per snapshot; with stride 1 every snapshot is a frame.
    s = panflow.read_snapshots(pfs)
    measures = panflow.read_measures(run_dir / "measures.csv")
    assert len(s) == len(measures) > 50
    np.testing.assert_array_equal(s.time, measures["time"].to_numpy())
    np.testing.assert_array_equal(s.drive_time, measures["drive_time"].to_numpy())
    np.testing.assert_allclose(s.pan_phase, measures["pan_phase"].to_numpy(), rtol=0, atol=0)


def test_particles_stay_in_the_pan(pfs):
    # M1: every centre is sigma/2 inside the side wall (R around the tilted
    # axis through C); the axis is within A_c + H sin(gamma) of the z axis.
    s = panflow.read_snapshots(pfs)
    h = s.header
    rho = np.hypot(s.position[..., 0], s.position[..., 1])
    lid = tomllib.loads(h.scene_text)["physics"]["lid_height"]
    reach = h.pan_radius - h.sigma / 2 + h.orbit_radius + lid * np.sin(h.tilt)
    assert rho.max() < reach
    assert np.isfinite(s.velocity).all() and np.abs(s.spin).max() > 0


def _convert(src, dst, to_version):
    """Rewrites a snapshot file in another format version, from the layout of
    docs/snapshot-format.md: version 2 = version 1 plus a CRC-32 after the
    header text and after every frame; version 3 = version 2 plus the end
    record (b"PEND", the frame count as u64, a CRC-32 of those 12 bytes)."""
    data = src.read_bytes()
    version, header_size = struct.unpack_from("<II", data, 8)
    n = struct.unpack_from("<Q", data, 16)[0]
    text_end = 88 + struct.unpack_from("<I", data, 84)[0]
    frame_v1 = 36 + 72 * n
    frame_size = frame_v1 + (4 if version >= 2 else 0)
    body = len(data) - header_size - (16 if version >= 3 else 0)
    crc = 4 if to_version >= 2 else 0
    header = bytearray(data[:text_end])
    struct.pack_into("<II", header, 8, to_version, text_end + crc)
    out = bytearray(header)
    if crc:
        out += struct.pack("<I", zlib.crc32(header))
    count = body // frame_size
    for k in range(count):
        frame = data[header_size + k * frame_size: header_size + k * frame_size + frame_v1]
        out += frame + (struct.pack("<I", zlib.crc32(frame)) if crc else b"")
    if to_version >= 3:
        end = b"PEND" + struct.pack("<Q", count)
        out += end + struct.pack("<I", zlib.crc32(end))
    dst.write_bytes(bytes(out))


def test_all_versions_read_the_same_and_a_damaged_frame_is_caught(pfs, tmp_path):
    written = panflow.read_snapshots(pfs)
    assert written.header.version == 3
    for other in (1, 2):
        _convert(pfs, tmp_path / f"v{other}.pfs", other)
        converted = panflow.read_snapshots(tmp_path / f"v{other}.pfs")
        assert converted.header.version == other and len(converted) == len(written)
        assert converted.header.scene_text == written.header.scene_text
        for name in ("time", "drive_time", "pan_phase", "position", "velocity", "spin"):
            np.testing.assert_array_equal(getattr(converted, name), getattr(written, name))
    # Converting back gives the written file byte for byte: the layout above is the file's.
    _convert(tmp_path / "v1.pfs", tmp_path / "v3.pfs", 3)
    assert (tmp_path / "v3.pfs").read_bytes() == pfs.read_bytes()
    written.verify()  # every stored checksum matches zlib's CRC-32 of its bytes
    # One flipped bit inside frame 3's positions.
    damaged = bytearray(pfs.read_bytes())
    offset = written.header.header_size + 3 * written.header.frame_size + 36 + 8
    damaged[offset] ^= 0x01
    (tmp_path / "bad.pfs").write_bytes(bytes(damaged))
    bad = panflow.read_snapshots(tmp_path / "bad.pfs")
    bad.frame(2)  # its neighbours are intact
    with pytest.raises(panflow.SnapshotError, match=r"bad\.pfs: frame 3: checksum mismatch"):
        bad.frame(3)
    # A damaged header is caught when the file is opened.
    damaged = bytearray(pfs.read_bytes())
    damaged[30] ^= 0x01  # inside sigma
    (tmp_path / "bad_header.pfs").write_bytes(bytes(damaged))
    with pytest.raises(panflow.SnapshotError, match="header checksum mismatch"):
        panflow.read_snapshots(tmp_path / "bad_header.pfs")
    # A damaged end record is caught when the file is opened.
    damaged = bytearray(pfs.read_bytes())
    damaged[-10] ^= 0x01  # inside the frame count
    (tmp_path / "bad_end.pfs").write_bytes(bytes(damaged))
    with pytest.raises(panflow.SnapshotError, match="end record checksum mismatch"):
        panflow.read_snapshots(tmp_path / "bad_end.pfs")


def test_refuses_a_truncated_file(pfs, tmp_path):
    data = pfs.read_bytes()
    h = panflow.read_snapshots(pfs).header
    frames = (len(data) - h.header_size - 16) // h.frame_size
    cut = tmp_path / "cut.pfs"
    cut.write_bytes(data[:-100])
    with pytest.raises(panflow.SnapshotError, match=r"cut\.pfs: truncated: last frame is incomplete"):
        panflow.read_snapshots(cut)
    # Cut exactly at a frame boundary: whole frames, no end record.
    for dropped in (0, 1, 2):
        cut.write_bytes(data[: len(data) - 16 - dropped * h.frame_size])
        kept = frames - dropped
        with pytest.raises(panflow.SnapshotError,
                           match=rf"truncated: no end record after {kept} complete frames"):
            panflow.read_snapshots(cut)
    cut.write_bytes(data[:60])
    with pytest.raises(panflow.SnapshotError, match=r"truncated header \(60 bytes\)"):
        panflow.read_snapshots(cut)
    cut.write_bytes(b"PANFLOX1" + data[8:])
    with pytest.raises(panflow.SnapshotError, match="not a panflow snapshot file"):
        panflow.read_snapshots(cut)


def test_summary_and_tables(run_dir):
    summary = panflow.read_summary(run_dir / "summary.toml")
    assert summary["status"] == "completed"
    periods = panflow.read_period_measures(run_dir / "period_measures.csv")
    assert list(periods.columns[:3]) == ["period", "time", "drive_time"]
    # One row per whole pan period of the 0.06 s drive at 25.5 Hz.
    assert len(periods) == int(0.06 * 25.5)


def test_read_table_reads_quoted_and_missing_labels(tmp_path):
    # RFC 4180 as docs/outputs.md gives it: a label with a comma or a quote is
    # quoted (quotes doubled), a missing label is an empty cell; files of
    # earlier versions wrote "-" for a missing one.
    path = tmp_path / "chart.csv"
    path.write_text("# panflow test\n# units: point=, setting=, cost=s/s\n"
                    "point,setting,cost\n"
                    'heap,"DEM, dt = t_c/10",1.5\n'
                    'heap,"say ""hi""",nan\n'
                    "heap,,2\n"
                    "heap,-,3\n")
    table = panflow.read_table(path)
    assert list(table["setting"][:2]) == ["DEM, dt = t_c/10", 'say "hi"']
    assert table["setting"][2:].isna().all()
    assert np.isnan(table["cost"][1]) and table["cost"][3] == 3
    assert table.attrs["units"]["cost"] == "s/s"

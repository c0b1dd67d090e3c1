"""panflow snapshot files (``.pfs``), format versions 1, 2 and 3.

The layout is docs/snapshot-format.md: a header (magic ``PANFLOW1``, version,
sizes, the particle and pan parameters, the resolved scene as TOML text; in
version 2 a CRC-32 of all that), then frames of fixed size back to back (a
``FRAM`` marker, times, event total, positions, velocities and spins of all N
particles; in version 2 a CRC-32 of the frame); from version 3 an end record
(``PEND``, the frame count, a CRC-32) after the last frame, so that a file cut
at a frame boundary is refused. Every frame has the same size,
so the whole body is one numpy structured array, memory mapped: opening a
file of any length reads only its header and the frames' markers and times.

>>> s = read_snapshots("output/default/snapshots.pfs")
>>> s.position.shape          # (frames, N, 3), metres, lab frame
>>> s.frame(-1).velocity      # one frame, checked (v2: its checksum)
"""

from __future__ import annotations

import os
import struct
import tomllib
import zlib
from dataclasses import dataclass

import numpy as np

MAGIC = b"PANFLOW1"
FRAME_MARKER = b"FRAM"
SUPPORTED_VERSIONS = (1, 2, 3)
END_MARKER = b"PEND"
_END_RECORD = struct.Struct("<4sQI")  # 16 bytes: marker, frame count, CRC-32
_FIXED_HEADER = struct.Struct("<8sII Q 7d II")  # 88 bytes, up to text_length


class SnapshotError(ValueError):
    """A file that is not a complete, intact panflow snapshot file."""


@dataclass(frozen=True)
class SnapshotHeader:
    version: int
    particle_count: int
    sigma: float  # particle diameter [m]
    mass: float  # particle mass [kg]
    frequency: float  # drive frequency f [Hz]
    phase_shift: float  # alpha [rad]
    tilt: float  # gamma [rad]
    orbit_radius: float  # A_c [m]
    pan_radius: float  # R [m]
    flags: int
    scene_text: str  # the resolved scene (TOML)
    header_size: int  # offset of the first frame [bytes]
    frame_size: int  # bytes per frame

    @property
    def scene(self) -> dict:
        """The resolved scene the frames were simulated with, parsed."""
        return tomllib.loads(self.scene_text)


@dataclass(frozen=True)
class Frame:
    time: float  # lab time [s]
    drive_time: float  # time since the drive started [s]; < 0: pan at rest
    pan_phase: float  # omega * drive_time modulo 2 pi [rad]
    total_events: int
    position: np.ndarray  # (N, 3) [m]
    velocity: np.ndarray  # (N, 3) [m/s]
    spin: np.ndarray  # (N, 3) [rad/s]


def _frame_dtype(n: int, version: int) -> np.dtype:
    fields = [
        ("marker", "S4"),
        ("time", "<f8"),
        ("drive_time", "<f8"),
        ("pan_phase", "<f8"),
        ("total_events", "<u8"),
        ("position", "<f8", (n, 3)),
        ("velocity", "<f8", (n, 3)),
        ("spin", "<f8", (n, 3)),
    ]
    if version >= 2:
        fields.append(("crc", "<u4"))
    return np.dtype(fields)  # packed: numpy adds no padding without align=True


class Snapshots:
    """The frames of one ``.pfs`` file.

    ``time``, ``drive_time``, ``pan_phase``, ``total_events`` are arrays of
    one value per frame; ``position``, ``velocity``, ``spin`` arrays of shape
    (frames, N, 3), read from disk as they are used. :meth:`frame` returns one
    frame after checking it (version 2: its CRC-32; every component finite),
    :meth:`verify` checks them all. Every problem raises
    :class:`SnapshotError` with a message that starts with the file's path,
    as the C++ reader's do.
    """

    def __init__(self, path: str | os.PathLike):
        self.path = os.fspath(path)
        self.header = self._read_header()
        self._frames = self._map_frames()
        self._check_frame_grid()

    # -- opening --------------------------------------------------------------

    def _fail(self, what: str) -> SnapshotError:
        return SnapshotError(f"snapshot file {self.path}: {what}")

    def _read_header(self) -> SnapshotHeader:
        try:
            st = os.stat(self.path)
        except OSError as e:
            raise self._fail(f"cannot open: {e.strerror}") from None
        if not os.path.isfile(self.path):
            raise self._fail("not a regular file")
        self._size = st.st_size
        with open(self.path, "rb") as f:
            fixed = f.read(_FIXED_HEADER.size)
            if len(fixed) < 8 or fixed[:8] != MAGIC:
                raise self._fail('not a panflow snapshot file (bad magic; expected "PANFLOW1")')
            if len(fixed) < 12:
                raise self._fail(f"truncated header ({self._size} bytes)")
            version = struct.unpack_from("<I", fixed, 8)[0]
            if version not in SUPPORTED_VERSIONS:
                raise self._fail(
                    f"unsupported snapshot format version {version} (supported: versions 1, 2 and 3)"
                )
            if len(fixed) < _FIXED_HEADER.size:
                raise self._fail(f"truncated header ({self._size} bytes)")
            (_, _, header_size, n, sigma, mass, freq, alpha, tilt, orbit, radius, flags,
             text_length) = _FIXED_HEADER.unpack(fixed)
            crc_bytes = 4 if version >= 2 else 0
            expected = _FIXED_HEADER.size + text_length + crc_bytes
            if header_size != expected:
                raise self._fail(
                    f"corrupt header: header size {header_size} does not match text length "
                    f"{text_length} (expected {expected})"
                )
            if flags != 0:
                raise self._fail(f"unsupported header flags {flags} (no version defines flags)")
            if self._size < header_size:
                raise self._fail(
                    f"truncated header ({self._size} bytes, header needs {header_size})"
                )
            text = f.read(text_length)
            if version >= 2:
                (stored,) = struct.unpack("<I", f.read(4))
                computed = zlib.crc32(fixed + text)
                if stored != computed:
                    raise self._fail(
                        f"header checksum mismatch (stored 0x{stored:08x}, computed "
                        f"0x{computed:08x}): the header is damaged"
                    )
            # The last bytes, while the file is open: from version 3 they are the end record.
            self._tail = b""
            if self._size - header_size >= _END_RECORD.size:
                f.seek(self._size - _END_RECORD.size)
                self._tail = f.read(_END_RECORD.size)
        if n < 1:
            raise self._fail(f"corrupt header: particle count {n} must be at least 1")
        for name, value, positive in (("sigma", sigma, True), ("mass", mass, True),
                                      ("pan_radius", radius, True), ("frequency", freq, False),
                                      ("orbit_radius", orbit, False)):
            if not np.isfinite(value) or (value <= 0 if positive else value < 0):
                bound = "> 0" if positive else ">= 0"
                raise self._fail(f"corrupt header: {name} = {value} must be {bound}")
        for name, value in (("phase_shift", alpha), ("tilt", tilt)):
            if not np.isfinite(value):
                raise self._fail(f"corrupt header: {name} = {value} must be finite")
        try:
            scene_text = text.decode("utf-8")
        except UnicodeDecodeError:
            raise self._fail("corrupt header: the scene text is not UTF-8") from None
        frame_size = _frame_dtype(n, version).itemsize
        return SnapshotHeader(version, n, sigma, mass, freq, alpha, tilt, orbit, radius, flags,
                              scene_text, header_size, frame_size)

    def _map_frames(self) -> np.ndarray:
        h = self.header
        body = self._size - h.header_size
        if h.version >= 3:
            body = self._check_end_record(body)
        count, rest = divmod(body, h.frame_size)
        if rest:
            raise self._fail(
                f"truncated: last frame is incomplete ({rest} of {h.frame_size} bytes after "
                f"{count} complete frames); if the file is not truncated, its frames do not "
                f"match the header particle count {h.particle_count}"
            )
        if h.version >= 3 and count != self._end_count:
            raise self._fail(
                f"corrupt end record: it counts {self._end_count} frames, the file holds {count} "
                f"frames of the header particle count {h.particle_count} (the end record or the "
                f"header's particle count is damaged)"
            )
        dtype = _frame_dtype(h.particle_count, h.version)
        if count == 0:
            return np.zeros(0, dtype=dtype)
        return np.memmap(self.path, dtype=dtype, mode="r", offset=h.header_size, shape=(count,))

    def _check_end_record(self, body: int) -> int:
        """Version 3: checks the end record; returns the bytes of the frames."""
        h = self.header
        end = self._tail
        if len(end) != _END_RECORD.size or end[:4] != END_MARKER:
            count, rest = divmod(body, h.frame_size)
            if rest == 0:
                raise self._fail(
                    f"truncated: no end record after {count} complete frames (the file was cut "
                    f"at a frame boundary, or the run that wrote it did not finish)"
                )
            raise self._fail(
                f"truncated: last frame is incomplete ({rest} of {h.frame_size} bytes after "
                f"{count} complete frames, and no end record); if the file is not truncated, "
                f"its frames do not match the header particle count {h.particle_count}"
            )
        _, self._end_count, stored = _END_RECORD.unpack(end)
        computed = zlib.crc32(end[:12])
        if stored != computed:
            raise self._fail(
                f"end record checksum mismatch (stored 0x{stored:08x}, computed "
                f"0x{computed:08x}): the end of the file is damaged"
            )
        return body - _END_RECORD.size

    def _check_frame_grid(self) -> None:
        markers = self._frames["marker"]
        bad = np.flatnonzero(markers != FRAME_MARKER)
        if bad.size:
            raise self._fail(
                f"frame {bad[0]}: bad frame marker (file corrupt, or frames do not match the "
                f"header particle count {self.header.particle_count})"
            )
        if self.header.version < 2:
            return
        for name in ("time", "drive_time", "pan_phase"):
            values = self._frames[name]
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                raise self._fail(f"frame {bad[0]}: {name} is {values[bad[0]]}")
        t = self._frames["time"]
        bad = np.flatnonzero(np.diff(t) <= 0)
        if bad.size:
            k = bad[0] + 1
            raise self._fail(f"frame {k}: time {t[k]} s is not after frame {k - 1} ({t[k - 1]} s)")

    # -- access ---------------------------------------------------------------

    def __len__(self) -> int:
        return len(self._frames)

    @property
    def time(self) -> np.ndarray:
        return self._frames["time"]

    @property
    def drive_time(self) -> np.ndarray:
        return self._frames["drive_time"]

    @property
    def pan_phase(self) -> np.ndarray:
        return self._frames["pan_phase"]

    @property
    def total_events(self) -> np.ndarray:
        return self._frames["total_events"]

    @property
    def position(self) -> np.ndarray:
        return self._frames["position"]

    @property
    def velocity(self) -> np.ndarray:
        return self._frames["velocity"]

    @property
    def spin(self) -> np.ndarray:
        return self._frames["spin"]

    def frame(self, index: int) -> Frame:
        """Frame ``index`` (negative counts from the end), checked."""
        count = len(self)
        k = index + count if index < 0 else index
        if not 0 <= k < count:
            raise self._fail(f"frame index {index} out of range (file has {count} frames)")
        record = self._frames[k]
        if self.header.version >= 2:
            stored = int(record["crc"])
            raw = record.tobytes()[:-4]
            computed = zlib.crc32(raw)
            if stored != computed:
                raise self._fail(
                    f"frame {k}: checksum mismatch (stored 0x{stored:08x}, computed "
                    f"0x{computed:08x}): the frame is damaged"
                )
            for name in ("position", "velocity", "spin"):
                finite = np.isfinite(record[name]).all(axis=1)
                if not finite.all():
                    i = int(np.flatnonzero(~finite)[0])
                    value = record[name][i][~np.isfinite(record[name][i])][0]
                    raise self._fail(f"frame {k}: {name} of particle {i} is {value}")
        return Frame(float(record["time"]), float(record["drive_time"]), float(record["pan_phase"]),
                     int(record["total_events"]), np.array(record["position"]),
                     np.array(record["velocity"]), np.array(record["spin"]))

    def __iter__(self):
        for k in range(len(self)):
            yield self.frame(k)

    def verify(self) -> None:
        """Checks every frame (version 2: all checksums)."""
        for k in range(len(self)):
            self.frame(k)


def read_snapshots(path: str | os.PathLike) -> Snapshots:
    """Opens a ``.pfs`` file; see :class:`Snapshots`."""
    return Snapshots(path)

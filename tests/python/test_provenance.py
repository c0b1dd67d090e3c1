"""Units and provenance in what panflow writes (docs/outputs.md): the CSV
comment lines, summary.toml's [provenance], the PNG tEXt chunks and the MP4's
comment; the scene hash recomputed here from scene.resolved.toml."""

import struct
import zlib

import pytest

import panflow as pf
from conftest import PANFLOW, SMALL_RUN, panflow


def fnv1a64(data: bytes) -> str:
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return f"fnv1a64:{h:016x}"


@pytest.fixture(scope="module")
def movie_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("movie")
    panflow("run", *SMALL_RUN, "--set", "render.start=0", "--set", "render.length=0.01", "--set",
            "render.width=96", "--set", "render.height=64", "--out", out)
    return out


def png_text(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    chunks, pos = {}, 8
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        (crc,) = struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])
        assert crc == zlib.crc32(kind + body)
        if kind == b"tEXt":
            key, _, value = body.partition(b"\0")
            chunks[key.decode("latin-1")] = value.decode("latin-1")
        pos += 12 + length
    return chunks


def test_summary_names_version_command_and_scene(movie_run):
    summary = pf.read_summary(movie_run / "summary.toml")
    prov = summary["provenance"]
    version = panflow("--version").stdout.strip()
    assert version == "panflow " + prov["version"]
    assert prov["command"].startswith("panflow run --duration 0.06 ")
    assert prov["scene_hash"] == fnv1a64((movie_run / "scene.resolved.toml").read_bytes())


def test_every_csv_has_units_and_provenance(movie_run):
    summary = pf.read_summary(movie_run / "summary.toml")
    for name in ("measures.csv", "period_measures.csv"):
        table = pf.read_table(movie_run / name)
        units = table.attrs["units"]
        assert list(units) == list(table.columns)
        assert "?" not in units.values(), units  # every column is in the unit table
        assert table.attrs["provenance"].endswith("scene: " + summary["provenance"]["scene_hash"])
    units = pf.read_table(movie_run / "measures.csv").attrs["units"]
    assert units["time"] == "s" and units["omega_t"] == "rad/s" and units["ke_trans"] == "J"
    assert units["com_height"] == "m" and units["events_pair"] == ""


def test_png_and_mp4_carry_the_provenance(movie_run):
    summary = pf.read_summary(movie_run / "summary.toml")
    text = png_text(movie_run / "poster.png")
    assert text["Software"] == "panflow " + summary["provenance"]["version"]
    assert text["Comment"].endswith("scene: " + summary["provenance"]["scene_hash"])
    assert summary["provenance"]["command"] in text["Comment"]
    movie = (movie_run / "movie.mp4").read_bytes()
    # The MP4 "comment" tag is an iTunes-style ©cmt atom holding a data atom.
    at = movie.find(b"\xa9cmt")
    assert at > 0
    size = struct.unpack(">I", movie[at + 4:at + 8])[0]
    comment = movie[at + 4 + 16:at + 4 + size].decode("utf-8")
    assert comment == text["Comment"]

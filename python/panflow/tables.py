"""panflow's CSV tables and TOML summaries.

Every CSV panflow writes starts with comment lines (docs/outputs.md):

    # panflow 0.1.0-g1234abc; command: panflow simulate ...; scene: fnv1a64:...
    # units: time=s, drive_time=s, omega_t=rad/s, ...
    time,drive_time,...

:func:`read_table` returns the table as a pandas DataFrame (``nan`` cells as
NaN) with ``attrs["units"]`` (column -> unit, "" for pure numbers) and
``attrs["provenance"]`` (the first comment line). Files without comment lines
(older panflow) read the same, with empty attrs.
"""

from __future__ import annotations

import os
import tomllib

UNITS_PREFIX = "# units:"


def _comments(path: str) -> list[str]:
    lines = []
    with open(path, encoding="utf-8") as f:
        for line in f:
            if not line.startswith("#"):
                break
            lines.append(line.rstrip("\r\n"))
    return lines


def parse_units(comment: str) -> dict[str, str]:
    """``# units: a=s, b=rad/s, c=`` -> {"a": "s", "b": "rad/s", "c": ""}."""
    units = {}
    body = comment[len(UNITS_PREFIX):]
    for item in body.split(","):
        item = item.strip()
        if not item:
            continue
        name, _, unit = item.partition("=")
        units[name.strip()] = unit.strip()
    return units


def read_table(path: str | os.PathLike):
    """Any CSV panflow writes, as a pandas DataFrame (needs pandas)."""
    import pandas as pd

    path = os.fspath(path)
    comments = _comments(path)
    # round_trip: the shortest decimals panflow prints read back to the same doubles.
    # An empty cell is a missing label; "-" is one in files of earlier panflow versions.
    frame = pd.read_csv(path, skiprows=len(comments), na_values=["nan", "", "-"],
                        float_precision="round_trip", keep_default_na=False)
    units = {}
    for c in comments:
        if c.startswith(UNITS_PREFIX):
            units = parse_units(c)
    provenance = next((c[1:].strip() for c in comments if c.startswith("# panflow")), "")
    frame.attrs["units"] = units
    frame.attrs["provenance"] = provenance
    return frame


def read_measures(path: str | os.PathLike):
    """``measures.csv``: one row per snapshot (instantaneous measures)."""
    return read_table(path)


def read_period_measures(path: str | os.PathLike):
    """``period_measures.csv``: one row per pan period (period-averaged measures)."""
    return read_table(path)


def read_sweep(path: str | os.PathLike):
    """``sweep.csv``: one row per state point of a sweep."""
    return read_table(path)


def read_summary(path: str | os.PathLike) -> dict:
    """``summary.toml`` (or any TOML file panflow writes) as a dict."""
    with open(path, "rb") as f:
        return tomllib.load(f)

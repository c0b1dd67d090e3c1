"""Read what panflow writes, in plain Python on numpy.

- :func:`read_snapshots` / :class:`Snapshots`: a ``.pfs`` snapshot file
  (format versions 1 to 3, docs/snapshot-format.md) as numpy arrays, memory
  mapped, with every check the C++ reader makes;
- :func:`read_table`: any CSV panflow writes (``measures.csv``,
  ``period_measures.csv``, ``sweep.csv``, figure CSVs...) as a pandas
  DataFrame, with the units and provenance from its comment lines in
  ``DataFrame.attrs``;
- :func:`read_summary`: ``summary.toml`` (and any other TOML panflow writes)
  as a dict;
- :mod:`panflow.replot`: matplotlib replots of every figure kind, as PDF or SVG.
"""

from .snapshots import Frame, SnapshotError, SnapshotHeader, Snapshots, read_snapshots
from .tables import read_summary, read_table, read_measures, read_period_measures, read_sweep

__all__ = [
    "Frame",
    "SnapshotError",
    "SnapshotHeader",
    "Snapshots",
    "read_snapshots",
    "read_table",
    "read_measures",
    "read_period_measures",
    "read_sweep",
    "read_summary",
]

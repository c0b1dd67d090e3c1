"""The replot scripts (python/panflow/replot.py) on the CSVs panflow writes
beside its figures: what they draw is what the CSV holds."""

from pathlib import Path

import numpy as np
import pytest

import panflow as pf
from conftest import panflow

pytest.importorskip("matplotlib")
from panflow import replot  # noqa: E402


@pytest.fixture(scope="module")
def figures(pfs, tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    for kind in ("velocity-bottom", "velocity-section"):
        panflow("figure", "--kind", kind, "--from", pfs, "--window", "0.04", "--out", out, "-q")
    return out


def test_bottom_field_arrows_are_the_csv_cells(figures):
    table = pf.read_table(figures / "velocity-bottom.csv")
    assert table.attrs["units"]["vx"] == "m/s" and table.attrs["units"]["x"] == "m"
    fig = replot.vector_field(table, "velocity-bottom")
    quiver = fig.axes[0].collections[0]
    seen = table[table["count"] > 0]
    assert quiver.N == len(seen) > 10
    np.testing.assert_array_equal(quiver.U, seen["vx"].to_numpy())
    np.testing.assert_array_equal(quiver.V, seen["vy"].to_numpy())
    np.testing.assert_allclose(quiver.get_offsets()[:, 0], seen["x"].to_numpy() / 0.0115)


def test_section_arrows_have_fixed_length(figures):
    table = pf.read_table(figures / "velocity-section.csv")
    quiver = replot.vector_field(table, "velocity-section").axes[0].collections[0]
    seen = table[table["count"] > 0]
    np.testing.assert_allclose(np.hypot(quiver.U, quiver.V), 1, rtol=1e-12)
    np.testing.assert_allclose(np.arctan2(quiver.V, quiver.U),
                               np.arctan2(seen["vz"], seen["vs"]), atol=1e-12)


def test_writes_vector_files_and_refuses_other_tables(figures, run_dir, tmp_path):
    pdf = replot.replot(str(figures / "velocity-bottom.csv"), out=str(tmp_path / "v.pdf"))
    assert open(pdf, "rb").read(5) == b"%PDF-"
    svg = replot.replot(str(figures / "velocity-section.csv"), out=str(tmp_path / "s.svg"))
    assert "<svg" in open(svg).read(2000)
    with pytest.raises(SystemExit, match="is not a pressure table: no column"):
        replot.replot(str(run_dir / "measures.csv"), kind="pressure")


def test_sweep_and_chart_figures(tmp_path):
    # A sweep.csv in panflow's layout (comment lines, then the table).
    rows = ["# panflow test", "# units: frequency=Hz, alpha_deg=deg",
            "frequency,alpha_deg,status,regime,tangential,radial,periods,omega_t,omega_t_se,"
            "omega_r,omega_r_se"]
    for f in (15, 30):
        for a in (0, 144, 288):
            rows.append(f"{f},{a},completed,{'heap' if f == 15 else 'toroidal'},with,"
                        f"{'none' if f == 15 else 'inward'},10,{0.01 * a},0.1,{-0.02 * f},0.05")
    rows.append("30,72,failed,,,,0,nan,nan,nan,nan")
    sweep = tmp_path / "sweep.csv"
    sweep.write_text("\n".join(rows) + "\n")
    table = pf.read_sweep(sweep)
    assert table["regime"].isna().sum() == 1  # an empty cell is a missing label
    fig = replot.circulation(table)
    curves = fig.axes[0].containers  # one errorbar curve per f, failures left out
    assert [len(c.lines[0].get_xdata()) for c in curves] == [3, 3]
    np.testing.assert_array_equal(curves[1].lines[0].get_ydata(), [0, 0.01 * 144, 0.01 * 288])
    diagram = replot.phase_diagram(table)
    offsets = np.concatenate([c.get_offsets() for c in diagram.axes[0].collections])
    assert len(offsets) == 7  # six classified points and the failed one
    chart = replot.replot(str(Path(__file__).parents[2] / "scenes/default.chart.csv"),
                          out=str(tmp_path / "chart.svg"))
    assert "<svg" in open(chart).read(2000)

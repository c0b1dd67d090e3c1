"""Replot panflow's figures with matplotlib, as vector PDF or SVG, from the CSV
that panflow writes beside each image:

    python3 -m panflow.replot output/fig/velocity-bottom.csv            # -> velocity-bottom.pdf
    python3 -m panflow.replot output/sweep/sweep.csv --kind phase-diagram --out phase.svg
    python3 -m panflow.replot output/chart/chart.csv

Kinds (guessed from the file name, or ``--kind``):

- ``velocity-bottom``, ``velocity-section``, ``slice``: the mean velocity field
  on its cells, arrows (the section and slice at fixed length, direction only,
  as in the paper), in units of sigma;
- ``pressure``: the contact-zone pressure map, filled contours, in sigma;
- ``circulation``: omega_t and omega_r against alpha, one line per f, with
  error bars of one standard error (from ``sweep.csv``);
- ``phase-diagram``: the regimes in the (f, alpha) plane with the directions
  of the circulation (from ``sweep.csv``);
- ``chart``: error against cost per state point (from ``chart.csv``).

Each function takes a DataFrame from :func:`panflow.read_table` and returns a
matplotlib Figure, so a script can restyle it before saving.
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

from .tables import read_table

SIGMA_DEFAULT = 0.0115  # m, the paper's particle diameter (docs/model.md M4)


def _plt():
    import matplotlib

    matplotlib.use("Agg")  # headless; PDF and SVG need no display
    import matplotlib.pyplot as plt

    return plt


def _grid(df, x, y, *values):
    """Cell-centre table -> 2-D arrays (rows along y), as the figures' CSV
    lists every cell of a regular grid, x fastest."""
    xs, ys = np.unique(df[x].to_numpy()), np.unique(df[y].to_numpy())
    shape = (len(ys), len(xs))
    out = [df[v].to_numpy().reshape(shape) for v in values]
    return xs, ys, out


def vector_field(df, kind: str, sigma: float = SIGMA_DEFAULT):
    plt = _plt()
    x, y, u, v = df.columns[:4]
    xs, ys, (us, vs, count) = _grid(df, x, y, u, v, "count")
    gx, gy = np.meshgrid(xs / sigma, ys / sigma)
    speed = np.hypot(us, vs)
    ratio = (ys.max() - ys.min() + 1e-300) / (xs.max() - xs.min() + 1e-300)
    fig, ax = plt.subplots(figsize=(6.5, min(6.0, max(2.2, 5.0 * ratio + 1.2))))
    seen = count > 0
    if kind == "velocity-bottom":
        q = ax.quiver(gx[seen], gy[seen], us[seen], vs[seen], speed[seen], cmap="viridis")
        fig.colorbar(q, ax=ax, label=f"speed [{df.attrs.get('units', {}).get(u, 'm/s') or 'm/s'}]")
        ax.set_title("Mean velocity of the bottom layer")
    else:  # fixed length: direction only, as the paper draws the section
        with np.errstate(invalid="ignore", divide="ignore"):
            du, dv = us / speed, vs / speed
        # arrows 0.8 sigma long (the cells are one sigma wide)
        q = ax.quiver(gx[seen], gy[seen], du[seen], dv[seen], speed[seen], cmap="viridis",
                      angles="xy", scale_units="xy", scale=1 / 0.8, width=0.003)
        fig.colorbar(q, ax=ax, label="speed [m/s]")
        ax.set_title("Velocity in the vertical section" if kind == "velocity-section"
                     else "Velocity field of the slab")
    ax.set_xlabel(f"{x} [σ]")
    ax.set_ylabel(f"{y} [σ]")
    ax.set_aspect("equal")
    return fig


def pressure(df, sigma: float = SIGMA_DEFAULT):
    plt = _plt()
    xs, ys, (p, count) = _grid(df, "x", "y", "pressure", "count")
    fig, ax = plt.subplots(figsize=(5.5, 5))
    masked = np.ma.masked_where(~(count > 0) | ~np.isfinite(p), p)
    c = ax.contourf(xs / sigma, ys / sigma, masked, levels=12, cmap="magma")
    ax.contour(xs / sigma, ys / sigma, masked, levels=c.levels, colors="k", linewidths=0.3)
    fig.colorbar(c, ax=ax, label="pressure [Pa]")
    ax.set_title("Contact-zone pressure\n(frame turning with the pan: +x is θ = ωt)")
    ax.set_xlabel("x [σ]")
    ax.set_ylabel("y [σ]")
    ax.set_aspect("equal")
    return fig


def circulation(df):
    plt = _plt()
    fig, axes = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
    done = df[df["status"] == "completed"]
    for f, group in done.groupby("frequency"):
        group = group.sort_values("alpha_deg")
        for ax, name in zip(axes, ("omega_t", "omega_r")):
            ax.errorbar(group["alpha_deg"], group[name], yerr=group[name + "_se"], marker="o",
                        capsize=3, label=f"f = {f:g} Hz")
    axes[0].set_ylabel("ω_t (period-averaged) [rad/s]")
    axes[1].set_ylabel("ω_r (period-averaged) [rad/s]")
    axes[1].set_xlabel("α [deg]")
    for ax in axes:
        ax.axhline(0, color="0.6", linewidth=0.8)
        ax.legend(fontsize="small")
    axes[0].set_title("Circulation against the phase shift")
    return fig


REGIME_COLOURS = {"heap": "#4477aa", "toroidal": "#ee7733", "gas": "#cc3311",
                  "two-roll": "#009988", "borderline": "#ccbb44"}
TANGENTIAL_MARKS = {"with": "↺", "against": "↻", "none": ""}
RADIAL_MARKS = {"outward": "⇥", "inward": "⇤", "none": ""}


def phase_diagram(df):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 5))
    for regime, colour in REGIME_COLOURS.items():
        sel = df[df["regime"] == regime]
        ax.scatter(sel["alpha_deg"], sel["frequency"], s=250, c=colour, label=regime, alpha=0.85)
    failed = df[df["status"] != "completed"]
    if len(failed):
        ax.scatter(failed["alpha_deg"], failed["frequency"], s=120, marker="x", c="k", label="failed")
    for _, row in df.iterrows():
        mark = TANGENTIAL_MARKS.get(row.get("tangential"), "") + RADIAL_MARKS.get(row.get("radial"), "")
        if mark:
            ax.annotate(mark, (row["alpha_deg"], row["frequency"]), ha="center", va="center",
                        fontsize=9, color="white")
    ax.set_xlabel("α [deg]")
    ax.set_ylabel("f [Hz]")
    ax.set_xlim(-10, 370)
    ax.set_title("Regimes (↺/↻ ω_t with/against the pan, ⇥/⇤ ω_r outward/inward)")
    ax.legend(fontsize="small")
    return fig


def chart(df):
    plt = _plt()
    points = list(dict.fromkeys(df["point"]))
    fig, axes = plt.subplots(1, len(points), figsize=(4 * len(points), 4), squeeze=False)
    for ax, point in zip(axes[0], points):
        sel = df[(df["point"] == point) & (df["is_reference"] == 0) & (df["status"] == "completed")]
        for method, group in sel.groupby("method"):
            ax.scatter(group["wall_seconds_per_simulated_second"], group["error_omega_r"],
                       label=method)
            for _, row in group.iterrows():
                ax.annotate(row["setting"], (row["wall_seconds_per_simulated_second"],
                                             row["error_omega_r"]), fontsize=6)
        ref = df[(df["point"] == point) & (df["is_reference"] == 1)]
        if len(ref):
            ax.axhline(2 * ref["reference_se_omega_r"].iloc[0], color="0.5", linestyle="--",
                       label="reference ±2 SE")
        ax.set_xscale("log")
        ax.set_xlabel("cost [wall s / simulated s]")
        ax.set_ylabel("|Δω_r| [rad/s]")
        ax.set_title(str(point))
        ax.legend(fontsize="small")
    return fig


KINDS = ("velocity-bottom", "velocity-section", "slice", "pressure", "circulation",
         "phase-diagram", "chart")


def guess_kind(path: str) -> str:
    stem = os.path.splitext(os.path.basename(path))[0]
    if stem in KINDS:
        return stem
    if stem == "sweep":
        return "circulation"
    if stem.endswith("chart"):
        return "chart"
    raise SystemExit(f"replot: cannot tell the figure kind of {path}; give --kind "
                     f"({', '.join(KINDS)})")


def replot(path: str, kind: str | None = None, out: str | None = None,
           sigma: float = SIGMA_DEFAULT) -> str:
    """Draws `path` (a CSV panflow wrote) and saves it; returns the output path."""
    kind = kind or guess_kind(path)
    df = read_table(path)
    needed = {"velocity-bottom": {"x", "y", "vx", "vy", "count"},
              "velocity-section": {"s", "z", "vs", "vz", "count"},
              "slice": {"s", "z", "vs", "vz", "count"},
              "pressure": {"x", "y", "pressure", "count"},
              "circulation": {"frequency", "alpha_deg", "status", "omega_t", "omega_t_se",
                              "omega_r", "omega_r_se"},
              "phase-diagram": {"frequency", "alpha_deg", "status", "regime", "tangential",
                                "radial"},
              "chart": {"point", "method", "setting", "is_reference", "status",
                        "wall_seconds_per_simulated_second", "error_omega_r",
                        "reference_se_omega_r"}}[kind]
    missing = needed - set(df.columns)
    if missing:
        raise SystemExit(f"replot: {path} is not a {kind} table: no column(s) "
                         f"{', '.join(sorted(missing))}")
    if kind in ("velocity-bottom", "velocity-section", "slice"):
        fig = vector_field(df, kind, sigma)
    elif kind == "pressure":
        fig = pressure(df, sigma)
    elif kind == "circulation":
        fig = circulation(df)
    elif kind == "phase-diagram":
        fig = phase_diagram(df)
    else:
        fig = chart(df)
    if df.attrs.get("provenance"):
        fig.text(0.01, 0.005, df.attrs["provenance"][:160], fontsize=4, color="0.5")
    out = out or os.path.splitext(path)[0] + (".pdf" if kind != "phase-diagram"
                                              else "_phase_diagram.pdf")
    fig.savefig(out, metadata={"Creator": df.attrs.get("provenance") or "panflow.replot"}
                if out.endswith(".pdf") else None)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python3 -m panflow.replot", description=__doc__.split("\n\n")[0])
    parser.add_argument("csv", nargs="+", help="CSV files panflow wrote")
    parser.add_argument("--kind", choices=KINDS, help="figure kind (default: from the file name)")
    parser.add_argument("--out", help="output file (.pdf or .svg); only with one CSV")
    parser.add_argument("--sigma", type=float, default=SIGMA_DEFAULT,
                        help="particle diameter [m] for the axes in σ (default 0.0115)")
    args = parser.parse_args(argv)
    if args.out and len(args.csv) > 1:
        parser.error("--out needs a single CSV")
    for path in args.csv:
        print(replot(path, args.kind, args.out, args.sigma))
    return 0


if __name__ == "__main__":
    sys.exit(main())

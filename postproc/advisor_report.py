"""The advisor's outputs: ``PART.advice.json`` and ``PART.advice.html`` (written atomically).

The page is self-contained like the plan report (``postproc.writers.html``): inline SVG by
matplotlib, no network, no JavaScript. Its map is the cheap estimate over the feasible
table centres (the region's outline dashed), the part drawn in black, the placements the
planner evaluated as dots coloured by their planned cycle time, the drawing's placement as a
square and the best as a star.
"""

from __future__ import annotations

import html
import json
import math

import numpy as np

from .writers._atomic import atomic_open

__all__ = ["render_html", "write_advice", "map_svg"]

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:1.5em auto;max-width:62em;
color:#222;line-height:1.4;padding:0 1em}
h1{font-size:1.5em;margin-bottom:.2em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:.9em;margin:.5em 0}
td,th{border:1px solid #ccc;padding:.2em .5em;text-align:right}th{background:#f2f2f2}
td.l,th.l{text-align:left}code{background:#f4f4f4;padding:.1em .3em}
figure{margin:1em 0}figcaption{font-size:.9em;color:#444;max-width:52em}
svg{max-width:100%;height:auto}.note{color:#7a4b00}
"""


def _svg(fig) -> str:
    import io

    import matplotlib

    from . import __version__

    buffer = io.StringIO()
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "postproc"}):
        fig.savefig(buffer, format="svg", metadata={"Date": None, "Creator": f"postproc {__version__}"})
    text = buffer.getvalue()
    return text[text.index("<svg") :]


def map_svg(advice) -> str:
    """The map of the module docstring as an SVG string."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 6.2), layout="constrained")
    ax = fig.add_subplot()
    grid = advice.grid
    colour_range = None
    if grid:
        x, y = np.asarray(grid["x_mm"]), np.asarray(grid["y_mm"])
        values = np.array([[np.nan if v is None else v for v in row] for row in grid["estimate_s"]], dtype=float)
        dx = (x[1] - x[0]) / 2 if len(x) > 1 else 0.5
        dy = (y[1] - y[0]) / 2 if len(y) > 1 else 0.5
        mesh = ax.imshow(
            np.ma.masked_invalid(values), origin="lower", extent=(x[0] - dx, x[-1] + dx, y[0] - dy, y[-1] + dy),
            interpolation="nearest", cmap="viridis", aspect="equal",
        )
        fig.colorbar(mesh, ax=ax, label="estimated cycle time (s)", shrink=0.85)
        from .advisor import _fmt

        for ring in advice.region.get(_fmt(grid["rotate_deg"]), []):
            ring = np.asarray(ring)
            ax.plot(ring[:, 0], ring[:, 1], "--", color="#555", lw=0.8)
        finite = values[np.isfinite(values)]
        colour_range = (float(finite.min()), float(finite.max())) if finite.size else None
    for path in advice.part_paths:
        path = np.asarray(path)
        ax.plot(path[:, 0], path[:, 1], color="black", lw=1.0)
    planned = [e for e in advice.evaluations if e.usable and e.rotate_deg == advice.best.rotate_deg]
    if planned:
        xy = np.array([e.table_center_mm for e in planned])
        times = np.array([e.cycle_time_s for e in planned])
        points = ax.scatter(xy[:, 0], xy[:, 1], c=times, cmap="magma", s=14, edgecolors="white", linewidths=0.4, zorder=3)
        fig.colorbar(points, ax=ax, label="planned cycle time (s)", shrink=0.85)
    if advice.best.rotate_deg == 0.0:
        ax.scatter(*advice.drawing.table_center_mm, marker="s", s=60, facecolors="none", edgecolors="#d62728", linewidths=1.5, zorder=4, label="drawing's placement")
    ax.scatter(*advice.best.table_center_mm, marker="*", s=220, color="#ff7f0e", edgecolors="black", linewidths=0.8, zorder=5, label="best placement")
    ax.set_aspect("equal")
    ax.set_xlabel("table centre X (mm, part coordinates)")
    ax.set_ylabel("table centre Y (mm)")
    ax.legend(loc="upper right", fontsize=8)
    title = "cycle time over the feasible table centres"
    if advice.best.rotate_deg:
        title += f" (part rotated {advice.best.rotate_deg:g}°)"
    ax.set_title(title, fontsize=10)
    del colour_range
    return _svg(fig)


def _um(value_mm: float) -> str:
    return f"{value_mm * 1e3:.4g}" if math.isfinite(value_mm) else "—"


def _gain(value) -> str:
    return f"{value:.3f}×" if value is not None and math.isfinite(value) else "—"


def _row(label: str, e) -> str:
    if e is None:
        return ""
    x, y = e.table_center_mm
    time_s = f"{e.cycle_time_s:.4g}" if math.isfinite(e.cycle_time_s) else "—"
    return (
        f"<tr><td class=l>{html.escape(label)}</td><td>{x:.4f}, {y:.4f}</td><td>{e.rotate_deg:g}</td><td>{time_s}</td>"
        f"<td>{_um(e.chord_error_max_mm)}</td><td>{_um(e.chord_error_mean_mm)}</td><td>{e.over_tolerance}</td>"
        f"<td>{e.violations}</td></tr>" + (f"<tr><td class=l colspan=8>{html.escape(e.error)}</td></tr>" if e.error else "")
    )


def render_html(advice, *, part_path: str | None = None, machine_arg: str | None = None) -> str:
    """The advice page (a complete HTML document)."""
    from . import __version__

    gain_cart = advice.gain_over_cartesian
    rows = "".join(
        [
            _row("best placement", advice.best),
            _row("drawing's placement", advice.drawing),
            _row("cartesian machine, same X/Y axes", advice.cartesian if advice.kinematics != "cartesian" else None),
        ]
    )
    note = f"<p class=note>{html.escape(advice.note)}</p>" if advice.note else ""
    if advice.rotation_invariant:
        note += "<p class=note>The table turns without end: the part's rotation does not change the cycle time here.</p>"
    figure = (
        f"<figure>{map_svg(advice)}<figcaption>Colour: the advisor's cheap estimate of the cycle time for every feasible "
        "table centre (part coordinates), inside the dashed outline of the region that keeps every axis within its travel. "
        "Dots: placements planned in full (colour: their cycle time). Square: the drawing's own placement; star: the best.</figcaption></figure>"
    )
    return (
        "<!DOCTYPE html>\n<html lang=en><head><meta charset=utf-8>"
        f"<title>postproc advice: {html.escape(str(advice.part_source))}</title><style>{_CSS}</style></head><body>"
        f"<h1>Setup advice: {html.escape(str(advice.part_source))}</h1>"
        f"<p>Machine {html.escape(advice.machine)} ({advice.kinematics}), chord tolerance {advice.tolerance_mm * 1e3:g} µm, "
        f"feed <code>auto</code>; {len(advice.evaluations)} placements planned in {advice.elapsed_s:.1f} s.</p>"
        "<table><tr><th class=l>placement</th><th>table centre X, Y (mm)</th><th>rotation (°)</th><th>cycle time (s)</th>"
        "<th>max chord error (µm)</th><th>mean (µm)</th><th>over tolerance</th><th>violations</th></tr>"
        f"{rows}</table>"
        f"<p>Gain: <b>{_gain(advice.gain_over_drawing)}</b> faster than the drawing's placement"
        + (f", {_gain(gain_cart)} the cartesian machine's time" if gain_cart is not None and advice.kinematics != "cartesian" else "")
        + f".</p><p>Apply it: <code>{html.escape(advice.command(part_path, machine_arg))}</code></p>{note}"
        f"<h2>Map</h2>{figure}"
        f"<p style='font-size:.8em;color:#777'>postproc {__version__}</p></body></html>\n"
    )


def write_advice(advice, outdir, stem: str, *, formats=("json", "html"), part_path=None, machine_arg=None) -> list:
    """Write ``stem.advice.json`` and/or ``stem.advice.html`` into ``outdir``; the paths."""
    from pathlib import Path

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    written = []
    if "json" in formats:
        target = outdir / f"{stem}.advice.json"
        with atomic_open(target) as handle:
            json.dump(advice.to_dict(part_path, machine_arg), handle, indent=1, allow_nan=False)
            handle.write("\n")
        written.append(target)
    if "html" in formats:
        target = outdir / f"{stem}.advice.html"
        with atomic_open(target) as handle:
            handle.write(render_html(advice, part_path=part_path, machine_arg=machine_arg))
        written.append(target)
    return written

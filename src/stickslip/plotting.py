"""Figures a designer holds against a laser vibrometer (matplotlib, no screen needed)."""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path

from .errors import ConfigError
from .outputs import save_figure, write_text


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_displacements(dataset, path=None, periods: int | None = None):
    """Oscillating and moving mass displacements (Fig.2.7, 5.6, 5.14) over the applied voltage.

    ``periods``: show only the last N periods. Writes a PNG when ``path`` is given; returns the
    figure.
    """
    plt = _pyplot()
    time = dataset["time"].values
    keep = slice(None)
    if periods is not None:
        keep = time >= time[-1] - periods * float(dataset.attrs["period"])
    t_ms = time[keep] * 1e3
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True,
                                         gridspec_kw={"height_ratios": [3, 1]})
    top.plot(t_ms, dataset["oscillating_displacement"].values[keep] * 1e6, color="tab:blue",
             label="oscillating mass")
    top.plot(t_ms, dataset["moving_displacement"].values[keep] * 1e6, color="tab:red",
             label="moving mass")
    top.set_ylabel("displacement [µm]")
    if "coordinate_scale" in dataset.attrs:  # a mechanism: its own coordinate on the right
        factor = float(dataset.attrs["coordinate_scale"]) * float(
            dataset.attrs["coordinate_display_factor"]) * 1e-6
        top.secondary_yaxis("right", functions=(lambda u: u * factor, lambda q: q / factor)
                            ).set_ylabel(f"moving mass {dataset.attrs['coordinate']} "
                                         f"[{dataset.attrs['coordinate_display_unit']}]")
    top.legend(loc="upper left")
    top.grid(alpha=0.3)
    attrs = dataset.attrs
    top.set_title(f"{attrs['motor']} — {attrs['signal']} {attrs['frequency']:.4g} Hz, "
                  f"{attrs['amplitude']:.4g} V" + (f", dead time {attrs['dead_time'] * 1e3:.3g} ms"
                                                   if attrs["dead_time"] else ""))
    bottom.plot(t_ms, dataset["voltage"].values[keep], color="0.3")
    bottom.set_ylabel("voltage [V]")
    bottom.set_xlabel("time [ms]")
    bottom.grid(alpha=0.3)
    return finish(figure, path)


HTML_SUFFIXES = (".html", ".htm")


def figure_formats() -> set[str]:
    """Suffixes a figure can be written as: matplotlib's formats and HTML (an embedded PNG)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return {f".{name}" for name in FigureCanvasBase.get_supported_filetypes()} | set(HTML_SUFFIXES)


def check_figure_path(path) -> Path:
    """``path`` as a Path whose suffix is a figure format (checked before any output is written)."""
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix in HTML_SUFFIXES or suffix in (".png", ".svg", ".pdf"):
        return target
    formats = figure_formats()
    if suffix not in formats:
        raise ConfigError(f"{target}: unknown figure format {suffix or '(none)'!r}; use one of "
                          f"{', '.join(sorted(formats))}")
    return target


def finish(figure, path=None, dpi: int = 120):
    """Lay the figure out and, given a path, write it (PNG, SVG, ... by its suffix; ``.html``: a
    page embedding the PNG) atomically and release it; returns the figure."""
    figure.tight_layout()
    if path is not None:
        target = check_figure_path(path)
        if target.suffix.lower() in HTML_SUFFIXES:
            write_text(target, _html_page(figure, dpi))
        else:
            save_figure(figure, target, dpi=dpi)
        _pyplot().close(figure)
    return figure


def _html_page(figure, dpi: int) -> str:
    """A self-contained HTML page showing the figure (PNG embedded as base64)."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    title = html.escape(" ".join(t.get_text() for t in figure.texts if t.get_text()) or
                        " ".join(a.get_title() for a in figure.axes if a.get_title()) or
                        "stickslip figure")
    data = base64.b64encode(buffer.getvalue()).decode("ascii")
    return (f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{title}</title></head>\n"
            f"<body><img alt=\"{title}\" src=\"data:image/png;base64,{data}\"></body></html>\n")

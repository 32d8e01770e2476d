"""The datasheet of a motor: one HTML page with its figures and headline numbers.

It answers a designer's first questions (§2.2.3-2.2.4, Table 3.1): how fast (no-load speed
±), how strong (blocked force ±), which step, from which voltage it moves, where its resonances
are, how much current it draws and what capacitance the amplifier sees. Each figure is a PNG next
to ``index.html``.
"""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np

from ..electrical import admittance_curve, bvd_from_motor, plot_admittance
from ..motor import Motor
from ..outputs import write_text
from ..pages import figures, page
from ..simulate import simulate
from .frf import frf, plot_frf
from .loadcurve import load_curves, plot_load_curves
from .speedmap import plot_speed_curves, plot_speed_map, speed_map

FIGURES = {
    "displacements.png": "Displacement curves at the nominal drive (Fig.2.7, 5.6)",
    "speed_map.png": "Speed map over frequency and voltage (Fig.2.10)",
    "speed_curves.png": "Speed against frequency (Fig.2.8)",
    "load_curves.png": "Load and power curves, hanging mode (Fig.2.15)",
    "frf.png": "Transfer function speed/voltage, contact as a spring (Fig.5.7)",
    "admittance.png": "Electrical admittance, BVD circuit (Eq.1.9)",
}


def headline_numbers(motor: Motor, nominal, curves, speeds, transfer, bvd) -> list[tuple]:
    """(quantity, value, unit, how it was obtained) rows of the datasheet table."""
    metrics = nominal.metrics()
    drive = motor.drive
    nominal_index = int(np.argmin(np.abs(speeds["frequency"].values - drive.frequency)))
    thresholds = [_threshold_text(speeds, d, nominal_index) for d in (1, -1)]
    resonances = np.atleast_1d(transfer.attrs["modes"])[:3]
    rows = [
        ("no-load speed +", curves[1].no_load_speed * 1e3, "mm/s", "load curve, direction +1"),
        ("no-load speed −", curves[-1].no_load_speed * 1e3, "mm/s", "load curve, direction −1"),
        ("blocked force +", curves[1].blocked_force, "N", "hanging mode against a spring"),
        ("blocked force −", curves[-1].blocked_force, "N", "hanging mode against a spring"),
        ("maximum power +", curves[1].max_power * 1e3, "mW", "power curve"),
        ("step size", metrics["step_size"] * 1e6, "µm", "nominal drive, steady state"),
        ("mean speed", metrics["mean_speed"] * 1e3, "mm/s", "nominal drive, steady state"),
        ("threshold voltage +", thresholds[0], "V", f"speed map at {speeds['frequency'].values[nominal_index]:.4g} Hz"),
        ("threshold voltage −", thresholds[-1], "V", f"speed map at {speeds['frequency'].values[nominal_index]:.4g} Hz"),
        ("free oscillation", metrics["free_oscillation_frequency"], "Hz", "stuck mode seen after each slip"),
        ("first resonances", ", ".join(f"{f:.0f}" for f in resonances), "Hz", "stuck modes (Fig.5.7)"),
        ("electrical resonance f_r", bvd.resonance_frequency, "Hz", "BVD by the electromechanical analogy"),
        ("electrical antiresonance f_a", bvd.antiresonance_frequency, "Hz", "BVD by the electromechanical analogy"),
        ("peak current", metrics["peak_current"] * 1e3, "mA", "nominal drive, C·dV/dt"),
        ("capacitance", motor.actuator.capacitance * 1e6, "µF", "actuator"),
        ("blocked force of the actuator", motor.actuator.blocked_force, "N", "k·δ_free (Eq.1.7)"),
    ]
    from ..mechanisms import datasheet_rows

    return rows + datasheet_rows(motor, metrics, curves)


def write_datasheet(motor: Motor, folder, frequencies=None, voltages=None, workers=None,
                    progress: bool = True) -> Path:
    """Compute everything and write ``folder/index.html`` with its figures; returns the page."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    drive = motor.drive
    if frequencies is None:
        frequencies = np.unique(np.concatenate([np.linspace(0.1, 1.5, 12) * drive.frequency,
                                                [drive.frequency]]))
    if voltages is None:
        voltages = np.linspace(0.02, 1.0, 10) * drive.amplitude
    nominal = simulate(motor, periods=20)
    nominal.plot(folder / "displacements.png", periods=4)
    speeds = speed_map(motor, frequencies, voltages, workers=workers, progress=progress)
    plot_speed_map(speeds, folder / "speed_map.png")
    plot_speed_curves(speeds, folder / "speed_curves.png")
    curves = load_curves(motor)
    from ..mechanisms import coordinate_of

    plot_load_curves(curves, folder / "load_curves.png", coordinate_of(motor))
    modes_top = 3 * max(np.atleast_1d(speeds.attrs["stuck_modes"])[:2].max(), drive.frequency)
    transfer = frf(motor, np.geomspace(10.0, modes_top, 2000))
    plot_frf(transfer, folder / "frf.png")
    bvd = bvd_from_motor(motor)
    frequency, admittance = admittance_curve(bvd)
    plot_admittance(folder / "admittance.png", bvd, frequency, admittance)
    rows = headline_numbers(motor, nominal, curves, speeds, transfer, bvd)
    page = folder / "index.html"
    write_text(page, _html(motor, rows))
    return page


def _threshold_text(speeds, direction: int, index: int):
    """Threshold voltage, or "< V_min" when the motor already moves at the lowest voltage."""
    value = float(speeds["threshold_voltage"].sel(direction=direction).values[index])
    if np.isfinite(value):
        return value
    speed = np.abs(speeds["mean_speed"].sel(direction=direction).values[index])
    lowest = float(speeds["voltage"].values[0])
    return f"< {lowest:.3g}" if speed[0] > 0 else value


def _format(value) -> str:
    if isinstance(value, str):
        return value
    if value is None or not np.isfinite(value):
        return "—"
    return f"{value:.4g}"


def _html(motor: Motor, rows) -> str:
    drive = motor.drive
    table = "\n".join(
        f"<tr><td>{html.escape(name)}</td><td class='num'>{_format(value)}</td>"
        f"<td>{html.escape(unit)}</td><td>{html.escape(note)}</td></tr>"
        for name, value, unit, note in rows)
    provenance = "\n".join(
        f"<tr><td>{html.escape(key)}</td><td>{html.escape(str(source))}</td></tr>"
        for key, source in sorted(motor.provenance.items()))
    delay = f" + {drive.dead_time * 1e3:.3g} ms dead time" if drive.dead_time else ""
    return page(f"{motor.name} datasheet", f"""<h1>{html.escape(motor.name)}</h1>
<p>Actuator {html.escape(motor.actuator.name)}; nominal drive {html.escape(drive.name)} at
{drive.frequency:.4g} Hz, {drive.amplitude:.4g} V{delay}; normal force
{motor.contact.normal_force:.3g} N, {html.escape(motor.contact.friction.name)} friction.
Computed by stickslip with the lumped/friction model.</p>
<h2>Headline numbers</h2>
<table><tr><th>quantity</th><th>value</th><th>unit</th><th>how</th></tr>
{table}
</table>
<h2>Figures</h2>
{figures(FIGURES.items())}
<h2>Where the parameters come from</h2>
<table><tr><th>parameter</th><th>source</th></tr>
{provenance}
</table>""")

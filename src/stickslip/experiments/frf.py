"""Linearised transfer function speed/voltage of a motor, the contact a spring (Fig.5.7).

Linearising Eq.5.1 with the moving mass stuck to the oscillating mass through the contact's
presliding spring (σ0, damped by σ1 + σ2: :func:`~stickslip.compile.stuck_system`) leaves a linear
system whose input is the piezo force, N·V with N = ``actuator.force_factor`` [N/V], and whose
output is the oscillating-mass velocity (and displacement). Its peaks are the resonances of the
mechanism in the actuation direction (the APA hinges acting as springs, §5.1.1): 2400 and 5742 Hz
for the thesis' SPA35XS, 2302 and 6005 Hz for the preset, whose ground stiffness was fitted to them.

    H_v(jω) = C_v (jω I − A_stuck)⁻¹ B_piezo · N     [m/s/V],     H_x = H_v / jω     [m/V]
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..compile import linear_part, stuck_modes, stuck_system
from ..errors import ConfigError
from ..motor import Motor
from ..units import expect, real_array
from ..structure.modal_structure import ModalStructure

OUTPUTS = {"oscillating_displacement": 0, "oscillating_velocity": 1}
_RIGID_BODY = 1e-9  # |λ| below this share of the largest: a rigid-body mode, no static gain


def stuck_transfer(motor: Motor) -> tuple[np.ndarray, np.ndarray, dict]:
    """(A, b, outputs) of the stuck motor: dx/dt = A x + b V, output rows by name.

    ``outputs`` holds rows for the oscillating-mass displacement and velocity and the moving-mass
    displacement and velocity; ``b`` is the piezo force input times the force factor [N/V].
    """
    part = linear_part(motor)
    A = stuck_system(motor, part)
    b = part.B_piezo * motor.actuator.force_factor
    rows = {name: part.C_out[index] for name, index in OUTPUTS.items()}
    for name in ("moving_displacement", "moving_velocity"):
        row = np.zeros(A.shape[0])
        row[part.state_names.index(name)] = 1.0
        rows[name] = row
    return A, b, rows


def frequency_response(motor: Motor, frequencies, output: str = "oscillating_velocity"):
    """Complex response of ``output`` to the voltage at ``frequencies`` [Hz] (per volt)."""
    A, b, rows = stuck_transfer(motor)
    if output not in rows:
        raise ConfigError(f"output: unknown {output!r}; known: {', '.join(rows)}")
    omega = 2 * np.pi * np.atleast_1d(np.asarray(frequencies, dtype=float))
    resolvent = 1j * omega[:, None, None] * np.eye(A.shape[0]) - A
    states = np.linalg.solve(resolvent, np.broadcast_to(b[:, None], (omega.size, b.size, 1)))
    return states[:, :, 0] @ rows[output]


LINEAR_OUTPUTS = ("oscillating_displacement", "oscillating_velocity", "moving_displacement",
                  "moving_velocity")
LIBRARIES = ("control", "scipy")


def linear_model(motor: Motor, library: str = "control"):
    """The stuck motor of :func:`stuck_transfer` as a state-space model of another library.

    Input ``voltage`` [V]; outputs ``oscillating_displacement`` [m], ``oscillating_velocity``
    [m/s], ``moving_displacement`` [m], ``moving_velocity`` [m/s]; states named as the
    simulator's. ``library="control"``: a python-control ``StateSpace`` with those names (its
    frequency response is that of :func:`frf`); ``"scipy"``: a ``scipy.signal.StateSpace``
    carrying them as ``state_names``, ``input_names``, ``output_names``.
    """
    if library not in LIBRARIES:
        raise ConfigError(f"library: unknown {library!r}; known: {', '.join(LIBRARIES)}")
    A, b, rows = stuck_transfer(motor)
    C = np.array([rows[name] for name in LINEAR_OUTPUTS])
    B = b[:, None]
    D = np.zeros((len(LINEAR_OUTPUTS), 1))
    states = list(linear_part(motor).state_names)
    if library == "scipy":
        from scipy import signal

        system = signal.StateSpace(A, B, C, D)
        system.state_names, system.input_names = tuple(states), ("voltage",)
        system.output_names = LINEAR_OUTPUTS
        return system
    try:
        import control
    except ImportError:
        raise ConfigError("linear_model: python-control is not installed; "
                          "pip install 'stickslip[interop]' or use library='scipy'") from None
    return control.ss(A, B, C, D, states=states, inputs=["voltage"],
                      outputs=list(LINEAR_OUTPUTS), name=motor.name)


def static_displacement_per_volt(motor: Motor, output: str = "oscillating_displacement") -> float:
    """Quasi-static displacement per volt −c A⁻¹ b [m/V] of the stuck motor.

    With nothing loading the moving mass it is free_stroke/max_voltage (the actuator extends by
    its free stroke, the casing feels no force); a spring k_s on the moving mass scales it by
    1/(1 + k_s (1/k + 1/K_ground)), Eq.1.8 with the ground in series.
    """
    A, b, rows = stuck_transfer(motor)
    poles = np.abs(np.linalg.eigvals(A))
    if poles.min() < _RIGID_BODY * poles.max():
        raise ConfigError(f"{motor.name}: the stuck motor has a rigid-body mode; it has no "
                          f"static compliance")
    return float(-rows[output] @ np.linalg.solve(A, b))


def frf(motor: Motor, frequencies) -> xr.Dataset:
    """Bode data of the oscillating-mass velocity and displacement per volt (Fig.5.7).

    Variables over ``frequency`` [Hz]: ``magnitude`` [m/s/V] and ``phase`` [deg] of the velocity,
    ``displacement_magnitude`` [m/V] and ``displacement_phase`` [deg]. Attributes: ``resonances``
    (peaks of the velocity magnitude on the grid, refined by a parabola through the three
    points around each) and ``modes`` (the stuck modes' frequencies |λ|/2π within the grid).
    """
    expect(motor, Motor, "motor")
    frequency = real_array(frequencies, "frequencies")
    if frequency.size < 3 or np.any(np.diff(frequency) <= 0) \
            or frequency[0] <= 0:
        raise ConfigError("frequencies: give at least three increasing values > 0 Hz")
    velocity = frequency_response(motor, frequency, "oscillating_velocity")
    displacement = velocity / (2j * np.pi * frequency)
    modes, _ = stuck_modes(motor, linear_part(motor))
    modes = modes[(modes >= frequency[0]) & (modes <= frequency[-1])]
    data = {
        "magnitude": (np.abs(velocity), "m/s/V", "oscillating-mass velocity per volt"),
        "phase": (np.degrees(np.angle(velocity)), "deg", "phase of the velocity"),
        "displacement_magnitude": (np.abs(displacement), "m/V",
                                   "oscillating-mass displacement per volt"),
        "displacement_phase": (np.degrees(np.angle(displacement)), "deg",
                               "phase of the displacement"),
    }
    variables = {key: ("frequency", values, {"units": unit, "long_name": name})
                 for key, (values, unit, name) in data.items()}
    attrs = {"motor": motor.name, "structure": structure_label(motor),
             "resonances": resonance_peaks(frequency, np.abs(velocity)),
             "modes": modes, "input": "voltage (piezo force N·V, N = force factor)",
             "output": "oscillating-mass velocity, the contact a spring (σ0)"}
    return xr.Dataset(variables, coords={"frequency": ("frequency", frequency, {"units": "Hz"})},
                      attrs=attrs)


def resonance_peaks(frequency: np.ndarray, magnitude: np.ndarray) -> np.ndarray:
    """Frequencies of the interior local maxima of ``magnitude``, each refined by the vertex of
    the parabola through it and its two neighbours [Hz]."""
    inner = np.nonzero((magnitude[1:-1] > magnitude[:-2]) & (magnitude[1:-1] >= magnitude[2:]))[0]
    peaks = []
    for i in inner + 1:
        f, m = frequency[i - 1:i + 2], magnitude[i - 1:i + 2]
        curvature, slope, _ = np.polyfit(f - f[1], m, 2)
        peaks.append(f[1] - slope / (2 * curvature) if curvature < 0 else f[1])
    return np.array(peaks, dtype=float)


def structure_label(motor: Motor) -> str:
    """How a transfer function was obtained, for legends: lumped chain or retained modes."""
    structure = motor.structure
    if isinstance(structure, ModalStructure):
        modes = len(structure.retained_model.modes)
        return f"modal superposition, {modes} modes, {structure.coupling}"
    return "lumped model"


def plot_frf(curves, path=None):
    """Bode plot of speed/voltage (Fig.5.7): magnitude (log-log) and phase, resonances marked.

    ``curves``: one :func:`frf` Dataset, or several (a list) to compare, e.g. the lumped model
    and the modal superposition of FEM modes (Fig.5.12, Fig.5.17).
    """
    from ..plotting import _pyplot, finish

    datasets = [curves] if isinstance(curves, xr.Dataset) else list(curves)
    plt = _pyplot()
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True,
                                         gridspec_kw={"height_ratios": [2, 1]})
    for dataset, (color, style) in zip(datasets, [("tab:blue", ":"), ("tab:green", "--"),
                                                  ("tab:red", "-"), ("tab:purple", "-.")]):
        frequency = dataset["frequency"].values
        top.loglog(frequency, dataset["magnitude"].values, color=color, linestyle=style,
                   linewidth=2, label=f"{dataset.attrs['structure']}, contact as a spring")
        bottom.semilogx(frequency, dataset["phase"].values, color=color, linestyle=style)
    for resonance in np.atleast_1d(datasets[0].attrs["resonances"]):
        top.axvline(resonance, color="0.5", linewidth=0.8)
        top.annotate(f"{resonance:.0f} Hz", (resonance, top.get_ylim()[1]), fontsize=8,
                     rotation=90, va="top", ha="right")
    top.set_ylabel("speed / voltage [m/s/V]")
    top.set_title(f"{datasets[0].attrs['motor']}: oscillating-mass speed per volt")
    top.legend(loc="lower left", fontsize=8)
    top.grid(alpha=0.3, which="both")
    bottom.set_ylabel("phase [deg]")
    bottom.set_xlabel("frequency [Hz]")
    bottom.set_yticks([-180, -90, 0, 90, 180])
    bottom.grid(alpha=0.3, which="both")
    return finish(figure, path)

"""Drive signals side by side: speed, force, current and noise (§6.2.3, Fig.6.11, Fig.6.13).

Each signal runs on the same motor; per signal the comparison gives

- the steady no-load speed with the signal as given and reversed (``speed_forward``,
  ``speed_backward``, signed: a signal whose harmonics meet a structural resonance can drive the
  motor against its nominal direction, which the signs show);
- the blocked force of each of the two drives along its own direction of travel, from the
  hanging-mode load curve (Fig.6.12, :mod:`~stickslip.experiments.loadcurve`); 0 N when the
  motor only creeps (:data:`STALLED_STEP_SHARE`);
- the peak current into the piezo (:func:`stickslip.electrical.drive_power`, ideal edges slewed
  at the amplifier's current limit);
- the sound level (:func:`stickslip.noise.relative_estimate`), calibrated when a calibration is
  given: the calibration signal must then be among the signals run.

The thesis measured, at 30 cm (Fig.6.13): x² ≈ 80 dBA, 7.5 mm/s, 2 N; QST-2f ≈ 61 dBA, 1.5 mm/s,
0.5 N; QST-3f ≈ 64 dBA, 7.5 mm/s, 1 N (:data:`THESIS_FIG_6_13`, plotted for reference).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import noise
from ..electrical import drive_power
from ..errors import ConfigError, SimulationError
from ..motor import Motor
from ..signals import Signal, make_signal
from .batch import steady_speeds
from .loadcurve import default_spring_stiffness, load_curve, stroke, unloaded_run

# A step below this share of the actuator's stroke at the drive amplitude (Eq.1.6) counts as
# stalled: such creep has no useful load curve (0.4 µm on SPA35XS at 150 V, 0.3 mm/s at 800 Hz),
# and against a soft spring it would take tens of thousands of periods to stall.
STALLED_STEP_SHARE = 0.01
SOFTER_SPRING = 10.0  # the retry spring of a drive too weak for the default one (blocked_force)
SPECTRUM_HARMONICS = 20  # lines of each signal in the FFT figure (Fig.6.11 shows ~20)
_VOLTAGE_SAMPLES = 4096  # per period, to find a waveform's extremes


@dataclass(frozen=True)
class ThesisPoint:
    """One signal of Fig.6.13: sound level at 30 cm, no-load speed, blocked force."""

    label: str
    dba: float
    speed: float  # [m/s]
    force: float  # [N]


THESIS_FIG_6_13 = (
    ThesisPoint("x² (thesis)", 80.0, 7.5e-3, 2.0),
    ThesisPoint("QST-2f (thesis)", 61.0, 1.5e-3, 0.5),
    ThesisPoint("QST-3f (thesis)", 64.0, 7.5e-3, 1.0),
)


# -- amplifier limits --------------------------------------------------------------------------
def voltage_excess(signal: Signal, motor: Motor) -> float:
    """How far [V] the waveform leaves the actuator's voltage range (<= 0: inside it), beyond a
    rounding tolerance of 1e-9 of the range (a pattern normalised to the full range is inside)."""
    time = np.arange(_VOLTAGE_SAMPLES) * signal.period / _VOLTAGE_SAMPLES
    voltage = signal.voltage(time)
    actuator = motor.actuator
    span = actuator.max_voltage - actuator.min_voltage
    return float(max(voltage.max() - actuator.max_voltage, actuator.min_voltage - voltage.min())
                 - 1e-9 * span)


def current_excess(signal: Signal, motor: Motor) -> float:
    """How far [A] the smooth parts' C·max|dV/dt| exceed the current limit (<= 0: within it).

    Ideal edges are left out: the amplifier slews them at I_lim/C by design (§1.3.1.2).
    """
    return motor.actuator.capacitance * signal.peak_slope() - motor.amplifier.current_limit


def check_drive(motor: Motor) -> None:
    """Refuse a drive the amplifier cannot deliver: outside the voltage range, or a smooth part
    steeper than the current limit allows (one-line errors naming the field)."""
    signal, actuator = motor.drive, motor.actuator
    if voltage_excess(signal, motor) > 0:
        time = np.arange(_VOLTAGE_SAMPLES) * signal.period / _VOLTAGE_SAMPLES
        voltage = signal.voltage(time)
        raise ConfigError(
            f"signal {signal.name!r}: amplitude/coefficients give {voltage.min():.4g}.."
            f"{voltage.max():.4g} V, outside the actuator's range {actuator.min_voltage:g}.."
            f"{actuator.max_voltage:g} V")
    if current_excess(signal, motor) > 0:
        raise ConfigError(
            f"signal {signal.name!r}: its steepest smooth part needs "
            f"{actuator.capacitance * signal.peak_slope():.3g} A, above amplifier.current_limit "
            f"{motor.amplifier.current_limit:g} A; lower the frequency or the amplitude")


# -- the comparison ----------------------------------------------------------------------------
@dataclass(frozen=True)
class SignalPerformance:
    """One signal on the motor (SI): see the module docstring."""

    signal: Signal
    speed_forward: float  # [m/s] signed, signal as given
    speed_backward: float  # [m/s] signed, signal reversed
    force_forward: float  # [N] blocked force along the given signal's travel; NaN: not computed
    force_backward: float  # [N] the same for the reversed signal
    peak_current: float  # [A]
    noise: noise.NoiseEstimate
    # The signal as given drives the motor backwards (a resonance inverts its shape).
    against_nominal_direction: bool

    @property
    def label(self) -> str:
        """Legend label: signal name, dead time and frequency."""
        delay = f" +{self.signal.dead_time * 1e3:.3g} ms" if self.signal.dead_time and \
            not self.signal.name.endswith("-delay") else ""
        return f"{self.signal.name}{delay} @ {self.signal.frequency:g} Hz"

    def to_dict(self) -> dict:
        """Plain JSON content of this result (SI)."""
        return {
            "label": self.label,
            "signal": self.signal.to_dict(),
            "speed_forward": self.speed_forward,
            "speed_backward": self.speed_backward,
            "force_forward": self.force_forward,
            "force_backward": self.force_backward,
            "peak_current": self.peak_current,
            "against_nominal_direction": self.against_nominal_direction,
            "dba": self.noise.dba,
            "calibrated": self.noise.calibrated,
            "unit": self.noise.unit,
            "acoustic_fundamental": self.noise.acoustic_fundamental,
            "dominant_bands": [band.nominal for band, _ in self.noise.dominant_bands()],
        }


@dataclass(frozen=True)
class SignalComparison:
    """Performance of several drive signals on one motor (Fig.6.13), one row each."""

    motor: str
    rows: tuple[SignalPerformance, ...]
    calibration: str | None

    @property
    def calibrated(self) -> bool:
        """True when the noise levels are calibrated to measured dBA."""
        return self.calibration is not None

    def row(self, name: str) -> SignalPerformance:
        """The first row whose signal is called ``name``."""
        for row in self.rows:
            if row.signal.name == name:
                return row
        raise ConfigError(f"signal {name!r} is not in this comparison")

    def to_dict(self) -> dict:
        """Plain JSON content of this result (SI)."""
        return {"motor": self.motor, "calibrated": self.calibrated,
                "calibration": self.calibration, "distance": self.rows[0].noise.distance,
                "signals": [row.to_dict() for row in self.rows],
                "thesis_fig_6_13": [vars(point) for point in THESIS_FIG_6_13]}

    def table(self) -> str:
        """A plain-text table, mm/s, N, mA and dB(A), with the thesis' Fig.6.13 below."""
        unit = self.rows[0].noise.unit
        header = (f"{'signal':<28} {'v+ mm/s':>8} {'v- mm/s':>8} {'F+ N':>6} {'F- N':>6} "
                  f"{'I mA':>6} {unit:>16} {'f0 Hz':>7}")
        lines = [f"{self.motor}, {self.rows[0].noise.distance * 100:g} cm", header,
                 "-" * len(header)]
        for row in self.rows:
            lines.append(
                f"{row.label:<28} {row.speed_forward * 1e3:8.2f} {row.speed_backward * 1e3:8.2f} "
                f"{_force_cell(row.force_forward)} {_force_cell(row.force_backward)} "
                f"{row.peak_current * 1e3:6.0f} {row.noise.dba:16.1f} "
                f"{row.noise.acoustic_fundamental:7.0f}")
        lines.append("thesis Fig.6.13: " + "; ".join(
            f"{p.label.split(' ')[0]} {p.dba:g} dBA, {p.speed * 1e3:g} mm/s, {p.force:g} N"
            for p in THESIS_FIG_6_13))
        return "\n".join(lines)


def _force_cell(force: float) -> str:
    """A blocked force [N] in the table's six columns; "-" where it was not computed."""
    return f"{force:6.2f}" if math.isfinite(force) else f"{'-':>6}"


def named_signals(motor: Motor, names, *, frequency: float | None = None,
                  amplitude: float | None = None) -> list[Signal]:
    """Signals by name at ``frequency``/``amplitude`` (default: the motor's drive), each with its
    default dead time (one pattern for the "-delay" names); Signal objects pass through."""
    frequency = motor.drive.frequency if frequency is None else frequency
    amplitude = motor.drive.amplitude if amplitude is None else amplitude
    return [name if isinstance(name, Signal)
            else make_signal(name, frequency=frequency, amplitude=amplitude) for name in names]


def creep_step(motor: Motor) -> float:
    """Largest step per period [m] that is only creep (see STALLED_STEP_SHARE)."""
    return STALLED_STEP_SHARE * stroke(motor)


def stalled(motor: Motor, speed: float) -> bool:
    """Whether a steady ``speed`` [m/s] of ``motor``'s drive is only creep."""
    return abs(speed) * motor.drive.period < creep_step(motor)


def blocked_force(motor: Motor, speed: float) -> float:
    """Blocked force [N] of ``motor``'s drive along the way it travels, which its steady
    ``speed`` [m/s] tells (0 N when :func:`stalled`).

    A drive whose force is too small for the default spring to resolve its curve near zero
    force (QST-2f on SPA-noise: 0.015 N against a 97 N/m spring) is measured again on a spring
    SOFTER_SPRING times softer; the result does not depend on a soft enough spring.
    """
    if stalled(motor, speed):
        return 0.0
    try:
        return load_curve(motor, 1).blocked_force
    except SimulationError:
        soft = default_spring_stiffness(unloaded_run(motor, 1)) / SOFTER_SPRING
        return load_curve(motor, 1, spring_stiffness=soft).blocked_force


def compare_signals(motor: Motor, signals, *, frequency: float | None = None,
                    amplitude: float | None = None, calibration=None, housing=None,
                    distance: float = noise.REFERENCE_DISTANCE, include_friction: bool = False,
                    periods: int | None = None, forces: bool = True,
                    progress=None) -> SignalComparison:
    """Run each of ``signals`` (names or Signal objects) on ``motor`` and tabulate them.

    ``periods``: drive periods of each noise estimate after settling (:func:`noise.estimate_noise`).
    ``forces=False`` skips the load curves (the expensive part; forces are then NaN, "-" in the
    table). ``progress``: a wrapper of the list of signals as they run (a tqdm bar).
    """
    drives = named_signals(motor, signals, frequency=frequency, amplitude=amplitude)
    if not drives:
        raise ConfigError("signals: give at least one signal to compare")
    if isinstance(calibration, str):
        calibration = noise.Calibration.parse(calibration)
    if calibration is not None:
        noise.calibration_reference([d.to_dict() for d in drives], calibration)
    motors = [motor.with_drive(drive) for drive in drives]
    for candidate in motors:
        check_drive(candidate)
    estimates = [noise.relative_estimate(m, housing=housing, include_friction=include_friction,
                                         periods=periods) for m in motors]
    if calibration is not None:
        estimates = noise.calibrate(estimates, calibration)
    rows = []
    pairs = list(zip(motors, estimates))
    for candidate, estimate in (pairs if progress is None else progress(pairs)):
        drive = candidate.drive
        reverse = candidate.with_drive(drive.reversed())
        forward_speed, backward_speed = (s.mean_speed for s in steady_speeds([candidate, reverse]))
        if not (math.isfinite(forward_speed) and math.isfinite(backward_speed)):
            raise SimulationError(f"{motor.name}: the steady-speed run of {drive.name} failed")
        force_forward = blocked_force(candidate, forward_speed) if forces else math.nan
        force_backward = blocked_force(reverse, backward_speed) if forces else math.nan
        current = drive_power(drive, capacitance=candidate.actuator.capacitance,
                              current_limit=candidate.amplifier.current_limit).peak_current
        backwards = forward_speed < 0 and not stalled(candidate, forward_speed)
        rows.append(SignalPerformance(drive, forward_speed, backward_speed, force_forward,
                                      force_backward, current, estimate.at_distance(distance),
                                      backwards))
    return SignalComparison(motor.name, tuple(rows),
                            None if calibration is None else str(calibration))


# -- figures -----------------------------------------------------------------------------------
def plot_tradeoff(comparison: SignalComparison, path) -> None:
    """No-load speed and blocked force against the sound level (Fig.6.13 as a trade-off).

    Each signal is the mean of its two directions, the bar spans them; the thesis' points share
    the axes only on a calibrated scale.
    """
    from ..plotting import _pyplot, finish

    plt = _pyplot()
    figure, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5))
    unit = comparison.rows[0].noise.unit
    for row in comparison.rows:
        speeds = np.abs([row.speed_forward, row.speed_backward]) * 1e3
        forces = np.array([row.force_forward, row.force_backward])
        for axis, values in ((left, speeds), (right, forces)):
            if np.all(np.isfinite(values)):
                axis.errorbar(row.noise.dba, values.mean(), yerr=[[values.mean() - values.min()],
                              [values.max() - values.mean()]], fmt="o", capsize=3,
                              label=row.label)
    if comparison.calibrated:
        for point, marker in zip(THESIS_FIG_6_13, ("s", "^", "D")):
            left.plot(point.dba, point.speed * 1e3, marker, mfc="none", color="0.4",
                      label=point.label)
            right.plot(point.dba, point.force, marker, mfc="none", color="0.4", label=point.label)
    else:
        right.annotate("relative scale: calibrate to compare with the thesis", (0.02, 0.95),
                       xycoords="axes fraction", fontsize=8, color="0.4")
    left.set_ylabel("no-load speed [mm/s]")
    right.set_ylabel("blocked force [N]")
    for axis in (left, right):
        axis.set_xlabel(f"sound level at {comparison.rows[0].noise.distance * 100:g} cm [{unit}]")
        axis.grid(alpha=0.3)
    left.legend(fontsize=7)
    figure.suptitle(f"{comparison.motor}: signal trade-off (Fig.6.13)")
    finish(figure, path)


def plot_signal_spectra(signals, path, harmonics: int = SPECTRUM_HARMONICS) -> None:
    """Each signal over two periods and its line spectrum |c_n| = √(a_n² + b_n²) (Fig.6.11)."""
    from ..plotting import _pyplot, finish

    plt = _pyplot()
    figure, axes = plt.subplots(len(signals), 2, figsize=(10, 2.4 * len(signals)),
                                squeeze=False)
    for (trace, lines), signal in zip(axes, signals):
        time = np.linspace(0.0, 2 * signal.period, 1001)
        trace.plot(time * 1e3, signal.voltage(time), color="0.2")
        trace.set_ylabel("voltage [V]")
        trace.set_title(f"{signal.name} @ {signal.frequency:g} Hz", fontsize=9)
        _, a_n, b_n = signal.fourier(harmonics)
        frequency = np.arange(1, harmonics + 1) / signal.period
        lines.stem(frequency, np.hypot(a_n, b_n), basefmt=" ")
        lines.set_ylabel("|c_n| [V]")
        for axis in (trace, lines):
            axis.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [ms]")
    axes[-1, 1].set_xlabel("frequency [Hz]")
    finish(figure, path)

"""Drive signals of piezoelectric inertia motors and their spectra (§2.2.2, Table 2.1, §6.2.3–6.2.4).

A signal repeats a *pattern* of duration ``a = 1/frequency``, optionally followed by a dead time
``b`` at 0 V (Eq.6.6–6.7), so its period is ``a + b``. Waveforms span [0, ΔV] with
ΔV = ``amplitude`` unless said otherwise. ``direction = -1`` makes the motor step the other way
(§2.2.2, "vice versa in the reverse direction") by negating the actuator's acceleration: the
pattern is mirrored in time (``t -> a - t`` inside the pattern; the dead time stays at the end),
which for sawtooth, cycloid and QST patterns is the voltage mirror ΔV - V up to a time shift, so
they still start at 0 V; the x² pattern and the general harmonic one, whose time mirror is not
their voltage mirror, are mirrored in voltage (Fig.2.12).

Every signal is an immutable dataclass with the same interface (``voltage``, ``derivative``,
``breakpoints``, ``jumps``, ``fourier``, ``reversed``, ``to_dict``). Build them by registry name with
:func:`make_signal`, or from a file with :func:`load_signal`::

    signal = make_signal("x2", frequency="1 kHz", amplitude="150 V")
    a0, a_n, b_n = signal.fourier(20)          # Eq.6.8–6.10

Values at a breakpoint are those just after it (right-continuous); times within 1e-12 of a pattern
or period boundary count as on it.
"""

from __future__ import annotations

import dataclasses
import json
import math
import numbers
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .inputs import read_text
from .outputs import write_text
from .errors import ConfigError, FileFormatError, unknown_name
from .units import bounded, non_negative, positive, quantity

# Eq.6.4 with the QST-2f shape: sin θ + 1/3·sin(2θ + Φ), Φ = π (Eq.6.6 writes it as −1/3·sin 2θ).
QST2_COEFFICIENTS = (1.0, 1.0 / 3.0)
QST2_PHASES = (0.0, math.pi)

# QST-3f (Table 6.2 is an image): assumption, the QST-2f terms plus c3·sin 3θ in phase with the
# sawtooth series (sin θ − sin 2θ/2 + sin 3θ/3 − ...), c3 chosen so that
# stick_slip_acceleration_ratio gives 4, the value §6.2.3.2 quotes (the same measure gives 3.06
# for QST-2f, the thesis' "3"). Of the two c3 that give 4, 0.0169 and 0.1614, the larger is kept:
# a 1.7 % harmonic could not explain the five-fold speed gain of Fig.6.13.
QST3_COEFFICIENTS = (1.0, 1.0 / 3.0, 0.16138)
QST3_PHASES = (0.0, math.pi, 0.0)

# Eq.6.11 with C = 1 and D = 0.34 (§6.2.4). D replaces the 1/3 of Eq.6.4 rather than multiplying
# it: the modes give 2.78 and 2.76 µm at full voltage, so a 1/3 displacement ratio needs a voltage
# ratio 1/3·2.78/2.76 = 0.336 ≈ 0.34; reading Eq.6.11 literally (D·1/3) would give 1/9.
ULTRASONIC_FIRST_MODE_WEIGHT = 1.0
ULTRASONIC_SECOND_MODE_WEIGHT = 0.34

# "qst2-delay" is "qst2" with a dead time (Eq.6.6), "x2-delay" is "x2" with one (Eq.6.7).
_DELAY_ALIASES = {"x2-delay": "x2", "qst2-delay": "qst2", "qst3-delay": "qst3"}

# Physical range of a drive. assumption: inertia motors run from quasi-static (mHz) to
# ultrasonic patterns (the thesis: 100 Hz - 20 kHz); outside, periods overflow the time grid.
FREQUENCY_RANGE = (1e-3, 1e7)  # [Hz]
AMPLITUDE_RANGE = (1e-6, 1e5)  # [V]
MAX_DEAD_TIME = 1e3  # [s]

_BOUNDARY_TOLERANCE = 1e-12  # relative: a time this close to a boundary is on it
MAX_TABULATED_PERIOD = 1e6  # [s] assumption: a sampled drive period is shorter than 11 days
_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(16)


_PEAK_SLOPE_PER_HERTZ: dict = {}  # shape -> peak |dV/dt| per hertz (Signal.peak_slope)
_PEAK_SLOPE_CACHE = 256
_CANONICAL_FREQUENCY = 1000.0  # [Hz] where a shape's peak slope is searched
_CANONICAL_AMPLITUDE = 1.0  # [V] and at which amplitude


@dataclass(frozen=True, kw_only=True)
class Signal:
    """A periodic drive voltage: a pattern of duration 1/frequency, then ``dead_time`` at 0 V.

    Subclasses define the forward pattern shape ``_shape(τ)`` on τ ∈ [0, 1] (continuous there),
    its slope ``_shape_slope(τ)`` = dV/dτ, the τ inside the pattern where the shape is piecewise
    (``_interior_breaks``), and whether the pattern joins smoothly onto itself (``_smooth_join``).
    """

    name: str
    frequency: float  # [Hz] pattern repetition f = 1/a
    amplitude: float  # [V] ΔV, peak to peak
    dead_time: float = 0.0  # [s] b, 0 V after each pattern (Eq.6.6/6.7)
    direction: int = 1  # +1, or -1 for the pattern mirrored in time

    _smooth_join = False
    # Reverse by V -> ΔV - V instead of the time mirror (see ParabolicSignal).
    _reverses_by_voltage_mirror = False

    def __post_init__(self):
        if SIGNALS.get(self.name) is not type(self):
            raise ConfigError(f"name: {self.name!r} is not a name of {type(self).__name__}")
        _set(self, "frequency", positive(_number(self.frequency, "frequency"), "frequency"))
        _set(self, "amplitude", positive(_number(self.amplitude, "amplitude"), "amplitude"))
        _set(self, "dead_time", non_negative(_number(self.dead_time, "dead_time"), "dead_time"))
        bounded(self.frequency, "frequency", *FREQUENCY_RANGE, "Hz")
        bounded(self.amplitude, "amplitude", *AMPLITUDE_RANGE, "V")
        bounded(self.dead_time, "dead_time", 0.0, MAX_DEAD_TIME, "s")
        if isinstance(self.direction, bool) or not isinstance(self.direction, numbers.Integral) \
                or self.direction not in (1, -1):
            raise ConfigError(f"direction: must be +1 or -1, got {self.direction!r}")
        _set(self, "direction", int(self.direction))
        if self.name in _DELAY_ALIASES and self.dead_time == 0:
            raise ConfigError(
                f"dead_time: signal {self.name!r} needs a dead time > 0 "
                f"(use {_DELAY_ALIASES[self.name]!r} without one)"
            )

    # -- the pattern, to be defined by each signal -------------------------------------------
    def _shape(self, tau):
        raise NotImplementedError

    def _shape_slope(self, tau):
        raise NotImplementedError

    def _interior_breaks(self) -> tuple[float, ...]:
        return ()

    def _pattern_fourier(self, harmonics: int):
        """Closed-form (a0, a_n, b_n) of the forward signal, or None to integrate numerically."""
        return None

    # -- shared interface ---------------------------------------------------------------------
    @property
    def pattern_duration(self) -> float:
        """a = 1/f [s]."""
        return 1.0 / self.frequency

    @property
    def period(self) -> float:
        """a + b [s]."""
        return self.pattern_duration + self.dead_time

    @property
    def slow_phase_fraction(self) -> float:
        """Share of the pattern spent in the slow (stick) phase."""
        raise NotImplementedError

    @property
    def _voltage_mirrored(self) -> bool:
        return self.direction < 0 and self._reverses_by_voltage_mirror

    @property
    def _time_mirrored(self) -> bool:
        return self.direction < 0 and not self._reverses_by_voltage_mirror

    def _pattern_phase(self, t):
        """Forward-shape coordinate τ at times ``t`` and whether ``t`` lies in the pattern."""
        period = self.period
        if isinstance(t, float):  # one time (a root search of the slew windows): no arrays
            time_in_period = t % period
            if period - time_in_period <= _BOUNDARY_TOLERANCE * period:
                time_in_period = 0.0
            tau = time_in_period * self.frequency
            if abs(tau - 1.0) <= _BOUNDARY_TOLERANCE:
                tau = 1.0
            in_pattern = tau < 1.0 if self.dead_time > 0 else True
            return (1.0 - tau if self._time_mirrored else tau), in_pattern
        time_in_period = np.mod(np.asarray(t, dtype=float), period)
        time_in_period = np.where(
            period - time_in_period <= _BOUNDARY_TOLERANCE * period, 0.0, time_in_period
        )
        tau = time_in_period * self.frequency
        tau = np.where(np.abs(tau - 1.0) <= _BOUNDARY_TOLERANCE, 1.0, tau)
        in_pattern = tau < 1.0 if self.dead_time > 0 else np.ones_like(tau, dtype=bool)
        if self._time_mirrored:
            tau = 1.0 - tau
        return tau, in_pattern

    def voltage(self, t) -> np.ndarray:
        """Commanded voltage [V] at times ``t`` [s] (vectorised, periodic)."""
        tau, in_pattern = self._pattern_phase(t)
        forward = np.where(in_pattern, self._shape(tau), 0.0)
        return self.amplitude - forward if self._voltage_mirrored else forward

    def derivative(self, t) -> np.ndarray:
        """dV/dt [V/s] at times ``t`` (an ideal edge is not in it: see :meth:`jumps`)."""
        tau, in_pattern = self._pattern_phase(t)
        sign = -1.0 if self.direction < 0 else 1.0
        return np.where(in_pattern, sign * self.frequency * self._shape_slope(tau), 0.0)

    def breakpoints(self) -> np.ndarray:
        """Times in [0, period) where the waveform is not smooth (V, dV/dt or d²V/dt² may jump).

        They are the boundaries of its piecewise definition: the corners inside the pattern, the
        start and end of the pattern when there is a dead time, and t = 0 when the pattern does
        not join smoothly onto itself. A step-size control aligns steps with them.
        """
        interior = np.asarray(self._interior_breaks(), dtype=float)
        if self._time_mirrored:
            interior = 1.0 - interior
        times = list(interior * self.pattern_duration)
        if self.dead_time > 0:
            times += [0.0, self.pattern_duration]
        elif not self._smooth_join:
            times.append(0.0)
        return np.unique(np.asarray(times, dtype=float))

    def jumps(self) -> tuple[tuple[float, float], ...]:
        """Instantaneous voltage steps ``(time, V_after - V_before)`` within one period.

        A pattern shape is continuous, so steps can only happen where the pattern starts or ends.
        """
        first, last = (1.0, 0.0) if self._time_mirrored else (0.0, 1.0)
        start = float(self._shape(np.asarray(first)))
        end = float(self._shape(np.asarray(last)))
        if self.dead_time > 0:
            steps = [(0.0, start), (self.pattern_duration, -end)]
        else:
            steps = [(0.0, start - end)]
        if self._voltage_mirrored:
            steps = [(time, -size) for time, size in steps]
        threshold = _BOUNDARY_TOLERANCE * self.amplitude
        return tuple((time, size) for time, size in steps if abs(size) > threshold)

    def peak_slope(self) -> float:
        """Largest |dV/dt| [V/s] over the smooth parts of the waveform (ideal edges excluded).

        dV/dt = f·dV/dτ (:meth:`derivative`) and the shape spans [0, ΔV]: the peak per hertz
        and volt is the shape's alone, whatever the frequency and amplitude, so it is found
        once per shape (at 1 kHz, 1 V) and scaled; a sweep over frequencies and voltages (a
        speed map) shares it."""
        if type(self).derivative is not Signal.derivative:  # a shape not in τ: searched as is
            return self._searched_peak_slope()
        key = (type(self),) + tuple((f.name, getattr(self, f.name)) for f in dataclasses.fields(self)
                                    if f.name not in ("frequency", "amplitude"))
        per_hertz_volt = _PEAK_SLOPE_PER_HERTZ.get(key)
        if per_hertz_volt is None:
            try:
                canonical = dataclasses.replace(self, frequency=_CANONICAL_FREQUENCY,
                                                amplitude=_CANONICAL_AMPLITUDE)
            except ConfigError:  # a shape bound to its frequency range
                return self._searched_peak_slope()
            per_hertz_volt = canonical._searched_peak_slope() / (_CANONICAL_FREQUENCY
                                                                 * _CANONICAL_AMPLITUDE)
            if len(_PEAK_SLOPE_PER_HERTZ) >= _PEAK_SLOPE_CACHE:
                _PEAK_SLOPE_PER_HERTZ.clear()
            _PEAK_SLOPE_PER_HERTZ[key] = per_hertz_volt
        return self.frequency * self.amplitude * per_hertz_volt

    def _searched_peak_slope(self) -> float:
        edges = _period_edges(self)
        inset = 1e-9 * np.diff(edges)  # one-sided limits at the ends of each smooth piece
        return max(
            (largest_magnitude(self.derivative, np.linspace(start + gap, stop - gap, 513))
             for start, stop, gap in zip(edges[:-1], edges[1:], inset) if stop > start),
            default=0.0,  # no smooth piece: every change is an edge
        )

    def fourier(self, harmonics: int) -> tuple[float, np.ndarray, np.ndarray]:
        """(a0, a_n, b_n) for n = 1..harmonics over one period (Eq.6.8–6.9).

        The series is in cos/sin(2πn t/period). Closed forms where they exist (x² with any dead
        time, which contains Eq.6.10; every harmonic signal, QST included), else a Gauss–Legendre
        quadrature split at the breakpoints, exact to rounding for these piecewise-smooth shapes.
        """
        if isinstance(harmonics, bool) or not isinstance(harmonics, (int, np.integer)):
            raise ConfigError(f"harmonics: must be an integer, got {harmonics!r}")
        if harmonics < 1:
            raise ConfigError(f"harmonics: must be >= 1, got {harmonics}")
        forward = self._pattern_fourier(int(harmonics))
        if forward is None:
            return _numeric_fourier(self, int(harmonics))
        a0, a_n, b_n = forward
        if self.direction > 0:
            return a0, a_n, b_n
        if self._voltage_mirrored:
            return self.amplitude - a0, -a_n, -b_n
        # V_rev(t) = V(a - t): time reversal conjugates a_n - i·b_n, the shift by a rotates it.
        n = np.arange(1, harmonics + 1)
        shift = np.exp(-2j * np.pi * n * self.pattern_duration / self.period)
        rotated = np.conj(a_n - 1j * b_n) * shift
        return a0, rotated.real, -rotated.imag

    def voltage_range(self) -> tuple[float, float]:
        """(lowest, highest) voltage of the waveform [V]: it spans [0, ΔV]."""
        return 0.0, self.amplitude

    def reversed(self) -> "Signal":
        """The same signal driving the other way (see the module docstring)."""
        return dataclasses.replace(self, direction=-self.direction)

    def to_dict(self) -> dict:
        """Content of a signal file: SI floats, lists, booleans and the registry name as "type"."""
        content = {
            "type": self.name,
            "frequency": self.frequency,
            "amplitude": self.amplitude,
            "dead_time": self.dead_time,
            "direction": self.direction,
        }
        for name in _parameter_names(type(self)):
            value = getattr(self, name)
            content[name] = list(value) if isinstance(value, tuple) else value
        return content


@dataclass(frozen=True, kw_only=True)
class _RiseAndReturnSignal(Signal):
    """A rise over ``slow_phase_fraction`` r of the pattern, then a linear return to 0 V over the
    rest; subclasses give the rise u -> [0, 1] on u = τ/r and its slope (Table 2.1)."""

    slow_phase_fraction: float = 0.9

    def __post_init__(self):
        super().__post_init__()
        _set(self, "slow_phase_fraction",
             _fraction(self.slow_phase_fraction, "slow_phase_fraction"))

    def _rise(self, u):
        raise NotImplementedError

    def _rise_slope(self, u):
        raise NotImplementedError

    def _shape(self, tau):
        r = self.slow_phase_fraction
        return self.amplitude * np.where(tau < r, self._rise(tau / r), (1.0 - tau) / (1.0 - r))

    def _shape_slope(self, tau):
        r = self.slow_phase_fraction
        return self.amplitude * np.where(tau < r, self._rise_slope(tau / r) / r, -1.0 / (1.0 - r))

    def _interior_breaks(self):
        return (self.slow_phase_fraction,)


@dataclass(frozen=True, kw_only=True)
class SawtoothSignal(_RiseAndReturnSignal):
    """Linear rise over ``slow_phase_fraction`` of the pattern, linear fall over the rest (Table 2.1-a)."""

    def _rise(self, u):
        return u

    def _rise_slope(self, u):
        return np.ones_like(u)


@dataclass(frozen=True, kw_only=True)
class ParabolicSignal(Signal):
    """Parabolic rise then instant drop, V = ΔV·(ft − int(ft))² (Eq.6.5; Table 2.1-b).

    With a dead time it is Eq.6.7 ("x2-delay"); the rise has constant acceleration 2ΔV f².
    Reversed, it is mirrored in voltage, V -> ΔV - V: a parabolic fall from ΔV with constant
    deceleration, then a jump back up (Fig.2.12, "150 V -> 0 V"), so the actuator's acceleration
    is exactly negated and a symmetric motor runs backwards at the same speed. The time mirror
    ΔV·(1 - τ)² would instead start the slow phase at full slope and make the moving mass slip.
    """

    _reverses_by_voltage_mirror = True

    @property
    def slow_phase_fraction(self) -> float:
        """The whole pattern is the slow rise; the drop is instant."""
        return 1.0

    def _shape(self, tau):
        return self.amplitude * tau**2

    def _shape_slope(self, tau):
        return 2.0 * self.amplitude * tau

    def _pattern_fourier(self, harmonics):
        # Closed form of Eq.6.9 for ΔV(t/a)² on [0, a) and 0 on [a, a + b); k = 2πn·a/(a + b).
        # b = 0 gives Eq.6.10: a_n = ΔV/(πn)², b_n = −ΔV/(πn) (the thesis prints −ΔV/n, a typo);
        # b = a gives its second series, cos/sin(πn f t).
        share = self.pattern_duration / self.period
        k = 2.0 * np.pi * np.arange(1, harmonics + 1) * share
        sin_k, cos_k = np.sin(k), np.cos(k)
        cosine_moment = sin_k / k + 2.0 * cos_k / k**2 - 2.0 * sin_k / k**3  # ∫τ² cos kτ dτ
        sine_moment = -cos_k / k + 2.0 * sin_k / k**2 + 2.0 * (cos_k - 1.0) / k**3  # ∫τ² sin kτ dτ
        scale = 2.0 * share * self.amplitude
        return self.amplitude * share / 3.0, scale * cosine_moment, scale * sine_moment


@dataclass(frozen=True, kw_only=True)
class CycloidSignal(_RiseAndReturnSignal):
    """Cycloidal rise then fast linear return (Table 2.1-h, Renner et al. 1990).

    Over the slow phase, u = t/(r·a) ∈ [0, 1): V = ΔV·(u − sin(2πu)/(2π)), whose velocity
    ΔV/(r·a)·(1 − cos 2πu) starts and ends at zero (no acceleration jump at the start of the rise);
    then V falls linearly from ΔV to 0 over the remaining (1 − r)·a.
    """

    def _rise(self, u):
        return u - np.sin(2.0 * np.pi * u) / (2.0 * np.pi)

    def _rise_slope(self, u):
        return 1.0 - np.cos(2.0 * np.pi * u)


@dataclass(frozen=True, kw_only=True)
class _SeriesSignal(Signal):
    """A pattern V = offset + Σ_k c_k·sin(kθ + φ_k), θ = 2πτ: the basis of every smooth signal.

    Normalised (Eq.6.4): θ is shifted so the pattern starts at its minimum (φ of Eq.6.4), scaled by
    A = ΔV/(max − min) and offset by B so the minimum is 0 V; ``offset`` is then irrelevant. Not
    normalised: V = ΔV·(offset + Σ c_k sin(kθ + φ_k)) literally (A = ΔV, B = offset).
    """

    _smooth_join = True
    # (level [V], amplitudes [V], phases [rad], τ of the minimum, slow-phase fraction)
    _terms: tuple = field(init=False, repr=False, compare=False)

    def _raw_series(self) -> tuple[tuple[float, ...], tuple[float, ...], float, bool]:
        """(coefficients, phases, offset, normalise) of the pattern before scaling."""
        raise NotImplementedError

    def __post_init__(self):
        super().__post_init__()
        _set(self, "_terms", _series_terms(*self._raw_series(), self.amplitude))

    @property
    def slow_phase_fraction(self) -> float:
        """Share of the pattern from its minimum to its maximum (the rise)."""
        return self._terms[4]

    def _evaluate(self, tau, order: int):
        """d^order/dτ^order of the pattern shape."""
        level, amplitudes, phases = self._terms[:3]
        theta = 2.0 * np.pi * np.asarray(tau, dtype=float)
        total = np.full_like(theta, level if order == 0 else 0.0)
        for k, (amplitude, phase) in enumerate(zip(amplitudes, phases), start=1):
            # d^m/dθ^m sin(kθ + φ) = k^m sin(kθ + φ + mπ/2)
            total = total + amplitude * (2.0 * np.pi * k) ** order * np.sin(
                k * theta + phase + order * np.pi / 2.0)
        return total

    def _shape(self, tau):
        return self._evaluate(tau, 0)

    def _shape_slope(self, tau):
        return self._evaluate(tau, 1)

    def second_derivative(self, t) -> np.ndarray:
        """d²V/dt² [V/s²] at times ``t`` (mirroring in time leaves it unchanged)."""
        tau, in_pattern = self._pattern_phase(t)
        return np.where(in_pattern, self.frequency**2 * self._evaluate(tau, 2), 0.0)

    def _pattern_fourier(self, harmonics):
        # V = level + Σ A_k sin(ω_k t + φ_k) on [0, a), ω_k = 2πk/a, and 0 on [a, a + b).
        level, amplitudes, phases = self._terms[:3]
        a, period = self.pattern_duration, self.period
        omega = 2.0 * np.pi * np.arange(1, len(amplitudes) + 1)[:, None] / a
        big_omega = 2.0 * np.pi * np.arange(1, harmonics + 1)[None, :] / period
        amplitudes = np.asarray(amplitudes)[:, None]
        phases = np.asarray(phases)[:, None]
        # Product to sum: sin(x)cos(y) = [sin(x+y) + sin(x−y)]/2, sin(x)sin(y) = [cos(x−y) − cos(x+y)]/2
        cosine = 0.5 * (_sine_integral(omega + big_omega, phases, a)
                        + _sine_integral(omega - big_omega, phases, a))
        sine = 0.5 * (_cosine_integral(omega - big_omega, phases, a)
                      - _cosine_integral(omega + big_omega, phases, a))
        big_omega = big_omega[0]
        a_n = level * _cosine_integral(big_omega, 0.0, a) + (amplitudes * cosine).sum(axis=0)
        b_n = level * _sine_integral(big_omega, 0.0, a) + (amplitudes * sine).sum(axis=0)
        return level * a / period, 2.0 / period * a_n, 2.0 / period * b_n


@dataclass(frozen=True, kw_only=True)
class HarmonicSignal(_SeriesSignal):
    """General N-harmonic pattern V = offset + Σ_k c_k·sin(2πkft + φ_k), k = 1..N.

    ``coefficients`` c_k and ``phases`` φ_k [rad] (default 0) are dimensionless; with
    ``normalise`` (default) the pattern is scaled to [0, ΔV] and shifted to start at its minimum,
    otherwise V = ΔV·(offset + Σ ...). The parametric family of the QST signals (Eq.6.4).
    Arbitrary phases make the pattern's time mirror differ from its voltage mirror, so it is
    reversed by the voltage mirror ΔV - V, which negates the actuator's acceleration.
    """

    _reverses_by_voltage_mirror = True

    coefficients: tuple[float, ...]
    phases: tuple[float, ...] | None = None
    offset: float = 0.0
    normalise: bool = True

    def __post_init__(self):
        coefficients = _finite_sequence(self.coefficients, "coefficients")
        if not coefficients:
            raise ConfigError("coefficients: need at least one harmonic amplitude")
        phases = (0.0,) * len(coefficients) if self.phases is None else _finite_sequence(
            self.phases, "phases")
        if len(phases) != len(coefficients):
            raise ConfigError(
                f"phases: {len(phases)} given for {len(coefficients)} coefficients; one per harmonic"
            )
        if not isinstance(self.normalise, (bool, np.bool_)):
            raise ConfigError(f"normalise: must be true or false, got {self.normalise!r}")
        _set(self, "coefficients", coefficients)
        _set(self, "phases", phases)
        _set(self, "offset", _number(self.offset, "offset"))
        _set(self, "normalise", bool(self.normalise))
        super().__post_init__()

    def _raw_series(self):
        return self.coefficients, self.phases, self.offset, self.normalise


@dataclass(frozen=True, kw_only=True)
class QuasiSawtoothSignal(_SeriesSignal):
    """Quasi-sawtooth, Eq.6.4 (QST-2f) or its three-harmonic QST-3f (§6.2.3.2), normalised.

    Smooth at every point (no acceleration peak), 0 V at start and end, spanning [0, ΔV].
    "qst2-delay"/"qst3-delay" add the dead time of Eq.6.6.
    """

    def _raw_series(self):
        if _DELAY_ALIASES.get(self.name, self.name) == "qst2":
            return QST2_COEFFICIENTS, QST2_PHASES, 0.0, True
        return QST3_COEFFICIENTS, QST3_PHASES, 0.0, True


@dataclass(frozen=True, kw_only=True)
class UltrasonicQstSignal(_SeriesSignal):
    """Ultrasonic QST, Eq.6.11: A[C·sin(ωt + φ) + D·sin(2(ωt + φ) + Φ) + B] (§6.2.4, Table 6.3).

    Its two harmonics drive the two structural modes at f and 2f; the weights C and D compensate
    the modal gains, and the phase Φ (``harmonic_phase``, default π as Eq.6.4) the modal phase
    lags, so that the *displacement* is a QST (see ULTRASONIC_SECOND_MODE_WEIGHT;
    :func:`stickslip.ultrasonic.tune_qst` computes C, D and Φ).
    """

    first_mode_weight: float = ULTRASONIC_FIRST_MODE_WEIGHT  # C
    second_mode_weight: float = ULTRASONIC_SECOND_MODE_WEIGHT  # D
    harmonic_phase: float = math.pi  # Φ [rad]

    def __post_init__(self):
        for name in ("first_mode_weight", "second_mode_weight"):
            _set(self, name, positive(_number(getattr(self, name), name), name))
        phase = _number(self.harmonic_phase, "harmonic_phase")
        if not abs(phase) <= 4 * math.pi:
            raise ConfigError(f"harmonic_phase: expected a phase within ±4π rad, got {phase!r}")
        _set(self, "harmonic_phase", phase)
        super().__post_init__()

    def _raw_series(self):
        return ((self.first_mode_weight, self.second_mode_weight), (0.0, self.harmonic_phase),
                0.0, True)


@dataclass(frozen=True, kw_only=True)
class SineSignal(_SeriesSignal):
    """Low-frequency sine for the scanning mode (§2.2.5): V = ΔV/2·(1 − cos 2πft)."""

    def _raw_series(self):
        return (1.0,), (-math.pi / 2.0,), 0.0, True


@dataclass(frozen=True, kw_only=True)
class TabulatedSignal(Signal):
    """A sampled voltage waveform, e.g. a measured amplifier output, linear between samples.

    ``times`` [s] (strictly increasing, shifted to start at 0) and ``voltages`` [V] are one
    period, repeated; the period is the last time. Each sample is a breakpoint (steps end on
    them), so the kernel sees the waveform exactly. If the last voltage differs from the first
    the waveform jumps back at each period start. ``direction = -1`` mirrors it in voltage,
    V -> V_min + V_max - V, which negates the actuator's acceleration as for x² (Fig.2.12); the
    time mirror would turn a slow rise and a fast drop into a fast rise and a slow fall.
    ``amplitude`` is the peak-to-peak span; :meth:`voltage_range` the lowest and highest sample,
    which the motor checks against the actuator's range. ``source`` names the file it came from.
    """

    times: tuple
    voltages: tuple
    source: str = ""
    name: str = field(default="tabulated", init=False)
    frequency: float = field(default=0.0, init=False)
    amplitude: float = field(default=0.0, init=False)
    dead_time: float = field(default=0.0, init=False)

    def __post_init__(self):
        times = np.asarray(_finite_sequence(self.times, "times"), dtype=float)
        voltages = np.asarray(_finite_sequence(self.voltages, "voltages"), dtype=float)
        if times.size != voltages.size:
            raise ConfigError(f"tabulated signal: {times.size} times but {voltages.size} voltages")
        if times.size < 2:
            raise ConfigError(f"tabulated signal: needs at least 2 samples, got {times.size}")
        with np.errstate(over="ignore", invalid="ignore"):
            spans = (times[-1] - times[0], voltages.max() - voltages.min())
        for name, span in zip(("times", "voltages"), spans):
            if not math.isfinite(span):
                raise ConfigError(f"{name}: the samples span more than a float can hold")
        if spans[0] > MAX_TABULATED_PERIOD:
            raise ConfigError(f"times: one period of {spans[0]:g} s, at most "
                              f"{MAX_TABULATED_PERIOD:g} s")
        original = times
        times = times - times[0]
        # Samples closer than the boundary tolerance of the period cannot be told apart.
        steps = np.diff(times)
        too_close = ~(steps > _BOUNDARY_TOLERANCE * times[-1])
        if np.any(too_close):
            index = int(np.argmax(too_close)) + 1
            raise ConfigError(f"times[{index}]: must increase, got {original[index]:g} s after "
                              f"{original[index - 1]:g} s")
        if isinstance(self.direction, bool) or self.direction not in (1, -1):
            raise ConfigError(f"direction: must be +1 or -1, got {self.direction!r}")
        _set(self, "times", tuple(times.tolist()))
        _set(self, "voltages", tuple(voltages.tolist()))
        _set(self, "direction", int(self.direction))
        _set(self, "frequency", 1.0 / float(times[-1]))
        _set(self, "amplitude", float(voltages.max() - voltages.min()))
        if self.direction < 0:  # the voltage mirror
            voltages = voltages.min() + voltages.max() - voltages
        _set(self, "_t", times)
        _set(self, "_v", voltages)

    @property
    def slow_phase_fraction(self) -> float:
        """Not defined for a sampled waveform: a ConfigError."""
        raise ConfigError("a tabulated signal has no slow-phase fraction")

    def voltage_range(self) -> tuple[float, float]:
        """(lowest, highest) sample [V]."""
        return float(np.min(self._v)), float(np.max(self._v))

    def _phase(self, t):
        period = self.period
        local = np.mod(np.asarray(t, dtype=float), period)
        return np.where(period - local <= _BOUNDARY_TOLERANCE * period, 0.0, local)

    def voltage(self, t) -> np.ndarray:
        return np.interp(self._phase(t), self._t, self._v)

    def derivative(self, t) -> np.ndarray:
        slopes = np.diff(self._v) / np.diff(self._t)
        # Right-continuous; a time within the boundary tolerance of a sample counts as on it.
        index = np.searchsorted(self._t, self._phase(t) + _BOUNDARY_TOLERANCE * self.period,
                                side="right") - 1
        return slopes[np.clip(index, 0, slopes.size - 1)]

    def breakpoints(self) -> np.ndarray:
        return np.asarray(self._t[:-1], dtype=float)

    def jumps(self) -> tuple[tuple[float, float], ...]:
        size = float(self._v[0] - self._v[-1])
        threshold = _BOUNDARY_TOLERANCE * max(abs(self._v).max(), 1e-300)
        return ((0.0, size),) if abs(size) > threshold else ()

    def peak_slope(self) -> float:
        return float(np.max(np.abs(np.diff(self._v) / np.diff(self._t))))

    def fourier(self, harmonics: int) -> tuple[float, np.ndarray, np.ndarray]:
        if isinstance(harmonics, bool) or not isinstance(harmonics, (int, np.integer)):
            raise ConfigError(f"harmonics: must be an integer, got {harmonics!r}")
        if harmonics < 1:
            raise ConfigError(f"harmonics: must be >= 1, got {harmonics}")
        return _numeric_fourier(self, int(harmonics))

    def to_dict(self) -> dict:
        return {"type": self.name, "times": list(self.times), "voltages": list(self.voltages),
                "direction": self.direction, "source": self.source}


SIGNALS: dict[str, type[Signal]] = {
    "sawtooth": SawtoothSignal,
    "x2": ParabolicSignal,
    "x2-delay": ParabolicSignal,
    "cycloid": CycloidSignal,
    "qst2": QuasiSawtoothSignal,
    "qst2-delay": QuasiSawtoothSignal,
    "qst3": QuasiSawtoothSignal,
    "qst3-delay": QuasiSawtoothSignal,
    "harmonic": HarmonicSignal,
    "sine": SineSignal,
    "ultrasonic-qst": UltrasonicQstSignal,
}


def signal_names() -> list[str]:
    """Registered signal names, sorted."""
    return sorted(SIGNALS)


def make_signal(name: str, *, frequency=None, amplitude=None, dead_time=None, direction=1,
                **parameters) -> Signal:
    """Build a registered signal; quantities may carry units ("2kHz", "150 V", "0.5 ms").

    ``dead_time`` defaults to 0, or to one pattern (1/f, Fig.6.9 c–d) for the "-delay" names.
    ``parameters`` are the signal's own (``slow_phase_fraction``, ``coefficients``, ...).
    """
    if not isinstance(name, str) or name not in SIGNALS:
        raise unknown_name("signal", str(name), SIGNALS)
    cls = SIGNALS[name]
    known = _parameter_names(cls)
    for key in parameters:
        if key not in known:
            listed = ", ".join(known) if known else "none"
            raise ConfigError(f"signal {name!r}: unknown parameter {key!r}; known: {listed}")
    required = [f.name for f in dataclasses.fields(cls) if f.init and f.name not in parameters
                and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
                and f.name not in ("name", "frequency", "amplitude")]
    if required:
        raise ConfigError(f"signal {name!r}: parameter {required[0]!r} is required")
    for key, value in (("frequency", frequency), ("amplitude", amplitude)):
        if value is None:
            raise ConfigError(f"signal {name!r}: {key} is required")
    frequency = positive(quantity(frequency, "Hz", "frequency"), "frequency")
    if dead_time is None:
        dead_time = 1.0 / frequency if name in _DELAY_ALIASES else 0.0
    return cls(
        name=name,
        frequency=frequency,
        amplitude=quantity(amplitude, "V", "amplitude"),
        dead_time=quantity(dead_time, "s", "dead_time"),
        direction=direction,
        **parameters,
    )


def changed_signal(signal: Signal, name: str | None = None, *, frequency=None, amplitude=None,
                   dead_time=None, direction=None) -> Signal:
    """``signal`` with some settings changed (quantities may carry units); None keeps one.

    A new ``name`` takes the frequency, amplitude, dead time and direction of ``signal``; the same
    name keeps its own parameters too (slow-phase fraction, coefficients, ...). A tabulated
    signal can only change direction.
    """
    name = signal.name if name is None else name
    if isinstance(signal, TabulatedSignal) and name == signal.name:
        if any(v is not None for v in (frequency, amplitude, dead_time)):
            raise ConfigError("a tabulated signal's frequency, amplitude and dead time are its "
                              "samples'; give another signal to change them")
        return signal if direction is None else dataclasses.replace(signal, direction=direction)
    if name == signal.name:
        options = {k: v for k, v in signal.to_dict().items() if k != "type"}
    else:
        options = {"frequency": signal.frequency, "amplitude": signal.amplitude,
                   "dead_time": signal.dead_time, "direction": signal.direction}
    for key, value in (("frequency", frequency), ("amplitude", amplitude),
                       ("dead_time", dead_time), ("direction", direction)):
        if value is not None:
            options[key] = value
    return make_signal(name, **options)


def signal_from_dict(content: Mapping) -> Signal:
    """Inverse of :meth:`Signal.to_dict`; validates every value."""
    if not isinstance(content, Mapping):
        raise ConfigError(
            f"signal: expected a table of key/value pairs, got {type(content).__name__}")
    values = dict(content)
    if "type" not in values:
        raise ConfigError(f"signal: missing 'type' (one of: {', '.join(signal_names())})")
    name = values.pop("type")
    if name == "tabulated":
        return _tabulated_from_dict(values)
    for key in ("frequency", "amplitude"):
        if key not in values:
            raise ConfigError(f"signal {name!r}: missing {key!r}")
    return make_signal(name, **values)


def save_signal(signal: Signal, path, *, overwrite: bool = False) -> Path:
    """Write ``signal`` to a .toml or .json file (refuses to replace a file unless ``overwrite``)."""
    from .cli.common import writable_path

    suffix = _file_suffix(path)
    target = writable_path(path, overwrite)
    content = signal.to_dict()
    if suffix == ".json":
        text = json.dumps(content, indent=2) + "\n"
    else:
        text = "".join(f"{key} = {_toml_value(value)}\n" for key, value in content.items())
    return write_text(target, text, overwrite=overwrite)


def load_signal(path) -> Signal:
    """Read a signal written by :func:`save_signal` (or by hand) from a .toml or .json file, or
    a sampled waveform from a .csv file (:func:`load_waveform`)."""
    source = Path(path)
    if source.suffix.lower() == ".csv":
        return load_waveform(source)
    suffix = _file_suffix(source)
    text = read_text(source, "a signal file (.toml or .json)")
    try:
        content = tomllib.loads(text) if suffix == ".toml" else json.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as error:
        kind = "TOML" if suffix == ".toml" else "JSON"
        raise FileFormatError(f"{source}: not valid {kind} ({error})") from None
    return signal_from_dict(content)


def load_waveform(path, *, direction: int = 1) -> TabulatedSignal:
    """A :class:`TabulatedSignal` from a CSV file of (time, voltage) samples, one period.

    The header names the two columns with their units in brackets, ``time[ms],voltage[V]``
    (units default to s and V); ``#`` lines are comments. Every value must be a finite number,
    the times strictly increasing; errors name the file and line.
    """
    from .tabular import header_cell, read_rows

    source, rows = read_rows(path, "a header time[UNIT],voltage[UNIT] and samples")
    number, header = rows[0]
    cells = [header_cell(cell) for cell in header]
    if len(cells) != 2 or None in cells:
        raise FileFormatError(f"{source}:{number}: expected the header time[UNIT],voltage[UNIT], "
                              f"got {','.join(header)!r}")
    (time_name, time_unit), (voltage_name, voltage_unit) = cells
    scales = []
    for name, unit, si in ((time_name, time_unit, "s"), (voltage_name, voltage_unit, "V")):
        try:
            scales.append(quantity(f"1 {unit}", si, f"{source}:{number}: column {name}")
                          if unit else 1.0)
        except ConfigError as error:
            raise FileFormatError(str(error)) from None
    times, voltages = [], []
    for number, row in rows[1:]:
        if len(row) != 2:
            raise FileFormatError(f"{source}:{number}: expected 2 values, got {len(row)}")
        values = []
        for cell, column in zip(row, (time_name, voltage_name)):
            try:
                value = float(cell)
            except ValueError:
                raise FileFormatError(
                    f"{source}:{number}: {column} {cell.strip()!r} is not a number") from None
            if not math.isfinite(value):
                raise FileFormatError(f"{source}:{number}: {column} must be finite, got {cell!r}")
            values.append(value)
        if times and values[0] * scales[0] <= times[-1]:
            raise FileFormatError(f"{source}:{number}: {time_name} {row[0].strip()} does not "
                                  f"increase")
        times.append(values[0] * scales[0])
        voltages.append(values[1] * scales[1])
    if len(times) < 2:
        raise FileFormatError(f"{source}: needs at least 2 samples, got {len(times)}")
    return TabulatedSignal(times=tuple(times), voltages=tuple(voltages), direction=direction,
                           source=str(source))


def _tabulated_from_dict(values: dict) -> TabulatedSignal:
    known = ("times", "voltages", "direction", "source", "file")
    for key in values:
        if key not in known:
            raise ConfigError(f"signal 'tabulated': unknown parameter {key!r}; "
                              f"known: {', '.join(known)}")
    if "file" in values:
        return load_waveform(values["file"], direction=values.get("direction", 1))
    for key in ("times", "voltages"):
        if key not in values:
            raise ConfigError(f"signal 'tabulated': missing {key!r}")
    return TabulatedSignal(**values)


def stick_slip_acceleration_ratio(signal: Signal, samples: int = 20000) -> float:
    """Acceleration ratio between the slip (fast) and the stick (slow) phase (§6.2.3.2, Table 6.2).

    The acceleration peaks are the local maxima of |d²V/dt²| over one pattern; the ratio is the
    largest peak in the fast phase (the fall) over the largest peak in the slow phase (the rise,
    from the minimum to the maximum of V). It gives 3.06 for Eq.6.4 (QST-2f), which the thesis
    quotes as 3. Defined for the smooth harmonic signals only: an ideal edge has an infinite peak.
    """
    if not isinstance(signal, _SeriesSignal):
        raise ConfigError(
            f"signal {signal.name!r}: the acceleration ratio needs a smooth harmonic signal"
        )
    tau = np.arange(samples) / samples
    acceleration = np.abs(signal._evaluate(tau, 2))
    is_peak = ((acceleration > np.roll(acceleration, 1))
               & (acceleration >= np.roll(acceleration, -1)))
    rise_start, rise = signal._terms[3], signal._terms[4]
    in_rise = np.mod(tau - rise_start, 1.0) <= rise
    slow, fast = acceleration[is_peak & in_rise], acceleration[is_peak & ~in_rise]
    if slow.size == 0 or fast.size == 0:
        raise ConfigError(
            f"signal {signal.name!r}: no acceleration peak in its "
            f"{'slow' if slow.size == 0 else 'fast'} phase, the ratio is undefined"
        )
    return float(fast.max() / slow.max())


def quadrature(signal: Signal, harmonics: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre nodes and weights over one period, split at the breakpoints.

    Exact to rounding for the piecewise-smooth signals times cos/sin of up to ``harmonics``
    harmonics of the period (16 nodes per half cycle of the highest one).
    """
    edges = _period_edges(signal)
    nodes, weights = [], []
    for start, stop in zip(edges[:-1], edges[1:]):
        pieces = int(math.ceil(2.0 * harmonics * (stop - start) / signal.period)) + 1
        bounds = np.linspace(start, stop, pieces + 1)
        half = 0.5 * np.diff(bounds)[:, None]
        middle = 0.5 * (bounds[:-1] + bounds[1:])[:, None]
        nodes.append((middle + half * _GAUSS_NODES).ravel())
        weights.append((half * _GAUSS_WEIGHTS).ravel())
    return np.concatenate(nodes), np.concatenate(weights)


_REFINE_POINTS = 33  # samples per narrowing of largest_magnitude: the bracket shrinks 16-fold
_REFINE_ROUNDS = 40  # at most (16^40: far below any rounding)


def largest_magnitude(function, times: np.ndarray) -> float:
    """max |function(t)| over the sorted ``times``, refined between the best sample's neighbours:
    sampled again there, and narrowed to the best new sample's neighbours, until the bracket is
    1e-12 of the span of ``times`` (``function`` takes an array of times; numpy alone, so that
    a run's amplifier check imports no optimiser)."""
    values = np.abs(function(times))
    best = int(np.argmax(values))
    peak = float(values[best])
    low, high = times[max(best - 1, 0)], times[min(best + 1, times.size - 1)]
    tolerance = 1e-12 * (times[-1] - times[0])
    for _ in range(_REFINE_ROUNDS):
        if not high - low > tolerance:
            break
        samples = np.linspace(low, high, _REFINE_POINTS)
        magnitudes = np.abs(function(samples))
        k = int(np.argmax(magnitudes))
        peak = max(peak, float(magnitudes[k]))
        low, high = samples[max(k - 1, 0)], samples[min(k + 1, samples.size - 1)]
    return peak


# -- helpers -----------------------------------------------------------------------------------
def _set(instance, name, value):
    object.__setattr__(instance, name, value)


def _number(value, name: str) -> float:
    numeric = isinstance(value, (int, float, np.integer, np.floating))
    if isinstance(value, (bool, np.bool_)) or not numeric:
        raise ConfigError(f"{name}: expected a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ConfigError(f"{name}: must be finite, got {value!r}")
    return number


def _fraction(value, name: str) -> float:
    number = _number(value, name)
    if not 0.0 < number < 1.0:
        raise ConfigError(f"{name}: must be in (0, 1), got {number:g}")
    return number


def _finite_sequence(values, name: str) -> tuple[float, ...]:
    if isinstance(values, (str, bytes, Mapping)) or not hasattr(values, "__iter__"):
        raise ConfigError(f"{name}: expected a list of numbers, got {values!r}")
    return tuple(_number(value, f"{name}[{index}]") for index, value in enumerate(values))


def _file_suffix(path) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in (".toml", ".json"):
        raise FileFormatError(
            f"{path}: signal files are .toml or .json, got {suffix or 'no suffix'!r}")
    return suffix


def _parameter_names(cls) -> list[str]:
    base = {f.name for f in dataclasses.fields(Signal)}
    return [f.name for f in dataclasses.fields(cls) if f.init and f.name not in base]


def _series_terms(coefficients, phases, offset, normalise, amplitude):
    """Scaled terms (level, amplitudes, phases, τ of the minimum, rise fraction) of a series."""
    c = np.asarray(coefficients, dtype=float)
    phi = np.asarray(phases, dtype=float)
    k = np.arange(1, c.size + 1)

    def value(theta):
        return float(np.sum(c * np.sin(k * theta + phi)))

    def slope(theta):
        return float(np.sum(k * c * np.cos(k * theta + phi)))

    grid = np.linspace(0.0, 2.0 * np.pi, 64 * c.size + 257)[:-1]
    values = np.sin(np.outer(grid, k) + phi) @ c
    span = values.max() - values.min()
    if not span > 1e-12 * max(np.abs(c).sum(), 1e-300):
        raise ConfigError("coefficients: the harmonics sum to a constant; no waveform to drive")

    from scipy.optimize import brentq

    def extremum(index):
        # The slope changes sign across the grid extremum; refine it to rounding.
        step = grid[1] - grid[0]
        low, high = grid[index] - step, grid[index] + step
        if slope(low) * slope(high) < 0:
            return brentq(slope, low, high, xtol=1e-15)
        return grid[index]

    theta_min = extremum(int(np.argmin(values)))
    theta_max = extremum(int(np.argmax(values)))
    lowest, highest = value(theta_min), value(theta_max)
    rise = float(np.mod(theta_max - theta_min, 2.0 * np.pi) / (2.0 * np.pi))
    if not normalise:
        return (amplitude * offset, tuple((amplitude * c).tolist()), tuple(phi.tolist()),
                float(np.mod(theta_min, 2.0 * np.pi) / (2.0 * np.pi)), rise)
    scale = amplitude / (highest - lowest)  # A of Eq.6.4; B = −lowest
    shifted = tuple((phi + k * theta_min).tolist())  # φ of Eq.6.4: start at the minimum
    return -scale * lowest, tuple((scale * c).tolist()), shifted, 0.0, rise


def _sine_integral(rate, phase, duration):
    """∫_0^duration sin(rate·t + phase) dt, continuous through rate = 0."""
    half = 0.5 * rate * duration
    return duration * np.sin(phase + half) * np.sinc(half / np.pi)


def _cosine_integral(rate, phase, duration):
    """∫_0^duration cos(rate·t + phase) dt, continuous through rate = 0."""
    half = 0.5 * rate * duration
    return duration * np.cos(phase + half) * np.sinc(half / np.pi)


def _period_edges(signal: Signal) -> np.ndarray:
    """Boundaries of the smooth pieces of one period, from 0 to the period."""
    edges = np.concatenate([[0.0, signal.pattern_duration, signal.period], signal.breakpoints()])
    edges = np.unique(edges[edges <= signal.period])
    return edges[np.diff(edges, prepend=-1.0) > _BOUNDARY_TOLERANCE * signal.period]


def _numeric_fourier(signal: Signal, harmonics: int):
    nodes, weights = quadrature(signal, harmonics)
    weighted = weights * signal.voltage(nodes)
    period = signal.period
    a_n, b_n = np.empty(harmonics), np.empty(harmonics)
    for first in range(0, harmonics, 256):  # bounded memory for long series
        n = np.arange(first + 1, min(first + 256, harmonics) + 1)
        phase = 2.0 * np.pi / period * np.outer(n, nodes)
        a_n[first:first + n.size] = np.cos(phase) @ weighted
        b_n[first:first + n.size] = np.sin(phase) @ weighted
    return weighted.sum() / period, 2.0 / period * a_n, 2.0 / period * b_n


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value) if isinstance(value, int) else repr(float(value))
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a valid TOML basic string
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(item) for item in value) + "]"
    raise FileFormatError(f"cannot write {value!r} to TOML")

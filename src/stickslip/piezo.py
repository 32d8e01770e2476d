"""Piezo actuator with its mechanical amplifier, and the amplifier that drives it (§1.3.1, §2.2.1).

The actuator is a force source ``k·δ_free(V)`` in series with its stiffness k and damping c:
``δ_free(V) = free_stroke · V / max_voltage`` (Eq.1.6 scaled by the amplification ratio of the
shell), so its blocked force is ``k·free_stroke`` (Eq.1.7) and its stroke against a spring k_s is
``free_stroke·k/(k + k_s)`` (Eq.1.8).

The amplifier delivers at most ``current_limit``: into the piezo capacitance C the applied voltage
then slews at most at ``I_lim/C`` (footnote to Eq.1.11, t_load = C·ΔV/I_lim), which makes the
instant drop of an x² signal continuous.

Asymmetry sources of §2.2.3.3 (each symmetric by default, which leaves every number as it was):

* amplifier rise/fall asymmetry (Breguet 1998: 2.3 µs electrical response rising, 4 µs falling):
  a ``falling_current_limit`` below ``current_limit`` slews falling edges more slowly
  (2.3/4 × I_lim gives Breguet's ratio of response times);
* actuator tension/compression force asymmetry (Belly 2011): ``contraction_force_ratio`` scales
  the force factor over the contraction half of the stroke (voltage below the drive's mid-range
  V_c = ΔV/2) against the extension half: F = N·(V_c + (V - V_c)) above V_c and
  N·(V_c + r·(V - V_c)) below, continuous at V_c.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .errors import ConfigError
from .limits import in_physical_range
from .units import non_negative, positive, real


@dataclass(frozen=True)
class Actuator:
    """An amplified piezo actuator (APA®) along its actuation axis."""

    name: str
    free_stroke: float  # [m] at max_voltage, no load
    stiffness: float  # [N/m] in the actuation direction
    capacitance: float  # [F]
    max_voltage: float  # [V]
    min_voltage: float = 0.0  # [V]
    damping: float = 0.0  # [N s/m] internal, in parallel with the stiffness
    contraction_force_ratio: float = 1.0  # [-] force factor contracting / extending (§2.2.3.3)

    def __post_init__(self):
        positive(self.free_stroke, "actuator.free_stroke")
        positive(self.contraction_force_ratio, "actuator.contraction_force_ratio")
        if not math.isfinite(self.contraction_force_ratio):
            raise ConfigError("actuator.contraction_force_ratio: must be finite, got "
                              f"{self.contraction_force_ratio!r}")
        positive(self.stiffness, "actuator.stiffness")
        positive(self.capacitance, "actuator.capacitance")
        positive(self.max_voltage, "actuator.max_voltage")
        non_negative(self.damping, "actuator.damping")
        for key, kind in (("free_stroke", "stroke"), ("stiffness", "stiffness"),
                          ("capacitance", "capacitance"), ("max_voltage", "voltage"),
                          ("damping", "damping")):
            in_physical_range(getattr(self, key), f"actuator.{key}", kind)
        real(self.min_voltage, "actuator.min_voltage")
        if not isinstance(self.name, str):
            raise ConfigError(f"actuator.name: expected a string, got {self.name!r:.60}")
        if not self.min_voltage < self.max_voltage:
            raise ConfigError(
                f"actuator.min_voltage ({self.min_voltage:g} V) must be below max_voltage "
                f"({self.max_voltage:g} V)"
            )

    @property
    def blocked_force(self) -> float:
        """Force at zero displacement and max voltage [N] (Eq.1.7)."""
        return self.stiffness * self.free_stroke

    @property
    def force_factor(self) -> float:
        """Force per volt N [N/V] of the source k·δ_free(V); the electromechanical ratio."""
        return self.blocked_force / self.max_voltage

    def piezo_force(self, voltage, amplitude: float) -> np.ndarray:
        """Force of the source k·δ_free(V) [N] for a drive spanning [0, ``amplitude``] V, the
        contraction half of the stroke (V below amplitude/2) scaled by contraction_force_ratio."""
        voltage = np.asarray(voltage, dtype=float)
        if self.contraction_force_ratio == 1.0:
            return self.force_factor * voltage
        pivot = 0.5 * amplitude
        excursion = voltage - pivot
        scale = np.where(excursion < 0.0, self.contraction_force_ratio, 1.0)
        return self.force_factor * (pivot + scale * excursion)

    def stroke_against_spring(self, spring_stiffness: float, voltage: float | None = None) -> float:
        """Static stroke against an external spring [m] (Eq.1.8)."""
        voltage = self.max_voltage if voltage is None else voltage
        return self.free_stroke * voltage / self.max_voltage * self.stiffness / (
            self.stiffness + spring_stiffness)


@dataclass(frozen=True)
class Amplifier:
    """Voltage amplifier with a current limit; ``current_limit = inf`` is an ideal amplifier.

    ``falling_current_limit`` (default: ``current_limit``) is the limit while the voltage falls,
    the rise/fall asymmetry of §2.2.3.3."""

    current_limit: float = math.inf  # [A], while the voltage rises (and falls, by default)
    falling_current_limit: float | None = None  # [A], while the voltage falls

    def __post_init__(self):
        positive(self.current_limit, "amplifier.current_limit")
        in_physical_range(self.current_limit, "amplifier.current_limit", "current",
                          allow_infinite=True)
        if self.falling_current_limit is not None:
            positive(self.falling_current_limit, "amplifier.falling_current_limit")
            if math.isinf(self.current_limit) != math.isinf(self.falling_current_limit):
                raise ConfigError("amplifier.falling_current_limit: give a finite current_limit "
                                  "with it (an ideal amplifier has no slew rate to differ)")

    @property
    def ideal(self) -> bool:
        """True for an amplifier without a current limit."""
        return math.isinf(self.current_limit)

    def limit(self, sign: float = 1.0) -> float:
        """Current limit [A] for a rising (``sign`` > 0) or falling (< 0) voltage."""
        if sign < 0 and self.falling_current_limit is not None:
            return self.falling_current_limit
        return self.current_limit

    @property
    def lowest_limit(self) -> float:
        """The smaller of the rising and falling current limits [A]."""
        return min(self.current_limit, self.limit(-1.0))

    def slew_rate(self, capacitance: float, sign: float = 1.0) -> float:
        """Largest |dV/dt| into the piezo capacitance [V/s], rising or falling (``sign``)."""
        return self.limit(sign) / capacitance

    def load_time(self, capacitance: float, voltage_step: float) -> float:
        """t_load = C·ΔV / I_lim [s] (footnote to Eq.1.11), at the limit of the step's sense."""
        return capacitance * abs(voltage_step) / self.limit(voltage_step)


# One-sided limits at a breakpoint are taken this far from it (relative to the period).
_ONE_SIDED = 1e-9
# Samples of one smooth segment (clustered at its start) bracketing where a ramp catches up.
_SEGMENT_SAMPLES = 64
# Where each segment is sampled, as fractions of it (dense near its start): computed once.
_SEGMENT_FRACTIONS = np.concatenate([[0.0], np.geomspace(1e-9, 1.0, _SEGMENT_SAMPLES)])


@dataclass(frozen=True)
class SlewWindow:
    """Where a current-limited amplifier ramps at I_lim/C instead of following the command."""

    start: float  # [s] offset in the period (a breakpoint of the command)
    end: float  # [s] offset where the ramp meets the command again
    level: float  # [V] applied voltage at ``start``
    sign: float  # +1 ramping up, -1 down


_CROSSING_ITERATIONS = 100  # bound on the steps of _crossing (it takes 2-4 on a smooth gap)
_EPS = float(np.finfo(float).eps)


def _crossing(gap, low: float, high: float) -> float:
    """The root of ``gap`` (a function of a time or an array of times, > 0 at ``low``, <= 0 at
    ``high``, decreasing through its one root there) to 4 ulp. Each step takes the secant of
    the bracket (regula falsi) and a probe just beyond it, twice the distance the secant's
    slope puts the root from it (at least 2 ulp): on a smooth gap the two bracket the root
    tightly, and the bracket narrows superlinearly (a linear gap takes one step); a step that
    does not halve the bracket bisects it. One scalar evaluation each (numpy alone: a run's
    set-up imports no root finder). The time returned is the bracket's start, the last where
    the gap is still > 0: the ramp never ends past the command."""
    low, high = float(low), float(high)
    g_low, g_high = float(gap(low)), float(gap(high))
    if not g_low > 0.0:  # rounding put the sign change at the bracket's start
        return low
    bisect = False
    for _ in range(_CROSSING_ITERATIONS):
        width = high - low
        if not width > 4 * _EPS * abs(high):
            break
        slope = (g_low - g_high) / width  # > 0: the gap decreases through the bracket
        x = low + 0.5 * width if bisect or not slope > 0.0 else low + g_low / slope
        if not low < x < high:
            x = low + 0.5 * width
            if not low < x < high:  # adjacent floats
                break
        g = float(gap(x))
        if g <= 0.0:
            high, g_high = x, g
            probe = x - max(-2.0 * g / slope if slope > 0.0 else 0.0, 2 * _EPS * abs(x))
        else:
            low, g_low = x, g
            probe = x + max(2.0 * g / slope if slope > 0.0 else 0.0, 2 * _EPS * abs(x))
        if low < probe < high:
            g = float(gap(probe))
            if g <= 0.0:
                high, g_high = probe, g
            else:
                low, g_low = probe, g
        bisect = high - low > 0.5 * width
    return low


def _ramp_end(drive, nodes, start, level, sign, rate, inset):
    """Where the ramp level + sign·rate·(t - start) meets the command again, or None.

    The command is smooth between the ``nodes`` (breakpoints after ``start``), so the gap
    sign·(command - ramp) is smooth on each segment; on a segment whose slope stays below the
    slew rate (what check_amplifier accepts) it decreases strictly and has one root at most.
    Each segment is searched in turn, wherever it lies in the period, so a ramp of any length
    against any period is found: its end is a root on a segment (:func:`_crossing`) or a node
    where the command jumps onto or past the ramp.
    """
    def gap(t):  # t: a time or an array of times
        return sign * (drive.voltage(t) - (level + sign * rate * (t - start)))

    low = start
    for node in nodes:
        a, b = low + inset, node - inset
        if b > a:
            samples = a + (b - a) * _SEGMENT_FRACTIONS
            behind = np.nonzero(gap(samples) <= 0.0)[0]
            if behind.size:
                k = int(behind[0])
                if k == 0:
                    return a
                return _crossing(gap, samples[k - 1], samples[k])
        if gap(node + inset) <= 0.0:  # the command jumps onto or past the ramp at the node
            return node
        low = node
    return None


def slew_windows(drive, amplifier: Amplifier, capacitance: float,
                 initial: bool = False, start_level: float = 0.0) -> list[SlewWindow]:
    """The amplifier's slewing windows (see :func:`_slew_windows`); a run's set-up asks for the
    same windows several times (time grid, voltages), so the last ones are kept."""
    try:
        return list(_recent_slew_windows(drive, amplifier, float(capacitance), bool(initial),
                                         float(start_level)))
    except TypeError:  # an unhashable drive: computed each time
        return _slew_windows(drive, amplifier, capacitance, initial, start_level)


@functools.lru_cache(maxsize=64)
def _recent_slew_windows(drive, amplifier, capacitance, initial, start_level):
    return tuple(_slew_windows(drive, amplifier, capacitance, initial, start_level))


def _slew_windows(drive, amplifier: Amplifier, capacitance: float,
                  initial: bool = False, start_level: float = 0.0) -> list[SlewWindow]:
    """The amplifier's slewing windows in the periodic regime (``initial``: in the first period,
    where the amplifier starts from ``start_level`` at t = 0: 0 V from rest, the last applied
    voltage when a run continues another).

    A drive the amplifier accepts (compile.check_amplifier) stays within I_lim on its smooth
    parts, so slewing only follows a breakpoint where the command jumps: from the voltage
    before it the output ramps at the slew rate until it meets the command. The end of each
    ramp is located segment by segment between the command's breakpoints and root-found
    (:func:`_ramp_end`), so it is exact at any frequency, however short the ramp is against the
    period. A breakpoint inside a running ramp does not start a new one. The applied voltage is
    then exact, kinks included (steps end on them).
    """
    if amplifier.ideal:
        return []
    period = drive.period
    inset = _ONE_SIDED * period
    breaks = np.unique(np.mod(np.asarray(drive.breakpoints(), dtype=float), period))
    windows = []
    busy_until = -math.inf  # end of the ramp running now (absolute time)
    # In the periodic regime a ramp started near the end of the period may run into the next
    # one: walk the breakpoints of two periods and keep the windows of the second.
    cycles = (0,) if initial else (0, 1)
    for cycle in cycles:
        for offset in breaks:
            start = cycle * period + offset
            if start < busy_until:
                continue  # the ramp already running goes on through this breakpoint
            if initial and start == 0.0:
                level = float(start_level)
            else:  # the left limit, extrapolated to the breakpoint to second order
                level = float(drive.voltage(start - inset) + drive.derivative(start - inset) * inset)
            jump = float(drive.voltage(start + inset)) - level
            if abs(jump) <= 1e-12 * max(drive.amplitude, 1.0):
                continue  # the output follows the command from the start
            sign = 1.0 if jump > 0 else -1.0
            rate = amplifier.slew_rate(capacitance, sign)
            nodes = [start + d for d in np.sort(np.mod(breaks - offset, period)) if d > 0]
            nodes.append(start + period)
            end = _ramp_end(drive, nodes, start, level, sign, rate, inset)
            if end is None:
                continue  # never meets the command within a period: the drive is refused
                          # upstream (check_amplifier)
            busy_until = end
            if cycle == cycles[-1]:
                windows.append(SlewWindow(offset, end - cycle * period, level, sign))
    return windows


def slew_corners(drive, amplifier: Amplifier, capacitance: float,
                 start_level: float = 0.0) -> np.ndarray:
    """Offsets within a period where the amplifier stops slewing [s] (steps end there)."""
    windows = (slew_windows(drive, amplifier, capacitance)
               + slew_windows(drive, amplifier, capacitance, initial=True,
                              start_level=start_level))
    return np.unique(np.mod([w.end for w in windows], drive.period))

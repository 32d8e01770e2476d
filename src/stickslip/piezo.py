"""Piezo actuator with its mechanical amplifier, and the amplifier that drives it (§1.3.1, §2.2.1).

The actuator is a force source ``k·δ_free(V)`` in series with its stiffness k and damping c:
``δ_free(V) = free_stroke · V / max_voltage`` (Eq.1.6 scaled by the amplification ratio of the
shell), so its blocked force is ``k·free_stroke`` (Eq.1.7) and its stroke against a spring k_s is
``free_stroke·k/(k + k_s)`` (Eq.1.8).

The amplifier delivers at most ``current_limit``: into the piezo capacitance C the applied voltage
then slews at most at ``I_lim/C`` (footnote to Eq.1.11, t_load = C·ΔV/I_lim), which makes the
instant drop of an x² signal continuous.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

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

    def __post_init__(self):
        positive(self.free_stroke, "actuator.free_stroke")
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

    def stroke_against_spring(self, spring_stiffness: float, voltage: float | None = None) -> float:
        """Static stroke against an external spring [m] (Eq.1.8)."""
        voltage = self.max_voltage if voltage is None else voltage
        return self.free_stroke * voltage / self.max_voltage * self.stiffness / (
            self.stiffness + spring_stiffness)


@dataclass(frozen=True)
class Amplifier:
    """Voltage amplifier with a current limit; ``current_limit = inf`` is an ideal amplifier."""

    current_limit: float = math.inf  # [A]

    def __post_init__(self):
        positive(self.current_limit, "amplifier.current_limit")
        in_physical_range(self.current_limit, "amplifier.current_limit", "current",
                          allow_infinite=True)

    @property
    def ideal(self) -> bool:
        return math.isinf(self.current_limit)

    def slew_rate(self, capacitance: float) -> float:
        """Largest |dV/dt| into the piezo capacitance [V/s]."""
        return self.current_limit / capacitance

    def load_time(self, capacitance: float, voltage_step: float) -> float:
        """t_load = C·ΔV / I_lim [s] (footnote to Eq.1.11)."""
        return capacitance * abs(voltage_step) / self.current_limit


_SLEW_SEARCH_SAMPLES = 2000


@dataclass(frozen=True)
class SlewWindow:
    """Where a current-limited amplifier ramps at I_lim/C instead of following the command."""

    start: float  # [s] offset in the period (a breakpoint of the command)
    end: float  # [s] offset where the ramp meets the command again
    level: float  # [V] applied voltage at ``start``
    sign: float  # +1 ramping up, -1 down


def slew_windows(drive, amplifier: Amplifier, capacitance: float,
                 initial: bool = False) -> list[SlewWindow]:
    """The amplifier's slewing windows in the periodic regime (``initial``: in the first period,
    where the amplifier starts from 0 V at t = 0).

    A drive the amplifier accepts (compile.check_amplifier) stays within I_lim on its smooth
    parts, so slewing only follows a breakpoint where the command jumps: from the voltage
    before it the output ramps at the slew rate until it meets the command, found by root
    finding. The applied voltage is then exact, kinks included (steps end on them).
    """
    if amplifier.ideal:
        return []
    period = drive.period
    rate = amplifier.slew_rate(capacitance)
    windows = []
    for start in np.asarray(drive.breakpoints(), dtype=float):
        level = 0.0 if initial and start == 0.0 else float(drive.voltage(start - 1e-9 * period))
        time = start + np.linspace(0.0, period, _SLEW_SEARCH_SAMPLES + 1)[1:]
        command = drive.voltage(time)
        sign = np.sign(command[0] - level)
        ahead = sign * (command - (level + sign * rate * (time - start))) > 0
        if sign == 0 or not ahead[0]:
            continue  # the output follows the command from the start
        k = int(np.argmin(ahead))  # first sample where the ramp has caught up

        def gap(t):  # command minus the ramp: zero where the amplifier catches up
            return float(drive.voltage(t)) - (level + sign * rate * (t - start))

        low = time[k - 1] if k > 0 else start
        end = brentq(gap, low, time[k]) if gap(low) * gap(time[k]) < 0 else time[k]
        windows.append(SlewWindow(start, end, level, float(sign)))
    return windows


def slew_corners(drive, amplifier: Amplifier, capacitance: float) -> np.ndarray:
    """Offsets within a period where the amplifier stops slewing [s] (steps end there)."""
    windows = (slew_windows(drive, amplifier, capacitance)
               + slew_windows(drive, amplifier, capacitance, initial=True))
    return np.unique(np.mod([w.end for w in windows], drive.period))

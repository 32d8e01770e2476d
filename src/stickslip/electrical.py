"""Electrical side of a piezo actuator: Mason/BVD admittance, electromechanical analogy, drive current.

Near one mode the actuator is the Butterworth–Van Dyke (Mason) circuit of Fig.1.10-c: the clamped
capacitance C0 in parallel with a motional branch Rm–Lm–Cm (Eq.1.9). The motional branch is the
mechanical oscillator seen through the force factor N [N/V] (Table 5.3): with F = N·V and
i = N·v, a mass M is Lm = M/N², a stiffness K is Cm = N²/K, a damping c is Rm = c/N²; so
f_r = 1/(2π√(LmCm)) = √(K/M)/(2π) (footnote 1 of Eq.1.10).

The current drawn by a drive signal is C0·dV/dt plus the motional current; an ideal voltage step
(the drop of x²) would draw an unbounded current, so the amplifier slews it at I_lim/C0 and it
lasts the load time t_load = C·ΔV/I_lim (footnote 2 of Eq.1.11).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .outputs import save_figure
from .errors import ConfigError, SimulationError
from .signals import Signal, largest_magnitude, quadrature
from .structure.modal_structure import ModalStructure
from .limits import in_physical_range
from .units import bounded, expect, non_negative, positive


def resonance_frequency(motional_inductance: float, motional_capacitance: float) -> float:
    """f_r = 1/(2π√(Lm·Cm)) [Hz] (Eq.1.10), the pole of Eq.1.9 without losses."""
    return 1.0 / (2.0 * math.pi * math.sqrt(motional_inductance * motional_capacitance))


def antiresonance_frequency(motional_inductance: float, motional_capacitance: float,
                            clamped_capacitance: float) -> float:
    """f_a = f_r·√(1 + Cm/C0) [Hz] (Eq.1.10), the zero of Eq.1.9 without losses."""
    return resonance_frequency(motional_inductance, motional_capacitance) * math.sqrt(
        1.0 + motional_capacitance / clamped_capacitance)


def response_time(resonance: float) -> float:
    """t_r = 1/(2·f_r) [s] (Eq.1.11): the actuator's response to a voltage step."""
    return 1.0 / (2.0 * positive(resonance, "resonance_frequency"))


def load_time(capacitance: float, amplitude: float, current_limit: float) -> float:
    """t_load = C·ΔV/I_lim [s] (footnote of Eq.1.11): an amplifier charging C by ΔV at I_lim."""
    return (positive(capacitance, "capacitance") * positive(amplitude, "amplitude")
            / positive(current_limit, "current_limit"))


def force_factor(stiffness: float, free_stroke: float, max_voltage: float) -> float:
    """N = k·δ_free/V_max [N/V]: blocked force per volt, the electromechanical ratio (Table 5.3)."""
    return (positive(stiffness, "stiffness") * positive(free_stroke, "free_stroke")
            / positive(max_voltage, "max_voltage"))


# assumption: motional inductances of piezo stacks and plates (Table 3.1: 0.36 H) lie within
# these decades; outside, f_r = 1/(2π√(Lm·Cm)) overflows or divides by zero.
INDUCTANCE_RANGE = (1e-9, 1e6)  # [H]
MAX_RESISTANCE = 1e9  # [Ω]


@dataclass(frozen=True)
class MechanicalBranch:
    """The 1-DoF oscillator behind a motional branch."""

    mass: float  # [kg]
    stiffness: float  # [N/m]
    damping: float = 0.0  # [N s/m]


@dataclass(frozen=True)
class BVD:
    """Butterworth–Van Dyke (Mason) circuit: C0 in parallel with Rm–Lm–Cm (Fig.1.10-c)."""

    clamped_capacitance: float  # C0 [F]
    motional_capacitance: float  # Cm [F]
    motional_inductance: float  # Lm [H]
    motional_resistance: float = 0.0  # Rm [Ω]

    def __post_init__(self):
        positive(self.clamped_capacitance, "clamped_capacitance (C0)")
        positive(self.motional_capacitance, "motional_capacitance (Cm)")
        positive(self.motional_inductance, "motional_inductance (Lm)")
        non_negative(self.motional_resistance, "motional_resistance (Rm)")
        for key, label in (("clamped_capacitance", "C0"), ("motional_capacitance", "Cm")):
            in_physical_range(getattr(self, key), f"{key} ({label})", "capacitance")
        bounded(self.motional_inductance, "motional_inductance (Lm)", *INDUCTANCE_RANGE, "H")
        bounded(self.motional_resistance, "motional_resistance (Rm)", 0.0, MAX_RESISTANCE, "ohm")
        if not math.isfinite(self.resonance_frequency) or not math.isfinite(
                self.antiresonance_frequency):
            raise ConfigError("BVD circuit: C0, Cm, Lm give no finite resonance")

    @property
    def resonance_frequency(self) -> float:
        """f_r of the motional branch [Hz] (Eq.1.10)."""
        return resonance_frequency(self.motional_inductance, self.motional_capacitance)

    @property
    def antiresonance_frequency(self) -> float:
        """f_a of the circuit [Hz] (Eq.1.10)."""
        return antiresonance_frequency(
            self.motional_inductance, self.motional_capacitance, self.clamped_capacitance)

    @property
    def response_time(self) -> float:
        """Response time of the resonance [s] (:func:`response_time`)."""
        return response_time(self.resonance_frequency)

    def motional_admittance(self, frequency) -> np.ndarray:
        """Admittance of the Rm–Lm–Cm branch [S] at ``frequency`` [Hz]."""
        omega = 2.0 * np.pi * np.asarray(frequency, dtype=float)
        cm = self.motional_capacitance
        # Eq.1.9 prints "1 + R_mC_mω": the series branch R + jωL + 1/(jωC) makes it j·R_mC_mω.
        return 1j * omega * cm / (1.0 + 1j * omega * self.motional_resistance * cm
                                  - self.motional_inductance * cm * omega**2)

    def admittance(self, frequency) -> np.ndarray:
        """Y = I/V [S] at ``frequency`` [Hz] (Eq.1.9)."""
        omega = 2.0 * np.pi * np.asarray(frequency, dtype=float)
        return 1j * omega * self.clamped_capacitance + self.motional_admittance(frequency)

    def admittance_extrema(self) -> tuple[float, float]:
        """Frequencies [Hz] of the maximum and the minimum of |Y| (the measured f_r and f_a).

        Without losses they are Eq.1.10; with Rm > 0 they are searched on either side of
        √(f_r·f_a), where |Y| is unimodal.
        """
        from scipy.optimize import minimize_scalar

        f_r, f_a = self.resonance_frequency, self.antiresonance_frequency
        if self.motional_resistance == 0:
            return f_r, f_a
        middle = math.sqrt(f_r * f_a)
        found = []
        for sign, low, high in ((-1.0, 0.5 * f_r, middle), (1.0, middle, 2.0 * f_a)):
            result = minimize_scalar(
                lambda f: sign * math.log(abs(complex(self.admittance(f)))),
                bounds=(low, high), method="bounded", options={"xatol": 1e-10 * f_r},
            )
            if min(result.x - low, high - result.x) < 1e-6 * f_r:
                raise SimulationError(
                    f"|Y| has no {'maximum' if sign < 0 else 'minimum'} between {low:.4g} and "
                    f"{high:.4g} Hz: motional_resistance {self.motional_resistance:g} Ω damps it out"
                )
            found.append(float(result.x))
        return found[0], found[1]

    def mechanical(self, force_factor: float) -> MechanicalBranch:
        """Back through the analogy (Table 5.3): M = Lm·N², K = N²/Cm, c = Rm·N²."""
        squared = positive(force_factor, "force_factor") ** 2
        return MechanicalBranch(
            mass=self.motional_inductance * squared,
            stiffness=squared / self.motional_capacitance,
            damping=self.motional_resistance * squared,
        )


def bvd_from_mechanical(mass: float, stiffness: float, damping: float, force_factor: float,
                        clamped_capacitance: float) -> BVD:
    """BVD of a mechanical oscillator driven through the force factor N (Table 5.3)."""
    squared = positive(force_factor, "force_factor") ** 2
    return BVD(
        clamped_capacitance=clamped_capacitance,
        motional_capacitance=squared / positive(stiffness, "stiffness"),
        motional_inductance=positive(mass, "mass") / squared,
        motional_resistance=non_negative(damping, "damping") / squared,
    )


def bvd_from_motor(motor) -> BVD:
    """BVD of a motor at low excitation level (Table 3.1): no slip, the OM and MM move together.

    The motional branch is the lowest mode of the stuck chain (the translation mode of Table 3.1)
    as the actuator sees it (Fig.5.11, Eq.5.3-5.5 with one mode). With the chain's mass-normalised
    mode φ (slider mass on the oscillating mass), its elongation across the actuator
    p = φ_o − φ_c, its pulsation ω and modal damping c = φᵀCφ:
    Lm = 1/(N²p²), Cm = N²p²/ω², Rm = c/(N²p²), N = k·free_stroke/max_voltage, C0 =
    ``motor.actuator.capacitance``. The mass the analogy sees, 1/p², is the OM and MM's when the
    actuator is the only spring (a rigid casing: Lm = (m_o + m_s)/N², Cm = N²/k); a mount in
    series (the tribometer's hinge, §3.1.1.3) shares the mode's deformation, so the actuator
    deforms less per modal mass and the analogy sees more than OM + MM. A modal structure is
    refused: its modes come from the FEM with one motional branch per mode (Fig.5.11).
    """
    structure = motor.structure
    if isinstance(structure, ModalStructure):
        raise ConfigError(f"{motor.name}: the one-branch BVD (Table 3.1) needs a lumped structure; "
                          "a modal structure has one motional branch per mode (Fig.5.11)")
    actuator = motor.actuator
    factor = force_factor(actuator.stiffness, actuator.free_stroke, actuator.max_voltage)
    stuck = replace(structure, oscillating_mass=structure.oscillating_mass + motor.slider.mass)
    chain = stuck.state_space(actuator.stiffness, actuator.damping)
    n = chain.A.shape[0] // 2
    # Second-order form of the chain: the piezo force enters as M⁻¹·b with b = ±1 per mass (a
    # force pair across the actuator), so M and b follow from B's piezo column.
    piezo = chain.B[n:, 0]
    mass = np.diag(1.0 / np.abs(piezo))
    pair = np.sign(piezo)
    stiffness = -mass @ chain.A[n:, :n]
    damping = -mass @ chain.A[n:, n:]
    import scipy.linalg

    eigenvalues, shapes = scipy.linalg.eigh(0.5 * (stiffness + stiffness.T), mass)
    mode = shapes[:, 0]
    elongation = float(pair @ mode)
    squared = positive(factor, "force_factor") ** 2 * elongation**2
    return BVD(clamped_capacitance=actuator.capacitance,
               motional_capacitance=squared / eigenvalues[0],
               motional_inductance=1.0 / squared,
               motional_resistance=float(mode @ damping @ mode) / squared)


def drive_current(signal: Signal, t, *, capacitance: float | None = None, bvd: BVD | None = None,
                  harmonics: int = 256) -> np.ndarray:
    """Current [A] drawn by ``signal`` at times ``t``: C0·dV/dt, plus the motional current.

    Give ``capacitance`` (a pure capacitance) or ``bvd``. The motional current is the periodic
    steady state: the signal's Fourier series (``harmonics`` terms) filtered by the motional
    admittance; it converges as 1/harmonics even for x², because the inductance smooths the edge.
    Ideal steps (:meth:`Signal.jumps`) carry the charge C0·ΔV in no time and are not in the result.
    """
    return _current_function(signal, _clamped_capacitance(capacitance, bvd), bvd, harmonics)(t)


@dataclass(frozen=True)
class DrivePower:
    """Current and power drawn over one period of steady state."""

    rms_current: float  # [A]
    peak_current: float  # [A]
    active_power: float  # [W] dissipated in Rm (C0 and the amplifier's slewing excluded)
    reactive_power: float  # [var] Fryze: √(S² − P²), S = V_rms(AC part) · I_rms
    apparent_power: float  # [VA]


def drive_power(signal: Signal, *, capacitance: float | None = None, bvd: BVD | None = None,
                current_limit: float | None = None, harmonics: int = 256) -> DrivePower:
    """RMS and peak current, active and reactive power of ``signal`` into the piezo.

    An ideal step needs ``current_limit``: the amplifier then slews it at I_lim/C0, drawing I_lim
    for t_load = C0·|ΔV|/I_lim, assumed short against the period. The smooth parts must stay within
    the limit (see :func:`max_frequency_at_full_voltage`). The DC part of V carries no current, so
    the apparent power uses the RMS of V minus its mean.
    """
    clamped = _clamped_capacitance(capacitance, bvd)
    steps = signal.jumps()
    if steps and current_limit is None:
        raise ConfigError(
            f"signal {signal.name!r} steps by {steps[0][1]:g} V: an ideal edge draws an unbounded "
            f"current; give current_limit (the amplifier slews it at I_lim/C)"
        )
    period = signal.period
    nodes, weights = quadrature(signal, harmonics)
    edges = np.concatenate([signal.breakpoints(), [signal.pattern_duration]])
    inset = 1e-9 * period
    probes = np.sort(np.concatenate([np.mod(edges + inset, period), np.mod(edges - inset, period),
                                     nodes]))
    current_at = _current_function(signal, clamped, bvd, harmonics)
    peak = largest_magnitude(current_at, probes)
    current = current_at(nodes)
    motional = current - clamped * signal.derivative(nodes)
    current_squared = float(np.sum(weights * current**2))  # ∫ i² dt
    if current_limit is not None:
        current_limit = positive(current_limit, "current_limit")
        if peak > current_limit:
            raise ConfigError(
                f"signal {signal.name!r} needs {peak:.4g} A on its smooth part, above "
                f"current_limit {current_limit:g} A: lower the frequency or the amplitude"
            )
    for _, size in steps:  # a slewed edge: I_lim during t_load = C0·|ΔV|/I_lim
        current_squared += current_limit * clamped * abs(size)
        peak = current_limit
    rms_current = math.sqrt(current_squared / period)
    voltage = signal.voltage(nodes)
    mean = np.sum(weights * voltage) / period
    rms_voltage = math.sqrt(float(np.sum(weights * (voltage - mean) ** 2)) / period)
    active = 0.0 if bvd is None else bvd.motional_resistance * float(
        np.sum(weights * motional**2)) / period
    apparent = rms_voltage * rms_current
    return DrivePower(
        rms_current=rms_current,
        peak_current=peak,
        active_power=active,
        reactive_power=math.sqrt(max(apparent**2 - active**2, 0.0)),
        apparent_power=apparent,
    )


def max_frequency_at_full_voltage(signal: Signal, capacitance: float, current_limit: float, *,
                                  amplitude: float | None = None,
                                  drop_fraction: float = 0.1) -> float:
    """Highest pattern frequency [Hz] at which the amplifier still follows ``signal``'s shape.

    ``signal`` gives the shape and the dead time; ``amplitude`` (default its own) the voltage.
    Smooth parts: the peak C·|dV/dt| grows as f and must stay ≤ I_lim (x²: 2ΔV·f, so
    f ≤ I_lim/(2CΔV)). Ideal steps: the amplifier slews them at I_lim/C, taking
    t_load = C·|ΔV|/I_lim (footnote of Eq.1.11); a step into the dead time must fit in it (any
    frequency then), any other step may take at most ``drop_fraction`` of the pattern
    (default 0.1: x² becomes at worst a 90/10 sawtooth), so f ≤ drop_fraction/t_load.
    """
    expect(signal, Signal, "signal")
    capacitance = positive(capacitance, "capacitance")
    current_limit = positive(current_limit, "current_limit")
    scale = 1.0 if amplitude is None else positive(amplitude, "amplitude") / signal.amplitude
    if not 0.0 < drop_fraction <= 1.0:
        raise ConfigError(f"drop_fraction: must be in (0, 1], got {drop_fraction:g}")
    limits = []
    slope_per_hertz = scale * signal.peak_slope() / signal.frequency
    if slope_per_hertz > 0:
        limits.append(current_limit / (capacitance * slope_per_hertz))
    for time, size in signal.jumps():
        slew_time = capacitance * abs(size) * scale / current_limit
        if signal.dead_time > 0 and time == signal.pattern_duration:
            if slew_time > signal.dead_time:
                raise ConfigError(
                    f"signal {signal.name!r}: its {abs(size) * scale:g} V step takes "
                    f"{slew_time:.3g} s at current_limit, longer than its dead time "
                    f"{signal.dead_time:.3g} s"
                )
        elif slew_time > 0:
            limits.append(drop_fraction / slew_time)
    # No smooth slope and no step to slew (a flat drive): the amplifier follows any frequency.
    return min(limits, default=math.inf)


def _clamped_capacitance(capacitance, bvd) -> float:
    if (capacitance is None) == (bvd is None):
        raise ConfigError("give either capacitance or bvd (the BVD contains C0)")
    return bvd.clamped_capacitance if bvd is not None else positive(capacitance, "capacitance")


def _current_function(signal: Signal, clamped: float, bvd: BVD | None, harmonics: int):
    """t -> i(t) = C0·dV/dt + the motional current's periodic steady state."""
    if bvd is None:
        return lambda t: clamped * signal.derivative(t)
    # V = a0 + Re Σ (a_n − i·b_n)·e^{iω_n t}; the DC term sees Y_m(0) = 0.
    _, a_n, b_n = signal.fourier(harmonics)
    frequencies = np.arange(1, harmonics + 1) / signal.period
    phasors = bvd.motional_admittance(frequencies) * (a_n - 1j * b_n)

    def current(t):
        t = np.asarray(t, dtype=float)
        flat = t.ravel()
        motional = np.empty(flat.size)
        for first in range(0, flat.size, 4096):  # bounded memory
            chunk = flat[first:first + 4096]
            motional[first:first + chunk.size] = np.real(
                np.exp(2j * np.pi * np.outer(chunk, frequencies)) @ phasors)
        return clamped * signal.derivative(t) + motional.reshape(t.shape)

    return current


def admittance_curve(bvd: BVD, frequency=None) -> tuple[np.ndarray, np.ndarray]:
    """(frequency, Y) over ``frequency``, by default f_r/2 to 3·f_a/2 in 2001 points."""
    if frequency is None:
        frequency = np.linspace(0.5 * bvd.resonance_frequency, 1.5 * bvd.antiresonance_frequency,
                                2001)
    with np.errstate(divide="ignore", invalid="ignore"):  # Rm = 0: |Y| is infinite at f_r
        return frequency, bvd.admittance(frequency)


def plot_admittance(path, bvd: BVD, frequency, admittance) -> None:
    """|Y| and its phase against frequency with f_r and f_a marked (Fig.1.10 b), as PNG."""
    f_r, f_a = bvd.resonance_frequency, bvd.antiresonance_frequency
    from matplotlib.figure import Figure  # Agg canvas, no global backend state

    figure = Figure(figsize=(7, 6), constrained_layout=True)
    magnitude_axes, phase_axes = figure.subplots(2, 1, sharex=True)
    magnitude_axes.semilogy(frequency, np.abs(admittance))
    magnitude_axes.set_ylabel("|Y| [S]")
    phase_axes.plot(frequency, np.degrees(np.angle(admittance)))
    phase_axes.set_ylabel("phase of Y [°]")
    phase_axes.set_xlabel("frequency [Hz]")
    for axes in (magnitude_axes, phase_axes):
        axes.axvline(f_r, color="tab:red", linestyle="--", label=f"f_r = {f_r:.4g} Hz")
        axes.axvline(f_a, color="tab:green", linestyle="--", label=f"f_a = {f_a:.4g} Hz")
        axes.grid(True, which="both", alpha=0.3)
    magnitude_axes.legend()
    save_figure(figure, path, dpi=120)

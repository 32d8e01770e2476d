"""Ultrasonic SPA (§6.2.4): the resonant two-mode drive of Eq.6.11, its tuning, regimes, limits.

The US-SPA's shell has its two actuation modes at f and ≈ 2f above 20 kHz (Table 6.3). The
ultrasonic QST (signal ``"ultrasonic-qst"``, Eq.6.11) drives them at once,

    V(θ) = A[C·sin θ + D·sin(2θ + Φ) + B],        θ = ωt + φ,

and C, D, Φ are chosen so that the *displacement* of the contact point, not the voltage, is the
quasi-sawtooth of Eq.6.4: fundamental : harmonic = 1 : 1/3 with the sawtooth phase.

Tuning (:func:`tune_qst`). Each tone k = 1, 2 reaches the contact point with a gain G_k [m/V]
and a phase ψ_k (the modal response at kω). With θ' = θ + ψ1 the displacement is
C·G1·sin θ' + D·G2·sin(2θ' + Φ + ψ2 − 2ψ1), so

    D/C = r·G1/G2,        Φ = Φ_x − ψ2 + 2ψ1,

r = 1/3 the target harmonic ratio and Φ_x the target displacement phase: π for the forward
sawtooth series sin θ − sin 2θ/2 + ... (slow rise, fast return: Eq.6.4's Φ = π), 0 for its time
mirror (backward). Reversing a displacement pattern in time maps Φ_x to π − Φ_x
(:func:`reversed_phase`).

How Eq.6.11's "D × 1/3" is read: the thesis sets C = 1, D = 0.34 from single-tone amplitudes
2.78 µm (22.0 kHz) and 2.76 µm (45.1 kHz) at the same voltage. D = (1/3)·2.78/2.76 = 0.336 ≈ 0.34
holds only if D *replaces* the 1/3 of Eq.6.4 (the harmonic's voltage weight is D). Read literally,
D·(1/3) would need D = 2.78/2.76 = 1.007; D = 0.34 read literally would give a displacement ratio
0.34/3·2.76/2.78 = 0.113 ≈ 1/9, not a QST. stickslip takes D as the harmonic's full weight (the
signal's ``second_mode_weight``); :attr:`QstTuning.literal_second_weight` gives the other reading.

With amplitudes only (no phases, as the thesis measured), each tone is taken at its resonance,
ψ = −π/2 for both, so Φ = Φ_x − π/2: the forward QST needs Φ = π/2 in voltage. The thesis' Φ = π
(Eq.6.4) then makes the displacement phase π/2, a pattern symmetric in time that moves nothing;
it is the 45.1 vs 44.0 kHz mismatch (the harmonic driven below its mode lags less than 90°) that
moves it off that symmetry (docs/ultrasonic.md).

Reversing the drive (:func:`reversed_drive`, :func:`directions`). Two ways: the harmonic's
phase Φ → Φ + π, which shifts the displacement by half a period and negates it (the exact mirror
image for linear modes and an odd friction law), or the voltage pattern mirrored in time (the
signal's ``direction = -1``), which is Φ → π − Φ and moves the displacement phase to
π − Φ_x + 2δ, δ = ψ2 − 2ψ1 (:func:`modal_phase_offset`): a drive phase chosen for one direction
leaves the time-mirrored one mistuned by 2δ. The two coincide at Φ = 0 and Φ = π (the thesis'
Φ). With the thrust-axis offset of ``[contact.thrust_offset]`` (F_N = F_N0 + κF, the same
contact law as every motor's) the friction is stronger in one sliding sense than in the other
and the directions differ: the US-SPA preset's measured asymmetry (docs/ultrasonic.md);
:func:`co_located` removes it (the thesis' hybrid model of Fig.6.18).

Regimes (:func:`regime`): slip-slip when the moving mass never sticks to the shaft in steady
state (fraction of time stuck per cycle, :func:`stickslip.metrics.stuck_fractions`), stick-slip
otherwise. Start-up (:func:`startup`): the cycles until the shaft's displacement pattern settles
(resonance build-up, Fig.6.18) and until the speed does. Amplifier (:func:`amplifier_demand`): the
peak current C·max|dV/dt| (≈ C·ω·V per harmonic) against the amplifier's limit.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import metrics
from .errors import ConfigError, FileFormatError, unknown_name
from .motor import Motor
from .signals import UltrasonicQstSignal, make_signal
from .tabular import header_cell, read_rows
from .units import quantity

QST_HARMONIC_RATIO = 1.0 / 3.0  # Eq.6.4: harmonic / fundamental of the displacement
FORWARD_PHASE = math.pi  # Eq.6.4: sin θ + 1/3·sin(2θ + π), the sawtooth series' first terms
RESONANCE_LAG = -math.pi / 2  # displacement phase of a mode driven at its resonance
SLIP_SLIP_LIMIT = 0.01  # largest steady stuck fraction per cycle of a slip-slip regime
PATTERN_TOLERANCE = 0.02  # relative change of the per-cycle harmonic amplitudes: settled


def wrap(phase: float) -> float:
    """``phase`` in (−π, π]."""
    wrapped = math.remainder(float(phase), 2 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


def reversed_phase(phase: float) -> float:
    """The displacement phase Φ_x of the time-mirrored pattern: π − Φ_x (wrapped)."""
    return wrap(math.pi - phase)


def target_phase(direction: int) -> float:
    """Displacement phase Φ_x of the QST moving the slider forward (+1) or backward (−1)."""
    if direction not in (1, -1):
        raise ConfigError(f"direction: must be +1 or -1, got {direction!r}")
    return FORWARD_PHASE if direction == 1 else reversed_phase(FORWARD_PHASE)


# ---------------------------------------------------------------------- single tones
@dataclass(frozen=True)
class ToneResponse:
    """Displacement of the contact point under one sine tone: amplitude [m] at ``voltage`` [V]
    (the tone's voltage amplitude) and phase [rad] relative to the voltage (None: unmeasured)."""

    frequency: float  # [Hz]
    amplitude: float  # [m]
    phase: float | None = None  # [rad]
    voltage: float = 1.0  # [V]

    def __post_init__(self):
        for name in ("frequency", "amplitude", "voltage"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ConfigError(f"tone {name}: must be a finite number > 0, got {value!r}")
        if self.phase is not None and not math.isfinite(self.phase):
            raise ConfigError(f"tone phase: must be finite, got {self.phase!r}")

    @property
    def gain(self) -> float:
        """|G| [m/V]."""
        return self.amplitude / self.voltage


def model_tone(motor: Motor, frequency: float, voltage: float | None = None) -> ToneResponse:
    """The model's single-tone response at ``frequency`` [Hz]: the linear structure's
    displacement at the contact point (the moving mass stuck on it through the contact stiffness;
    with the thesis' one-input coupling the structure does not see it). ``voltage``: the tone's
    amplitude, default half the actuator's range, a sine over the full range as §6.2.4 measured."""
    from .experiments.frf import frequency_response

    if voltage is None:
        voltage = 0.5 * (motor.actuator.max_voltage - motor.actuator.min_voltage)
    response = complex(frequency_response(motor, [frequency], "oscillating_displacement")[0])
    return ToneResponse(float(frequency), abs(response) * voltage, math.atan2(
        response.imag, response.real), float(voltage))


def read_tones(path) -> tuple[ToneResponse, ToneResponse]:
    """Two measured tones from a CSV file: header ``frequency[Hz],amplitude[um]`` and optionally
    ``phase[deg]`` and ``voltage[V]`` (units in brackets, any pint unit), one row per mode."""
    source, rows = read_rows(path, "frequency, amplitude and optionally phase, voltage columns")
    header = [header_cell(cell) for cell in rows[0][1]]
    if any(cell is None for cell in header):
        raise FileFormatError(f"{source}:{rows[0][0]}: a header of column names with units in "
                              f"brackets is expected, e.g. frequency[Hz],amplitude[um],phase[deg]")
    columns = {name: (index, unit) for index, (name, unit) in enumerate(header)}
    for name in ("frequency", "amplitude"):
        if name not in columns:
            raise FileFormatError(f"{source}: no {name!r} column (header: "
                                  f"{','.join(rows[0][1])})")
    units = {"frequency": "Hz", "amplitude": "m", "phase": "rad", "voltage": "V"}
    tones = []
    for number, cells in rows[1:]:
        values = {}
        for name, unit in units.items():
            if name not in columns:
                continue
            index, given = columns[name]
            if index >= len(cells):
                raise FileFormatError(f"{source}:{number}: missing the {name} cell")
            text = cells[index].strip() + (f" {given}" if given else "")
            try:
                values[name] = quantity(text, unit, f"{source}:{number}: {name}")
            except ConfigError as error:
                raise FileFormatError(str(error)) from None
        try:
            tones.append(ToneResponse(**values))
        except ConfigError as error:
            raise FileFormatError(f"{source}:{number}: {error}") from None
    if len(tones) != 2:
        raise FileFormatError(f"{source}: expected two rows (the tones at the two modes), got "
                              f"{len(tones)}")
    return tuple(sorted(tones, key=lambda tone: tone.frequency))


# ---------------------------------------------------------------------- tuning
@dataclass(frozen=True)
class QstTuning:
    """C, D and Φ of Eq.6.11 and what they are expected to give."""

    first_mode_weight: float  # C
    second_mode_weight: float  # D (the harmonic's full voltage weight)
    harmonic_phase: float  # Φ [rad]
    ratio: float  # target displacement harmonic ratio
    displacement_phase: float  # target Φ_x [rad]
    phases_measured: bool  # False: both tones assumed at resonance

    @property
    def literal_second_weight(self) -> float:
        """D under the literal reading of Eq.6.11, D·(1/3): 3·D/C normalised as C = 1."""
        return 3.0 * self.second_mode_weight / self.first_mode_weight

    def signal(self, frequency, amplitude) -> UltrasonicQstSignal:
        """The ultrasonic QST with these weights at ``frequency`` and ``amplitude``."""
        return make_signal("ultrasonic-qst", frequency=frequency, amplitude=amplitude,
                           first_mode_weight=self.first_mode_weight,
                           second_mode_weight=self.second_mode_weight,
                           harmonic_phase=self.harmonic_phase)

    def to_dict(self) -> dict:
        """Plain values for reports (phases in rad)."""
        return {"C": self.first_mode_weight, "D": self.second_mode_weight,
                "phi": self.harmonic_phase, "phi_deg": math.degrees(self.harmonic_phase),
                "D_literal_reading": self.literal_second_weight,
                "target_ratio": self.ratio, "target_displacement_phase": self.displacement_phase,
                "phases_measured": self.phases_measured}


def tune_qst(first: ToneResponse, second: ToneResponse, *, ratio: float = QST_HARMONIC_RATIO,
             direction: int = 1, displacement_phase: float | None = None) -> QstTuning:
    """C, D, Φ giving a displacement harmonic ratio ``ratio`` with the phase of ``direction``
    (module docstring). The larger weight is 1 (the thesis: C = 1). Phases missing from either
    tone are taken at resonance (−π/2)."""
    if not (math.isfinite(ratio) and 0 < ratio <= 10):
        raise ConfigError(f"ratio: expected a harmonic ratio in (0, 10], got {ratio!r}")
    phase_x = target_phase(direction) if displacement_phase is None else wrap(displacement_phase)
    measured = first.phase is not None and second.phase is not None
    psi1 = first.phase if measured else RESONANCE_LAG
    psi2 = second.phase if measured else RESONANCE_LAG
    weight = ratio * first.gain / second.gain  # D/C
    c, d = (1.0, weight) if weight <= 1 else (1.0 / weight, 1.0)
    return QstTuning(c, d, wrap(phase_x - psi2 + 2 * psi1), float(ratio), phase_x, measured)


def tune_from_model(motor: Motor, frequency: float | None = None, *,
                    ratio: float = QST_HARMONIC_RATIO, direction: int = 1) -> QstTuning:
    """:func:`tune_qst` on the model's tones at f and 2f (default f: the motor's drive)."""
    frequency = motor.drive.frequency if frequency is None else float(frequency)
    return tune_qst(model_tone(motor, frequency), model_tone(motor, 2 * frequency),
                    ratio=ratio, direction=direction)


def tuned_motor(motor: Motor, tuning: QstTuning, frequency: float | None = None,
                amplitude: float | None = None) -> Motor:
    """``motor`` driven by the tuned ultrasonic QST (default: its own frequency and amplitude)."""
    frequency = motor.drive.frequency if frequency is None else frequency
    amplitude = motor.drive.amplitude if amplitude is None else amplitude
    return motor.with_drive(tuning.signal(frequency, amplitude))


OBJECTIVES = ("speed", "symmetry")
OPTIMISE_PERIODS = 300  # drive periods per candidate: start-up and speed settled (US-SPA)


def optimise_qst(motor: Motor, objective: str = "speed", ratios=(0.2, 0.27, 1 / 3, 0.4, 0.5),
                 phase_offsets=(-0.4, -0.2, 0.0, 0.2, 0.4), periods: int = OPTIMISE_PERIODS
                 ) -> dict:
    """Beyond Eq.6.4's 1 : 1/3: the displacement ratio r and phase Φ_x = π + δ (forward; the
    backward pattern its time mirror) over a grid, each tuned from the model and simulated both
    ways. ``objective`` "speed" keeps the fastest forward run, "symmetry" the smallest
    |asymmetry| among the runs at least half as fast as the fastest. Returns the chosen
    tunings, their speeds and every candidate (r, δ, v+, v−)."""
    from .simulate import simulate

    if objective not in OBJECTIVES:
        raise ConfigError(f"objective: expected one of {', '.join(OBJECTIVES)}, got "
                          f"{objective!r}")
    tones = (model_tone(motor, motor.drive.frequency),
             model_tone(motor, 2 * motor.drive.frequency))
    candidates = []
    for ratio in ratios:
        for offset in phase_offsets:
            phase = wrap(FORWARD_PHASE + offset)
            tunings = (tune_qst(*tones, ratio=ratio, displacement_phase=phase),
                       tune_qst(*tones, ratio=ratio, displacement_phase=reversed_phase(phase)))
            speeds = [simulate(tuned_motor(motor, t), periods=periods).metrics()["mean_speed"]
                      for t in tunings]
            candidates.append((float(ratio), float(offset), *speeds, tunings))
    fastest = max(c[2] for c in candidates)
    if objective == "speed":
        best = max(candidates, key=lambda c: c[2])
    else:
        fast = [c for c in candidates if c[2] >= 0.5 * fastest and c[3] < 0]
        best = min(fast or candidates, key=lambda c: abs(metrics.asymmetry(c[2], c[3])))
    return {"objective": objective, "ratio": best[0], "phase_offset": best[1],
            "forward": best[4][0], "backward": best[4][1], "forward_speed": best[2],
            "backward_speed": best[3], "asymmetry": metrics.asymmetry(best[2], best[3]),
            "candidates": [c[:4] for c in candidates]}


# ---------------------------------------------------------------------- the two directions
REVERSALS = ("harmonic", "time")


def modal_phase_offset(motor: Motor, frequency: float | None = None) -> float:
    """δ = ψ2 − 2ψ1 [rad]: the displacement phase Φ_x = Φ + δ of a drive phase Φ, from the
    model's tones at f and 2f (default f: the motor's drive). −π/2 + π = π/2 for two modes
    driven at their resonances; the mismatch of the second mode moves it."""
    frequency = motor.drive.frequency if frequency is None else float(frequency)
    first, second = model_tone(motor, frequency), model_tone(motor, 2 * frequency)
    return wrap(second.phase - 2 * first.phase)


def reversed_drive(drive: UltrasonicQstSignal, reversal: str = "harmonic"
                   ) -> UltrasonicQstSignal:
    """The ultrasonic QST driving the other way: ``"harmonic"`` Φ → Φ + π, or ``"time"`` the
    pattern mirrored in time (the signal's ``direction = -1``, equivalent to Φ → π − Φ)."""
    if reversal not in REVERSALS:
        raise unknown_name("reversal", str(reversal), REVERSALS)
    if not isinstance(drive, UltrasonicQstSignal):
        raise ConfigError(f"reversal: the drive must be the ultrasonic QST (Eq.6.11), got "
                          f"{getattr(drive, 'name', type(drive).__name__)!r}")
    if reversal == "time":
        return drive.reversed()
    return dataclasses.replace(drive, harmonic_phase=wrap(drive.harmonic_phase + math.pi))


def co_located(motor: Motor) -> Motor:
    """``motor`` with the friction line on the thrust axis (no ``[contact.thrust_offset]``):
    the thesis' hybrid model (Fig.6.18), whose directions are mirror images."""
    return motor.replace(contact=dataclasses.replace(motor.contact, thrust_offset=None))


def directions(motor: Motor, reversal: str = "harmonic", periods: int = OPTIMISE_PERIODS
               ) -> dict:
    """``motor``'s drive and its reversal (:func:`reversed_drive`) simulated for ``periods``:
    the two mean speeds, the asymmetry (|v+| − |v−|)/mean (:func:`stickslip.metrics.asymmetry`)
    and each run's displacement phase Φ_x and largest stuck fraction."""
    from .simulate import simulate

    runs = [simulate(m, periods=periods) for m in
            (motor, motor.with_drive(reversed_drive(motor.drive, reversal)))]
    speeds = [run.metrics()["mean_speed"] for run in runs]
    report = {"reversal": reversal, "forward_speed": speeds[0], "backward_speed": speeds[1],
              "asymmetry": metrics.asymmetry(*speeds)}
    for key, run in zip(("forward", "backward"), runs):
        report[f"{key}_displacement_phase"] = harmonic_content(run.dataset)["displacement_phase"]
        report[f"{key}_largest_stuck_fraction"] = regime(run.dataset)["largest_stuck_fraction"]
    return report


# ---------------------------------------------------------------------- analysis of a run
def _cycle_projections(dataset, variable: str = "oscillating_displacement") -> np.ndarray:
    """(periods, 2, 2): per drive period, (2/T)·∫ x·sin(kθ) dt and (2/T)·∫ x·cos(kθ) dt for
    k = 1, 2 (θ = 2πt/T), by the trapezoidal rule on the run's own steps (the time grid has a
    node on every period boundary)."""
    time = dataset["time"].values
    values = dataset[variable].values
    period = float(dataset.attrs["period"])
    periods = int(dataset.attrs["periods"])
    cycle = np.minimum((time[:-1] / period + 1e-9).astype(np.int64), periods - 1)
    dt = np.diff(time)
    theta = 2 * math.pi * time / period
    out = np.zeros((periods, 2, 2))
    for k in (1, 2):
        for j, wave in enumerate((np.sin, np.cos)):
            product = values * wave(k * theta)
            out[:, k - 1, j] = 2 / period * np.bincount(
                cycle, weights=0.5 * (product[1:] + product[:-1]) * dt, minlength=periods)
    return out


def harmonic_content(dataset, cycles: int | None = None,
                     variable: str = "oscillating_displacement") -> dict:
    """Fundamental and second-harmonic amplitude [m], their ratio and the displacement phase
    Φ_x = φ2 − 2φ1 of ``variable`` (x ≈ Σ a_k sin(kθ + φ_k)) over the last ``cycles`` drive
    periods (default: the last quarter of the run)."""
    periods = int(dataset.attrs["periods"])
    cycles = max(1, periods // 4) if cycles is None else int(cycles)
    if not 1 <= cycles <= periods:
        raise ConfigError(f"cycles: expected 1..{periods}, got {cycles}")
    (s1, c1), (s2, c2) = _cycle_projections(dataset, variable)[-cycles:].mean(axis=0)
    first, second = math.hypot(s1, c1), math.hypot(s2, c2)
    return {"fundamental": first, "harmonic": second,
            "ratio": second / first if first > 0 else math.nan,
            "displacement_phase": wrap(math.atan2(c2, s2) - 2 * math.atan2(c1, s1))}


def regime(dataset, limit: float = SLIP_SLIP_LIMIT) -> dict:
    """Slip-slip or stick-slip: the mean and largest fraction of each steady cycle during which
    the moving mass sticks to the shaft (:func:`stickslip.metrics.stuck_fractions`)."""
    fractions = metrics.stuck_fractions(dataset)
    steps = metrics.step_sizes(dataset)
    start = metrics.steady_state_start(steps)
    steady = fractions[start:] if start is not None and start < fractions.size else fractions[
        -max(1, fractions.size // 4):]
    largest = float(np.max(steady))
    return {"regime": "slip-slip" if largest <= limit else "stick-slip",
            "stuck_fraction": float(np.mean(steady)), "largest_stuck_fraction": largest}


def startup(dataset, tolerance: float = PATTERN_TOLERANCE) -> dict:
    """Cycles of the start-up transient (Fig.6.18): until the shaft's per-cycle fundamental and
    harmonic amplitudes stay within ``tolerance`` of their final values (the resonances built
    up), and until the moving mass's step per cycle is steady."""
    period = float(dataset.attrs["period"])
    per_cycle = np.hypot(*np.moveaxis(_cycle_projections(dataset), 2, 0))  # (periods, 2)
    final = per_cycle[-1]
    off = np.any(np.abs(per_cycle - final) > tolerance * np.maximum(final, 1e-300), axis=1)
    outside = np.nonzero(off)[0]
    settled = 0 if outside.size == 0 else int(outside[-1] + 1)
    speed_from = metrics.steady_state_start(metrics.step_sizes(dataset))
    return {"pattern_settled_cycle": settled, "pattern_settled_time": settled * period,
            "speed_steady_cycle": speed_from,
            "speed_steady_time": None if speed_from is None else speed_from * period}


def amplifier_demand(motor: Motor) -> dict:
    """Peak current of the drive into the actuator's capacitance, C·max|dV/dt| (per harmonic
    C·kω·V_k), against the amplifier's current limit, and the highest frequency at which the
    amplifier still follows the pattern at full voltage (:mod:`stickslip.electrical`)."""
    from .electrical import max_frequency_at_full_voltage

    drive, capacitance = motor.drive, motor.actuator.capacitance
    peak = capacitance * drive.peak_slope()
    limit = None if motor.amplifier.ideal else motor.amplifier.lowest_limit
    highest = math.inf if limit is None else max_frequency_at_full_voltage(
        drive, capacitance, limit)
    return {"peak_current": peak, "current_limit": limit, "follows": limit is None or peak <= limit,
            "highest_frequency": highest, "frequency": drive.frequency}


def summary(result) -> dict:
    """The ultrasonic metrics of a run: speed, regime, start-up, harmonic content, amplifier."""
    dataset = result.dataset
    return {"mean_speed": metrics.mean_speed(dataset), **regime(dataset), **startup(dataset),
            **harmonic_content(dataset), **amplifier_demand(result.motor)}


def read_tones_or_numbers(csv: str | Path | None = None, amplitudes=None, phases=None,
                          frequencies=None, voltage: float = 1.0):
    """Two tones from a CSV file (:func:`read_tones`) or from two amplitudes [m] (and optionally
    two phases [rad] and two frequencies [Hz], default 1 and 2)."""
    if (csv is None) == (amplitudes is None):
        raise ConfigError("give the tones as a CSV file or as two amplitudes, not both")
    if csv is not None:
        return read_tones(csv)
    if len(amplitudes) != 2 or (phases is not None and len(phases) != 2):
        raise ConfigError("amplitudes (and phases): expected two values, one per mode")
    frequencies = frequencies or (1.0, 2.0)
    phases = phases or (None, None)
    return tuple(ToneResponse(float(f), float(a), None if p is None else float(p), voltage)
                 for f, a, p in zip(frequencies, amplitudes, phases))

"""Sizing milestones of the thesis' design methodology (§7.2, Fig.7.1) and the consistency check.

Each milestone is a function that returns a :class:`Milestone`: passed or violated, with a
relative ``margin`` (>= 0 passes; 0.2 means 20 % to spare, -0.5 means 50 % short) and the value
and limit it compares. In the order of Fig.7.1 (mechanical design, then performance):

* ``amplification`` — the shell's amplification ratio within the empirical [2; 6] (Fig.2.6);
* ``speed`` — speed ≈ step size × actuation frequency below the first resonance (§2.2.3,
  §7.2): the step is at most the free stroke, so v ≤ δ_free·f_r;
* ``frequency`` — the actuation frequency below the resonances of the motor (§7.2), here the
  slip-phase resonance of the actuator on its oscillating mass (the moving mass is free while
  it slips); with QST-3f its third harmonic too (its energy sits at 1-3 f, §7.2: the higher
  stiffness noise asks for);
* ``force`` — energy through the friction interface (§7.2, Eq.1.12): μ ≈ 0.5 (Fig.4.9), the
  preload F_N = F/μ from the force target (plus the payload's weight), and the actuator's force
  above the friction force μ·F_N to trigger slip; QST-3f gives half the x² force (Fig.6.13);
* ``threshold`` — the threshold voltage (§2.2.3.2): the actuator's force scales with voltage,
  so V_th ≈ V_max·μ·F_N/F_blocked must stay below the supply's voltage;
* ``supply`` — at full voltage the capacitance and the current limit bound the frequency (Eq.1.4,
  footnote of Eq.1.11; :func:`stickslip.electrical.max_frequency_at_full_voltage`);
* ``budget`` — the volume (from the ceramic) or mass budget;
* ``contact`` — the pin sized by Hertz for ≈ 10 MPa (Table 3.2, :mod:`stickslip.contact`),
  coated Ti-6Al-4V on the pin (it is always sliding, §4.2), dry machining and assembly;
* ``stroke`` — the pin-on-pad configuration takes any stroke the guidance allows (§7.2,
  Fig.7.2: "no matter the necessary stroke", M-SPA stroke "limited to the length of the
  guidance"): the pin sweeps a track of the stroke plus its contact width over the pad
  (:func:`stickslip.tribology.wear.pad_sliding_distance`), which the guidance and the pad (on
  the tribometer, the observation window in the OM, §3.1.1.2) must allow;
* ``lifetime`` — Archard wear of the pin over the lifetime target (:mod:`stickslip.tribology.
  wear`): the pin always slides (§4.3.1), ideal stick-slip slides it by the travel, so a cycle
  (back and forth over the stroke, or the thesis' 2 mm operating cycle, §3.3 note 11) slides it
  by its path; V = k·F_N·s with the wear rate of the 1st-body pair of §4.2 (coated Ti-6Al-4V
  pin on the composite pad, an order-of-magnitude assumption of ``data/materials.toml``), worn
  as a flat on the cylinder pin, whose depth must stay below the 100 µm the hinge and the
  preload spring are sized for (§3.1.1.2).

:func:`consistency` runs them for every catalogue actuator; :func:`refusal` names the milestone
that rules out the whole catalogue (``SpecificationError``, one line).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..contact.hertz import cylinder_on_flat
from ..contact.materials import material
from ..electrical import max_frequency_at_full_voltage
from ..errors import ConfigError, SpecificationError
from ..motor import STANDARD_GRAVITY
from ..signals import make_signal
from .catalogue import CatalogueActuator
from .spec import Spec

FRICTION_COEFFICIENT = 0.5  # Fig.4.9 (tribological monitoring), §7.2
AMPLIFICATION_WINDOW = (2.0, 6.0)  # Fig.2.6 (empirical, Belly and Charon 2012)
QST3_FORCE_RATIO = 0.5  # Fig.6.13: QST-3f 1 N against x² 2 N blocked force
QST3_SPEED_RATIO = 1.0  # Fig.6.13: QST-3f 7.5 mm/s, as x²
QST3_DBA_GAIN = -16.0  # §6.2.3.2: 80 dBA (x²) → 64 dBA (QST-3f) at 30 cm
QST3_HIGHEST_HARMONIC = 3
CONTACT_PRESSURE = 10e6  # [Pa] §7.2, Table 3.2 (max Hertz pressure 8.8 MPa at 5 N)
PIN_LENGTH = 10e-3  # [m] §3.1.1.2: b = 10 mm, the pin length of Table 3.2 (R30 x 10 mm)
PIN_MATERIAL, PAD_MATERIAL = "ti6al4v", "composite"  # §4.2: coated Ti-6Al-4V on the pin
# Volume of an SPA against its ceramic's (assumption: §3.1.1.1 puts a classical SPA under
# 200 mm³ around a 2x5x10 mm³ = 100 mm³ ceramic).
VOLUME_PER_CERAMIC = 2.0
# Allowable wear depth of the pin: "anticipated maximum wear height is arbitrarily estimated to
# 100 µm" (§3.1.1.2), what the hinge angle and the preload spring are sized for.
ALLOWABLE_WEAR_DEPTH = 100e-6  # [m] §3.1.1.2
ORDER = ("amplification", "speed", "frequency", "force", "threshold", "supply", "budget",
         "contact", "stroke", "lifetime")
TITLES = {
    "amplification": "amplification ratio in the window",
    "speed": "speed ≈ step × frequency below resonance",
    "frequency": "actuation frequency below the motor's resonances",
    "force": "actuator force above μ·F_N, preload from the force target",
    "threshold": "threshold voltage below the supply",
    "supply": "frequency at full voltage (capacitance, current limit)",
    "budget": "volume / mass budget",
    "contact": "Hertz pressure ≈ 10 MPa: pin radius and length",
    "stroke": "stroke within the guidance (pin track over the pad)",
    "lifetime": "pin wear over the lifetime (Archard) below the allowable depth",
}
SECTIONS = {"amplification": "Fig.2.5-2.6", "speed": "§2.2.3, §7.2", "frequency": "§7.2, §6.2.3",
            "force": "§7.2, Fig.4.9, Eq.1.12", "threshold": "§2.2.3.2",
            "supply": "Eq.1.4, Eq.1.11 footnote", "budget": "§3.1.1.1",
            "contact": "Table 3.2, §4.2, §7.2", "stroke": "§7.2 Fig.7.2, §3.1.1.2, §4.3.1",
            "lifetime": "§3.1.1.2, §3.3, §4.2, §4.3.1"}


@dataclass(frozen=True)
class Milestone:
    """One sizing milestone of §7.2: what is asked, what the design allows, the margin."""

    key: str
    passed: bool
    margin: float  # relative, >= 0 passes
    value: float  # SI, what is asked
    limit: float  # SI, what the design allows
    unit: str
    detail: str

    @property
    def title(self) -> str:
        """The milestone's title."""
        return TITLES[self.key]

    @property
    def section(self) -> str:
        """The thesis section the milestone comes from."""
        return SECTIONS[self.key]

    def to_dict(self) -> dict:
        """Plain JSON content of the milestone (SI)."""
        return {"milestone": self.key, "title": self.title, "section": self.section,
                "passed": self.passed, "margin": self.margin, "value": self.value,
                "limit": self.limit, "unit": self.unit, "detail": self.detail}


def _upper(key, value, limit, unit, detail) -> Milestone:
    """A milestone asking value <= limit."""
    margin = 1.0 - value / limit if limit > 0 else -math.inf
    return Milestone(key, value <= limit * (1 + 1e-12), margin, value, limit, unit, detail)


def amplification(actuator: CatalogueActuator) -> Milestone:
    """The amplification ratio within [2; 6] (Fig.2.6): beyond 6 the stiffness drops too low,
    below 2 the step is too small for the volume."""
    low, high = AMPLIFICATION_WINDOW
    ratio = actuator.amplification
    margin = min(ratio / low - 1.0, 1.0 - ratio / high)
    return Milestone("amplification", margin >= -1e-12, margin, ratio, high, "",
                     f"{actuator.name}: ratio {ratio:.3g} (window {low:g}-{high:g})")


def speed_limit(actuator: CatalogueActuator) -> float:
    """Largest speed [m/s] of the actuator: a step of its free stroke at its first resonance."""
    return actuator.free_stroke * actuator.resonance


def speed(spec: Spec, actuator: CatalogueActuator) -> Milestone:
    """v ≈ step × f, the step at most δ_free and f below the first resonance (§2.2.3)."""
    asked = max(spec.speed.low, spec.backward_speed.low) / QST3_SPEED_RATIO ** spec.noise_priority
    return _upper("speed", asked, speed_limit(actuator), "m/s",
                  f"{actuator.name}: δ_free {actuator.free_stroke * 1e6:.3g} µm × f_r "
                  f"{actuator.resonance:.4g} Hz")


def slip_resonance(actuator_stiffness: float, oscillating_mass: float,
                   mounting_stiffness: float = math.inf) -> float:
    """The actuator (in series with its mounting) on the oscillating mass alone [Hz]: the
    resonance the slip phase excites (the moving mass is free while it slips)."""
    from .mechanics import series_stiffness

    stiffness = series_stiffness(actuator_stiffness, mounting_stiffness)
    return math.sqrt(stiffness / oscillating_mass) / (2.0 * math.pi)


def frequency(actuation: float, resonance: float, signal: str = "x2",
              name: str = "") -> Milestone:
    """The actuation frequency (× 3 for QST-3f) below ``resonance`` [Hz] (§7.2)."""
    harmonic = QST3_HIGHEST_HARMONIC if signal == "qst3" else 1
    return _upper("frequency", harmonic * actuation, resonance, "Hz",
                  f"{name}{'3 × ' if harmonic > 1 else ''}{actuation:.4g} Hz against the "
                  f"resonance {resonance:.4g} Hz")


def required_force(spec: Spec) -> float:
    """The force [N] the contact must deliver: the target plus the payload's weight uphill."""
    target = spec.force.low if spec.force is not None else 0.0
    return target + spec.payload_mass * STANDARD_GRAVITY * max(math.sin(spec.payload_angle), 0.0)


def preload(spec: Spec) -> float:
    """The normal force [N]: imposed, or F/μ from the force target (§7.2)."""
    if spec.normal_force is not None:
        return spec.normal_force.value
    return required_force(spec) / FRICTION_COEFFICIENT / (
        QST3_FORCE_RATIO if spec.noise_priority else 1.0)


def force(spec: Spec, actuator: CatalogueActuator, normal_force: float | None = None
          ) -> Milestone:
    """The friction force μ·F_N carries the force target (QST-3f: half of it, Fig.6.13), and
    the actuator's blocked force exceeds μ·F_N so that it can trigger slip (§7.2)."""
    normal = preload(spec) if normal_force is None else normal_force
    friction = FRICTION_COEFFICIENT * normal
    ratio = QST3_FORCE_RATIO if spec.noise_priority else 1.0
    needed = required_force(spec)
    # Two conditions: needed <= ratio·μ·F_N and μ·F_N < F_blocked; the tighter margin decides.
    carried = _upper("force", needed, ratio * friction, "N", "")
    slipped = _upper("force", friction, actuator.blocked_force, "N", "")
    worst = min((carried, slipped), key=lambda m: m.margin) if needed > 0 else slipped
    return Milestone("force", worst.passed, worst.margin, needed, ratio * min(
        friction, actuator.blocked_force), "N",
        f"{actuator.name}: F_N {normal:.3g} N, μ·F_N {friction:.3g} N"
        f"{' (QST-3f: ×0.5)' if ratio != 1 else ''}, blocked force "
        f"{actuator.blocked_force:.3g} N, asked {needed:.3g} N")


def threshold_voltage(actuator: CatalogueActuator, normal_force: float) -> float:
    """V_th ≈ V_max·μ·F_N/F_blocked [V] (§2.2.3.2): below it the actuator cannot overcome
    the friction force."""
    return actuator.max_voltage * FRICTION_COEFFICIENT * normal_force / actuator.blocked_force


def threshold(spec: Spec, actuator: CatalogueActuator, normal_force: float | None = None
              ) -> Milestone:
    """The threshold-voltage milestone at the preload (or ``normal_force``)."""
    normal = preload(spec) if normal_force is None else normal_force
    supply = min(spec.voltage[1], actuator.max_voltage)
    return _upper("threshold", threshold_voltage(actuator, normal), supply, "V",
                  f"{actuator.name}: V_th at F_N {normal:.3g} N against {supply:.4g} V")


def supply_frequency(signal: str, capacitance: float, current_limit: float, amplitude: float,
                     dead_fraction: float = 1.0) -> float:
    """Highest frequency [Hz] the supply follows at full voltage (Eq.1.4, Eq.1.11 footnote),
    for ``signal`` with ``dead_fraction`` patterns of dead time (reused from electrical)."""
    probe = 1.0e3
    shape = make_signal(signal, frequency=probe, amplitude=amplitude,
                        dead_time=dead_fraction / probe)
    # A step into the dead time needs the dead time to last C·ΔV/I_lim: at the highest
    # frequency f the dead time is dead_fraction/f, so f <= dead_fraction·I_lim/(C·ΔV).
    slew = capacitance * amplitude / current_limit
    try:
        smooth = max_frequency_at_full_voltage(shape, capacitance, current_limit)
    except ConfigError:
        smooth = math.inf
    limits = [smooth]
    if dead_fraction > 0 and shape.jumps():
        limits.append(dead_fraction / slew)
    return min(limits)


def needed_frequency(spec: Spec, actuator: CatalogueActuator) -> float:
    """The frequency [Hz] the spec imposes, or the least that reaches its speed with steps of
    the free stroke."""
    if spec.frequency is not None:
        return spec.frequency.low
    return max(spec.speed.low, spec.backward_speed.low) / actuator.free_stroke


def supply(spec: Spec, actuator: CatalogueActuator) -> Milestone:
    """The supply milestone: the frequency needed against the amplifier's limit."""
    amplitude = min(spec.voltage[1], actuator.max_voltage)
    limit = supply_frequency(spec.signal_family, actuator.capacitance, spec.current_limit,
                             amplitude)
    return _upper("supply", needed_frequency(spec, actuator), limit, "Hz",
                  f"{actuator.name}: C {actuator.capacitance * 1e6:.3g} µF, I_lim "
                  f"{spec.current_limit:.3g} A, {amplitude:.4g} V, {spec.signal_family} with one "
                  f"pattern of dead time")


def budget(spec: Spec, actuator: CatalogueActuator) -> Milestone:
    """The volume (VOLUME_PER_CERAMIC × the ceramic's) or the mass (actuator + payload)."""
    if spec.volume is not None:
        volume = VOLUME_PER_CERAMIC * actuator.ceramic_volume
        return _upper("budget", volume, spec.volume, "m^3",
                      f"{actuator.name}: {VOLUME_PER_CERAMIC:g} × ceramic {actuator.ceramic_text}")
    if spec.mass is not None:
        mass = actuator.mass + spec.payload_mass
        return _upper("budget", mass, spec.mass, "kg",
                      f"{actuator.name}: actuator {actuator.mass * 1e3:.3g} g + payload")
    return Milestone("budget", True, math.inf, 0.0, math.inf, "", "no budget given")


@dataclass(frozen=True)
class Pin:
    """A pin sized for the contact milestone: radius, length, pressures, materials."""

    radius: float
    length: float
    max_pressure: float
    mean_pressure: float
    contact_width: float
    pin_material: str
    pad_material: str


def pin_size(normal_force: float, pressure: float = CONTACT_PRESSURE,
             length: float = PIN_LENGTH) -> Pin:
    """Cylinder pin radius for a max Hertz pressure ``pressure`` at ``normal_force`` on a
    ``length`` line contact: p0 = √(F·E*/(π·R·L)) ⇒ R = F·E*/(π·L·p0²) (contact.hertz)."""
    pin, pad = material(PIN_MATERIAL), material(PAD_MATERIAL)
    unit = cylinder_on_flat(1.0, length, normal_force, pin, pad)  # E* from the hertz module
    radius = normal_force * unit.effective_modulus / (math.pi * length * pressure ** 2)
    sized = cylinder_on_flat(radius, length, normal_force, pin, pad)
    return Pin(radius, length, sized.max_pressure, sized.mean_pressure, sized.contact_width,
               pin.name, pad.name)


def contact(normal_force: float) -> Milestone:
    """The contact-pressure milestone of a pin sized for ``normal_force``."""
    pin = pin_size(normal_force)
    margin = 1.0 - abs(pin.max_pressure / CONTACT_PRESSURE - 1.0)
    return Milestone("contact", margin >= 0.9, margin, pin.max_pressure, CONTACT_PRESSURE, "Pa",
                     f"pin R{pin.radius * 1e3:.3g} × {pin.length * 1e3:.3g} mm of "
                     f"{pin.pin_material} "
                     f"(always sliding, §4.2) on a {pin.pad_material} pad; width "
                     f"{pin.contact_width * 1e6:.3g} µm; machine and assemble dry")


def stroke(spec: Spec, normal_force: float | None = None) -> Milestone:
    """The track the pin sweeps over the pad, stroke + contact width of the pin sized for the
    preload (:func:`stickslip.tribology.wear.pad_sliding_distance`), against the guidance
    length ``[budget] guidance``; without one the milestone sizes the guidance (passes)."""
    if spec.stroke is None:
        return Milestone("stroke", True, math.inf, 0.0, math.inf, "m", "no stroke target")
    normal = preload(spec) if normal_force is None else normal_force
    width = pin_size(normal).contact_width
    track = spec.stroke + width
    detail = (f"stroke {spec.stroke * 1e3:.4g} mm + contact width {width * 1e6:.3g} µm: a "
              f"guidance and pad of at least {track * 1e3:.4g} mm")
    if spec.guidance is None:
        return Milestone("stroke", True, math.inf, track, math.inf, "m",
                         detail + " (no [budget] guidance given)")
    return _upper("stroke", track, spec.guidance, "m",
                  detail + f" against the guidance {spec.guidance * 1e3:.4g} mm")


def cycle_path(spec: Spec) -> float:
    """Travel [m] of one lifetime cycle: back and forth over the stroke, or the thesis'
    operating cycle of 2 mm (§3.3 note 11) when the spec gives no stroke."""
    from ..tribology.wear import OPERATING_CYCLE_PATH

    return OPERATING_CYCLE_PATH if spec.stroke is None else 2.0 * spec.stroke


@dataclass(frozen=True)
class Wear:
    """Archard wear of the pin over a lifetime: sliding, volume, depth of the flat."""

    cycles: float
    sliding_distance: float  # [m] of the pin (always sliding)
    specific_wear_rate: float  # [m^3/(N m)]
    volume: float  # [m^3]
    depth: float  # [m] of the flat worn on the cylinder pin (inf: worn past its axis)
    pin: Pin
    source: str


def pin_wear(normal_force: float, cycles: float, path: float, slip_ratio: float = 1.0) -> Wear:
    """Pin wear after ``cycles`` of ``path`` [m]: the pin slides ``slip_ratio`` × the travel
    (1 for ideal stick-slip, :func:`stickslip.tribology.wear.sliding_per_operating_cycle`),
    V = k·F_N·s (Archard, k of the §4.2 pair), the depth of that flat on the pin sized by
    :func:`pin_size`."""
    from ..contact.materials import wear_rate
    from ..tribology.wear import archard_wear_volume, circular_segment_area, worn_depth

    pin = pin_size(normal_force)
    rate = wear_rate(PIN_MATERIAL, PAD_MATERIAL)
    sliding = cycles * path * slip_ratio
    volume = archard_wear_volume(normal_force, sliding, rate.specific_wear_rate)
    full = pin.length * circular_segment_area(pin.radius, pin.radius)
    depth = math.inf if volume > full else worn_depth(volume, pin.radius, pin.length)
    return Wear(cycles, sliding, rate.specific_wear_rate, volume, depth, pin,
                rate.assumption or rate.source)


def lifetime(spec: Spec, normal_force: float | None = None,
             allowable_depth: float = ALLOWABLE_WEAR_DEPTH) -> Milestone:
    """The pin's wear depth over the lifetime target against ``allowable_depth`` (§3.1.1.2)."""
    if spec.lifetime is None:
        return Milestone("lifetime", True, math.inf, 0.0, math.inf, "m", "no lifetime target")
    normal = preload(spec) if normal_force is None else normal_force
    wear = pin_wear(normal, spec.lifetime, cycle_path(spec))
    return _upper("lifetime", wear.depth, allowable_depth, "m",
                  f"{spec.lifetime:.3g} cycles of {cycle_path(spec) * 1e3:.4g} mm: pin sliding "
                  f"{wear.sliding_distance / 1e3:.4g} km at F_N {normal:.3g} N, k "
                  f"{wear.specific_wear_rate:.2g} m³/(N·m) ({PIN_MATERIAL} on {PAD_MATERIAL}, "
                  f"assumption of data/materials.toml), V {wear.volume * 1e9:.3g} mm³, flat "
                  f"{wear.depth * 1e6:.3g} µm deep on R{wear.pin.radius * 1e3:.3g} × "
                  f"{wear.pin.length * 1e3:.3g} mm (allowed {allowable_depth * 1e6:.3g} µm)")


def actuator_milestones(spec: Spec, actuator: CatalogueActuator) -> list[Milestone]:
    """The spec-level milestones of one catalogue actuator, in the order of Fig.7.1."""
    normal = preload(spec)
    resonance = actuator.resonance
    results = [amplification(actuator), speed(spec, actuator)]
    results.append(frequency(needed_frequency(spec, actuator), resonance, spec.signal_family,
                             f"{actuator.name}: "))
    results += [force(spec, actuator, normal), threshold(spec, actuator, normal),
                supply(spec, actuator), budget(spec, actuator), contact(normal),
                stroke(spec, normal), lifetime(spec, normal)]
    return results


@dataclass(frozen=True)
class Consistency:
    """The milestones of every catalogue actuator against a spec."""

    spec: Spec
    table: dict  # actuator name -> list[Milestone]

    @property
    def viable(self) -> list[str]:
        """Actuators that pass every milestone."""
        return [name for name, rows in self.table.items() if all(m.passed for m in rows)]

    @property
    def consistent(self) -> bool:
        """True when some catalogue actuator passes every milestone."""
        return bool(self.viable)

    def limiting(self) -> tuple[str, Milestone]:
        """The first milestone (Fig.7.1 order) no actuator passes, with the actuator that comes
        closest; or, when each fails a different one, the actuator with the best worst margin."""
        for key in ORDER:
            rows = [(name, next(m for m in ms if m.key == key)) for name, ms in self.table.items()]
            if not any(m.passed for _, m in rows):
                return max(rows, key=lambda row: row[1].margin)
        name, rows = max(self.table.items(), key=lambda item: min(m.margin for m in item[1]))
        return name, min(rows, key=lambda m: m.margin)

    def explain(self) -> str:
        """The milestone table per actuator as text (margin >= 0 passes)."""
        lines = [f"specification {self.spec.name}: milestones per catalogue actuator "
                 f"(margin >= 0 passes)"]
        for name, rows in self.table.items():
            lines.append(f"  {name}:")
            for m in rows:
                lines.append(f"    {'ok  ' if m.passed else 'FAIL'} {m.key:<14}{m.margin:+8.2f}  "
                             f"{m.detail}  [{m.section}]")
        return "\n".join(lines)


def consistency(spec: Spec, catalogue: dict[str, CatalogueActuator]) -> Consistency:
    """The milestones of ``spec`` for every actuator of ``catalogue``."""
    return Consistency(spec, {name: actuator_milestones(spec, a) for name, a in catalogue.items()})


def refusal(result: Consistency) -> SpecificationError:
    """The one-line error naming the milestone that rules the specification out."""
    name, milestone = result.limiting()
    return SpecificationError(
        f"specification {result.spec.name} is inconsistent: milestone '{milestone.key}' "
        f"({milestone.title}, {milestone.section}) fails for every catalogue actuator; closest "
        f"{milestone.detail} (margin {milestone.margin:+.2f}); --explain gives the full "
        f"diagnosis")


def check_consistency(spec: Spec, catalogue: dict[str, CatalogueActuator]) -> Consistency:
    """The consistency of ``spec``, raising :func:`refusal` when no actuator passes."""
    result = consistency(spec, catalogue)
    if not result.consistent:
        raise refusal(result)
    return result

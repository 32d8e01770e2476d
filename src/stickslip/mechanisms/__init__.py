"""The driven side of a contact: what the M-SPA module moves (thesis §7.3, Fig.7.2-7.8).

A mechanism with one drive contact and one degree of freedom is, seen from the contact, a
translating slider: its kinetic energy, dissipation and loads reduced to the contact's
tangential coordinate u (the mechanism's coordinate q = u·``scale``) give an equivalent mass,
damping, dry friction and constant force. :meth:`driven_slider` returns that
:class:`~stickslip.motor.Slider`, which the compiler (``compile.linear_part``) and the kernel use
unchanged; the mechanism keeps its own coordinate for reporting (rad for a rotary body, the
output side after a gear).

* :class:`SliderMechanism` — today's translating slider, on a :class:`Guidance`;
* :class:`RotaryBody` — inertia J (+ payload), contact radius r: mass J/r², bearing torque
  T -> force T/r, viscous c_θ -> c_θ/r²;
* :class:`Gear` — a reduction (or lever) of ratio N = contact displacement per output
  displacement and efficiency η between the contact's carriage and the payload: output mass
  m/N², output force F -> F/(N·η) against the motor, output force of a contact force η·N·F.

Several motors on one rigid body (the 3-DoF platform, Fig.7.8) are one compiled system of their
own: :mod:`stickslip.mechanisms.platform`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from ..errors import ConfigError, unknown_name
from ..limits import in_physical_range
from ..motor import STANDARD_GRAVITY, Load, Slider
from ..units import non_negative, positive, real
from .transmission import (DEFAULT_RESTITUTION, DEFAULT_STOP_STIFFNESS, checked_backlash,
                           checked_stops)

GUIDANCE_KINDS = ("none", "rolling", "air", "dry")
MECHANISM_KINDS = ("slider", "rotary", "gear")


@dataclass(frozen=True)
class Coordinate:
    """A mechanism's own coordinate q = ``scale``·u (u: the contact's tangential displacement).

    ``unit``/``display_unit``: SI unit and the unit plots and tables show it in (with
    ``display_factor`` = display value per SI value); ``name``: the quantity.
    """

    name: str  # "displacement", "angle", "output displacement"
    unit: str  # SI: "m" or "rad"
    scale: float  # q per u
    display_unit: str  # "mm", "mrad"
    display_factor: float  # display per SI
    # The generalised force of the coordinate per contact force (virtual work Q·δq = F·δu:
    # Q = F/scale; a gear's output receives η·N·F) and its unit.
    force_factor: float = 1.0
    force_unit: str = "N"

    @property
    def speed_name(self) -> str:
        """The dataset variable of this coordinate's speed: "mean_speed" (linear),
        "angular_speed" (rotary), "output_speed" (after a gear)."""
        if self.unit == "rad":
            return "angular_speed"
        return "mean_speed" if self.scale == 1.0 else "output_speed"

    @property
    def speed_unit(self) -> str:
        """The speed's display unit: mm/s, mrad/s, µm/s."""
        return f"{self.display_unit}/s"

    @property
    def speed_factor(self) -> float:
        """Displayed speed per contact (tangential) speed [display unit per m/s]."""
        return self.scale * self.display_factor

    def speed_label(self, what: str = "") -> str:
        """Axis label of this coordinate's speed (mm/s, mrad/s, µm/s)."""
        name = {"angular_speed": "angular speed", "output_speed": "output speed"}.get(
            self.speed_name, "speed")
        return f"{what + ' ' if what else ''}{name} [{self.speed_unit}]"

    def force_label(self) -> str:
        """Axis label of this coordinate's force (N; N·m for a rotary body)."""
        name = {"rad": "torque"}.get(self.unit, "output force" if self.scale != 1.0 else "force")
        return f"{name} [{self.force_unit}]"


LINEAR = Coordinate("displacement", "m", 1.0, "mm", 1e3)


def coordinate_attributes(motor) -> dict:
    """The mechanism's coordinate q = scale·u as Dataset attributes (plots label it); none
    for a motor without a mechanism (its coordinate is the contact's)."""
    if getattr(motor, "mechanism", None) is None:
        return {}
    c = motor.mechanism.coordinate
    return {"coordinate": c.name, "coordinate_unit": c.unit, "coordinate_scale": c.scale,
            "coordinate_display_unit": c.display_unit, "coordinate_display_factor":
            c.display_factor, "coordinate_force_factor": c.force_factor,
            "coordinate_force_unit": c.force_unit}


def with_coordinate_speed(dataset, motor, source: str = "mean_speed"):
    """``dataset`` (a speed map) with the mechanism's coordinate: its attributes, the
    ``source`` speed's display unit (mm/s), and that speed in the coordinate (``angular_speed``
    [rad/s] of a rotary body, ``output_speed`` [m/s] after a gear; display mrad/s, µm/s)."""
    coordinate = coordinate_of(motor)
    dataset.attrs.update(coordinate_attributes(motor))
    dataset[source].attrs["display_units"] = LINEAR.speed_unit
    if coordinate.speed_name != source:
        speed = dataset[source] * coordinate.scale
        speed.attrs = {"units": f"{coordinate.unit}/s", "display_units": coordinate.speed_unit,
                       "long_name": f"{coordinate.speed_label('steady').rsplit(' [', 1)[0]} "
                                    "(mechanism coordinate)"}
        dataset[coordinate.speed_name] = speed
    return dataset


def coordinate_from_attributes(attrs) -> Coordinate:
    """The coordinate :func:`coordinate_attributes` wrote (linear without them)."""
    if "coordinate_scale" not in attrs:
        return LINEAR
    return Coordinate(str(attrs["coordinate"]), str(attrs["coordinate_unit"]),
                      float(attrs["coordinate_scale"]), str(attrs["coordinate_display_unit"]),
                      float(attrs["coordinate_display_factor"]),
                      float(attrs.get("coordinate_force_factor", 1.0)),
                      str(attrs.get("coordinate_force_unit", "N")))


@dataclass(frozen=True)
class Guidance:
    """The guidance of the driven body and its own friction law (the slider's guidance
    friction generalised): ``coefficient`` of a dry (Coulomb) friction on the ``load`` the
    guidance carries [N], plus a viscous ``damping`` [N·s/m].

    ``kind`` names it: "rolling" (rolling bearing), "air" (air bearing as the tribometer's,
    Fig.3.6), "dry" (a plain slide) or "none"; the kind does not choose the numbers, the file
    does (each with its source).
    """

    kind: str = "none"
    coefficient: float = 0.0  # [-] dry friction coefficient of the guidance
    load: float = 0.0  # [N] normal load carried by the guidance
    damping: float = 0.0  # [N s/m] viscous part (an air bearing's film)

    def __post_init__(self):
        if not isinstance(self.kind, str) or self.kind not in GUIDANCE_KINDS:
            raise unknown_name("guidance kind", str(self.kind), GUIDANCE_KINDS)
        non_negative(self.coefficient, "mechanism.guidance.coefficient")
        non_negative(self.load, "mechanism.guidance.load")
        non_negative(self.damping, "mechanism.guidance.damping")
        if self.coefficient > 1.0:
            raise ConfigError(f"mechanism.guidance.coefficient: {self.coefficient:g} is above 1; "
                              "a guidance's friction coefficient is a small fraction")
        in_physical_range(self.damping, "mechanism.guidance.damping", "damping")

    @property
    def friction_force(self) -> float:
        """Dry friction force level of the guidance [N]."""
        return self.coefficient * self.load


@dataclass(frozen=True)
class SliderMechanism:
    """A translating slider (mass, load) on a :class:`Guidance`: today's ``[slider]``."""

    mass: float  # [kg]
    guidance: Guidance = field(default_factory=Guidance)
    load: Load = field(default_factory=Load)
    end_stops: tuple = ()  # EndStop values in m (mechanisms.transmission)
    kind = "slider"

    def __post_init__(self):
        if not isinstance(self.guidance, Guidance):
            raise ConfigError(f"mechanism.guidance: expected a Guidance, got "
                              f"{type(self.guidance).__name__}")
        object.__setattr__(self, "end_stops", checked_stops(self.end_stops))

    @property
    def coordinate(self) -> Coordinate:
        """The slider's own displacement [m]."""
        return LINEAR

    @property
    def stop_mass(self) -> float:
        """What meets an end stop [kg]: the slider."""
        return self.mass

    def driven_slider(self) -> Slider:
        """The slider the compiler sees (Slider validates mass and load)."""
        return Slider(self.mass, self.guidance.damping, self.guidance.friction_force, self.load)


@dataclass(frozen=True)
class RotaryBody:
    """A rotary driven body: ``inertia`` J of the rotor [kg·m²], contact ``radius`` r [m],
    ``payload_inertia`` [kg·m²] on it, bearing friction torque (Coulomb ``bearing_torque``
    [N·m], viscous ``bearing_damping`` [N·m·s/rad]) and a constant ``load_torque`` [N·m]
    (positive along the forward rotation).

    Reduced to the contact (u = r·θ, kinetic energy ½J θ̇² = ½(J/r²)u̇²): mass (J + J_p)/r²,
    guidance friction T_c/r, damping c_θ/r², load force T/r.
    """

    inertia: float
    radius: float
    payload_inertia: float = 0.0
    bearing_torque: float = 0.0
    bearing_damping: float = 0.0
    load_torque: float = 0.0
    bearing: str = "rolling"
    end_stops: tuple = ()  # EndStop values in rad, stiffness N·m/rad (mechanisms.transmission)
    kind = "rotary"

    def __post_init__(self):
        if self.inertia is None:
            raise ConfigError("mechanism.inertia: a rotary body needs its moment of inertia")
        positive(self.inertia, "mechanism.inertia")
        positive(self.radius, "mechanism.radius")
        in_physical_range(self.radius, "mechanism.radius", "contact_dimension")
        non_negative(self.payload_inertia, "mechanism.payload_inertia")
        non_negative(self.bearing_torque, "mechanism.bearing_torque")
        non_negative(self.bearing_damping, "mechanism.bearing_damping")
        if not math.isfinite(real(self.load_torque, "mechanism.load_torque")):
            raise ConfigError(f"mechanism.load_torque: must be finite, got {self.load_torque!r}")
        for key in ("inertia", "payload_inertia", "bearing_torque", "bearing_damping"):
            if not math.isfinite(getattr(self, key)):
                raise ConfigError(f"mechanism.{key}: must be finite, got {getattr(self, key)!r}")
        if not isinstance(self.bearing, str) or self.bearing not in GUIDANCE_KINDS:
            raise unknown_name("bearing kind", str(self.bearing), GUIDANCE_KINDS)
        object.__setattr__(self, "end_stops", checked_stops(self.end_stops))

    @property
    def coordinate(self) -> Coordinate:
        """The angle θ = u/r [rad] (shown in mrad); its force the torque F·r [N·m]."""
        return Coordinate("angle", "rad", 1.0 / self.radius, "mrad", 1e3, self.radius, "N·m")

    @property
    def total_inertia(self) -> float:
        """Rotor and payload, J + J_p [kg·m²]."""
        return self.inertia + self.payload_inertia

    @property
    def stop_mass(self) -> float:
        """What meets an end stop, in the angle's coordinate [kg·m²]: J + J_p."""
        return self.total_inertia

    def driven_slider(self) -> Slider:
        """The equivalent slider at the contact: (J + J_p)/r², T_c/r, c_θ/r², T/r."""
        r = self.radius
        load = Load("constant", force=self.load_torque / r) if self.load_torque else Load()
        return Slider(mass=self.total_inertia / r**2, guidance_damping=self.bearing_damping / r**2,
                      guidance_friction=self.bearing_torque / r, load=load)


@dataclass(frozen=True)
class Gear:
    """A reduction gear or lever between the contact's carriage and the payload.

    ``ratio`` N: contact displacement per output displacement (N > 1 reduces speed and
    multiplies force); ``efficiency`` η in (0, 1]; ``input_mass`` [kg]: what moves with the
    contact (the carriage/pad); ``payload_mass`` [kg] and ``output_force`` [N] (positive along
    the forward output motion) on the output side; ``vertical``: the output axis is vertical and
    moves up forwards (the payload's weight is a load); ``guidance``: of the carriage.

    Reduced to the contact: mass m_in + m_out/N² (kinetic energy), the output load F_out
    (load + weight) as F_out/N, and the gear's losses as a dry friction of level
    |F_out|/N·(1/η - 1) in the carriage's guidance (load-dependent friction): driving the load,
    the contact pushes F_out/(N·η) and the output receives η·N·F; back-driven, the losses help
    holding, so the blocked force at rest is N·μs·F_N/(2 - 1/η)
    (:meth:`blocked_force_at_rest`; a gear of η <= 1/2 is self-locking).

    ``output_guidance``: the payload's own guidance (its friction and damping reach the
    contact divided by N and N²). ``backlash`` [m at the output] > 0: a dead band between the
    carriage and the payload (:mod:`stickslip.mechanisms.transmission`): the slider is then the
    carriage alone (``input_mass`` > 0) and the payload a body of its own, driven through two
    faces of ``backlash_stiffness`` [N/m at the output] damped to ``backlash_restitution``;
    0 is the rigid gear. ``end_stops``: of the output, in m (N/m).
    """

    ratio: float
    efficiency: float = 1.0
    input_mass: float = 0.0
    payload_mass: float = 0.0
    output_force: float = 0.0
    vertical: bool = False
    guidance: Guidance = field(default_factory=Guidance)
    output_guidance: Guidance = field(default_factory=Guidance)
    backlash: float = 0.0  # [m] at the output
    backlash_stiffness: float = DEFAULT_STOP_STIFFNESS  # [N/m] at the output, each face
    backlash_restitution: float = DEFAULT_RESTITUTION
    end_stops: tuple = ()  # EndStop values of the output, in m
    kind = "gear"

    def __post_init__(self):
        if not real(self.ratio, "mechanism.ratio") > 0 or not math.isfinite(self.ratio):
            raise ConfigError(f"mechanism.ratio: a gear ratio must be finite and > 0, got "
                              f"{self.ratio:g}")
        if not 0.0 < real(self.efficiency, "mechanism.efficiency") <= 1.0:
            raise ConfigError(f"mechanism.efficiency: must be in (0, 1], got {self.efficiency:g}")
        non_negative(self.input_mass, "mechanism.input_mass")
        non_negative(self.payload_mass, "mechanism.payload_mass")
        if not math.isfinite(real(self.output_force, "mechanism.output_force")):
            raise ConfigError(f"mechanism.output_force: must be finite, got "
                              f"{self.output_force!r}")
        if not isinstance(self.vertical, bool):
            raise ConfigError(f"mechanism.vertical: expected true or false, got "
                              f"{self.vertical!r:.40}")
        for key in ("guidance", "output_guidance"):
            if not isinstance(getattr(self, key), Guidance):
                raise ConfigError(f"mechanism.{key}: expected a Guidance, got "
                                  f"{type(getattr(self, key)).__name__}")
        if self.input_mass + self.payload_mass / self.ratio**2 <= 0:
            raise ConfigError("mechanism: a gear needs an input_mass or a payload_mass")
        checked_backlash(self.backlash)
        positive(self.backlash_stiffness, "mechanism.backlash_stiffness")
        if not 0.0 < real(self.backlash_restitution, "mechanism.backlash_restitution") <= 1.0:
            raise ConfigError(f"mechanism.backlash_restitution: must be in (0, 1], got "
                              f"{self.backlash_restitution:g}")
        if self.backlash > 0 and not (self.input_mass > 0 and self.payload_mass > 0):
            raise ConfigError("mechanism.backlash: a gear with backlash needs an input_mass "
                              "(the carriage) and a payload_mass (the body across the gap)")
        object.__setattr__(self, "end_stops", checked_stops(self.end_stops))

    @property
    def coordinate(self) -> Coordinate:
        """The output displacement u/N [m] (shown in µm); its force η·N·F [N]."""
        return Coordinate("output displacement", "m", 1.0 / self.ratio, "µm", 1e6,
                          self.efficiency * self.ratio, "N")

    def output_load(self) -> float:
        """Constant force on the output along its forward motion [N] (load + weight)."""
        weight = self.payload_mass * STANDARD_GRAVITY if self.vertical else 0.0
        return self.output_force - weight

    def loss_friction(self) -> float:
        """Dry friction level at the contact standing for the gear's losses [N]."""
        return abs(self.output_load()) / self.ratio * (1.0 / self.efficiency - 1.0)

    @property
    def stop_mass(self) -> float:
        """What meets an output end stop, in the output's coordinate [kg]: the payload alone
        across a backlash, else m_in·N² + m_out."""
        if self.backlash > 0:
            return self.payload_mass
        return self.input_mass * self.ratio**2 + self.payload_mass

    def output_force_of(self, contact_force: float) -> float:
        """Output force of a contact force driving the gear, η·N·F [N]."""
        return self.efficiency * self.ratio * contact_force

    def blocked_force_at_rest(self, static_friction: float) -> float:
        """Output force the contact holds at rest [N] with static friction μs·F_N [N]: the
        output load through the ratio is held by the static friction plus the gear's losses,
        F/N = μs·F_N + F/N·(1/η - 1), so F = N·μs·F_N/(2 - 1/η) (inf: self-locking)."""
        margin = 2.0 - 1.0 / self.efficiency
        return math.inf if margin <= 0 else self.ratio * static_friction / margin

    def driven_slider(self) -> Slider:
        """The equivalent slider at the contact: m_in + m_out/N², F_out/N, the losses and the
        output guidance as dry friction (/N) and damping (/N²). With backlash: the carriage
        alone (the payload is a body of its own, :mod:`stickslip.mechanisms.transmission`)."""
        N = self.ratio
        if self.backlash > 0:
            return Slider(mass=self.input_mass, guidance_damping=self.guidance.damping,
                          guidance_friction=self.guidance.friction_force)
        force = self.output_load() / N
        load = Load("constant", force=force) if force else Load()
        return Slider(mass=self.input_mass + self.payload_mass / N**2,
                      guidance_damping=self.guidance.damping + self.output_guidance.damping / N**2,
                      guidance_friction=(self.guidance.friction_force + self.loss_friction()
                                         + self.output_guidance.friction_force / N),
                      load=load)


def offset_actuation_stiffness(axial: float, bending: float, offset: float) -> float:
    """Actuation stiffness of a hinge [N/m] when the force acts ``offset`` [m] off its axis
    (§3.1.1.2, Fig.3.5): the traction-compression stiffness ``axial`` [N/m] in series with the
    bending compliance offset²/K_αM of the moment (``bending`` = K_αM [N·m/rad], Eq.3.3). With
    Eq.3.3's K_αM of the tribometer hinge (0.98 N·m/rad), Fig.3.5's FEM drop from 1.3e7 to
    3.7e6 N/m is an offset of 0.44 mm; 0 gives ``axial`` (the co-located M-SPA)."""
    from ..design.mechanics import series_stiffness

    positive(axial, "axial stiffness")
    positive(bending, "bending stiffness")
    offset = abs(real(offset, "offset"))
    if offset == 0:
        return axial
    return bending / offset**2 if math.isinf(axial) else series_stiffness(axial,
                                                                        bending / offset**2)


# Fig.3.5's two FEM numbers: the hinge's actuation stiffness without (Eq.3.5) and with the
# moment of the friction force off the thrust axis; Eq.3.3's K_αM of the tribometer hinge.
HINGE_AXIAL_STIFFNESS = 1.3e7  # [N/m] Eq.3.5, Fig.3.5
HINGE_OFFSET_STIFFNESS = 3.7e6  # [N/m] Fig.3.5 (FEM, 1 N tangential force at the contact)


def tribometer_offset(bending: float, axial: float = HINGE_AXIAL_STIFFNESS,
                      corrected: float = HINGE_OFFSET_STIFFNESS) -> float:
    """The offset [m] at which the bending compliance d²/K_αM in series with ``axial`` gives
    Fig.3.5's ``corrected`` stiffness: d = sqrt(K_αM·(1/K_corrected - 1/K_axial)) (the fit of
    the one-parameter series model to the two FEM numbers; 0.44 mm with Eq.3.3's K_αM)."""
    positive(bending, "bending stiffness")
    return math.sqrt(bending * (1.0 / corrected - 1.0 / axial))


def actuation_structure(motor):
    """The structure the run uses: the motor's own, with a thrust-axis offset of given
    ``bending_stiffness`` its ground spring (the hinge) in series with the moment's bending
    compliance, K_eff = 1/(1/K + d²/K_αM) (:func:`offset_actuation_stiffness`, Fig.3.5)."""
    offset = motor.contact.thrust_offset
    structure = motor.structure
    if offset is None or offset.bending_stiffness is None:
        return structure
    from ..structure.lumped import LumpedStructure

    if not isinstance(structure, LumpedStructure) or structure.casing_mass <= 0:
        raise ConfigError("contact.thrust_offset.bending_stiffness: the offset's bending "
                          "compliance is in series with the hinge, a lumped structure's ground "
                          "spring with a casing mass; this structure has none")
    stiffness = offset_actuation_stiffness(structure.ground_stiffness, offset.bending_stiffness,
                                           offset.offset)
    return dataclasses.replace(structure, ground_stiffness=stiffness)


def rotary_part(motor):
    """The linear part of a motor whose mechanism is a :class:`RotaryBody`, with the body in
    its own coordinates [θ, ω] instead of the equivalent slider's [u, u̇]: J ω̇ = -r·F - c_θ·ω
    - T_bearing + T_load, the drive contact's relative velocity r·ω - v_driver, the bearing a
    Coulomb contact of torque level T_c on ω. The same motion as the slider of mass J/r²
    (θ = u/r); an independent check of the reduction (tests, validation)."""
    from ..compile import linear_part

    body = motor.mechanism
    if not isinstance(body, RotaryBody):
        raise ConfigError(f"{motor.name}: rotary_part needs a rotary mechanism")
    part = linear_part(motor)
    x = part.state_names.index("moving_displacement")
    v = x + 1
    J, r = body.total_inertia, body.radius
    part.A[x, :] = 0.0
    part.A[v, :] = 0.0
    part.A[x, v] = 1.0
    part.A[v, v] = -body.bearing_damping / J
    part.b_constant[v] = body.load_torque / J
    part.B_contact[v, 0] = -r / J  # the friction force F acts as -F at radius r
    part.C_relative[0, v], part.C_relative_position[0, x] = r, r
    if body.bearing_torque > 0:  # the guidance contact is the bearing's torque on ω
        part.B_contact[v, 1] = -1.0 / J
        part.C_relative[1, v] = part.C_relative_position[1, x] = 1.0
        part.normal_force[1] = body.bearing_torque
    part.state_names = tuple("angle" if n == "moving_displacement" else
                             "angular_velocity" if n == "moving_velocity" else n
                             for n in part.state_names)
    return part


def coordinate_of(motor) -> Coordinate:
    """The coordinate a motor's results are reported in (linear without a mechanism)."""
    mechanism = getattr(motor, "mechanism", None)
    return LINEAR if mechanism is None else mechanism.coordinate


def mechanism_speeds(motor, mean_speed: float, step_size: float) -> dict:
    """Reporting keys of the mechanism's coordinate from the contact's tangential speed and
    step: ``angular_speed`` [rad/s], ``tangential_speed`` [m/s] and ``angular_step`` [rad] of a
    rotary body; ``output_speed`` [m/s] and ``output_step`` [m] after a gear; none for a slider.
    """
    mechanism = getattr(motor, "mechanism", None)
    if mechanism is None or mechanism.kind == "slider":
        return {}
    scale = mechanism.coordinate.scale
    if mechanism.kind == "rotary":
        return {"angular_speed": mean_speed * scale, "tangential_speed": mean_speed,
                "angular_step": step_size * scale}
    return {"output_speed": mean_speed * scale, "output_step": step_size * scale}


def load_curve_keys(motor, no_load_speed: float, blocked_force: float) -> dict:
    """A load curve's headline numbers in the mechanism's coordinate: ``no_load_angular_speed``
    [rad/s] and ``blocked_torque`` [N·m] (F·r) of a rotary body; ``output_no_load_speed``
    [m/s] and ``output_blocked_force`` [N] (η·N·F) after a gear; none for a slider."""
    mechanism = getattr(motor, "mechanism", None)
    if mechanism is None or mechanism.kind == "slider":
        return {}
    if mechanism.kind == "rotary":
        return {"no_load_angular_speed": no_load_speed / mechanism.radius,
                "blocked_torque": blocked_force * mechanism.radius}
    return {"output_no_load_speed": no_load_speed / mechanism.ratio,
            "output_blocked_force": mechanism.output_force_of(blocked_force)}


def datasheet_rows(motor, metrics: dict, curves: dict | None = None) -> list[tuple]:
    """Datasheet rows in the mechanism's coordinate (quantity, value, unit, how): angular speed
    [mrad/s] and step [µrad] of a rotary body; output speed [µm/s], step [nm] and blocked force
    at rest [N] after a gear; with the load ``curves`` (direction -> LoadCurve) their no-load
    speed and blocked torque [N·m] or output force [N] too; none for a slider."""
    keys = mechanism_speeds(motor, metrics["mean_speed"], metrics["step_size"])
    how = "nominal drive, in the mechanism's coordinate"
    rows = []
    if "angular_speed" in keys:
        rows = [("angular speed", keys["angular_speed"] * 1e3, "mrad/s", how),
                ("angular step", keys["angular_step"] * 1e6, "µrad", how)]
    elif "output_speed" in keys:
        static = motor.contact.friction.parameters.get("static_coefficient", 0.0)
        rows = [("output speed", keys["output_speed"] * 1e6, "µm/s", how),
                ("output step", keys["output_step"] * 1e9, "nm", how),
                ("output blocked force at rest", motor.mechanism.blocked_force_at_rest(
                    static * motor.contact.normal_force), "N", "static friction through the gear")]
    if rows and curves:
        c = motor.mechanism.coordinate
        for direction, curve in sorted(curves.items(), reverse=True):
            sign = "+" if direction > 0 else "−"
            where = f"load curve, direction {direction:+d}, in the mechanism's coordinate"
            rows += [(f"{c.speed_label('no-load').rsplit(' [', 1)[0]} {sign}",
                      curve.no_load_speed * c.speed_factor, c.speed_unit, where),
                     (f"blocked {c.force_label().rsplit(' [', 1)[0]} {sign}",
                      curve.blocked_force * c.force_factor, c.force_unit, where)]
    return rows


__all__ = ["with_coordinate_speed", "coordinate_attributes", "coordinate_from_attributes", "HINGE_AXIAL_STIFFNESS", "HINGE_OFFSET_STIFFNESS", "actuation_structure",
           "tribometer_offset", "datasheet_rows", "load_curve_keys", "offset_actuation_stiffness", "rotary_part", "Coordinate", "Gear", "Guidance", "LINEAR", "MECHANISM_KINDS", "RotaryBody",
           "SliderMechanism", "coordinate_of", "mechanism_speeds"]

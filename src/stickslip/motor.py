"""A motor: a plain, validated description in SI units (no units, files or presets here).

    Motor(actuator, amplifier, structure, contact, slider, drive)

``structure`` is anything with ``state_space(actuator_stiffness, actuator_damping)`` returning a
:class:`~stickslip.structure.statespace.StateSpace` (lumped chain or modal model). ``drive`` is a
:class:`~stickslip.signals.Signal`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from .contact.materials import Material
from .errors import ConfigError, unknown_name
from .friction import FrictionLaw
from .piezo import Actuator, Amplifier
from .limits import PHYSICAL_RANGES, in_physical_range
from .units import non_negative, positive, real

STANDARD_GRAVITY = 9.80665  # [m/s²]
LOAD_KINDS = ("none", "constant", "gravity", "spring", "external")


@dataclass(frozen=True)
class ContactSeparation:
    """A normal degree of freedom for the contact: impact mode (§5.5.2.2, Fig.4.5, Fig.5.23).

    The pressed body (``normal_mass``, the moving mass by default) is held against the driver by
    a preload spring (``preload_stiffness``, acting between the two bodies like a clamp, giving
    the preload at rest) and touches it through a unilateral normal contact (``normal_stiffness``,
    ``normal_damping``: F_N = max(0, k_n·δ + c_n·dδ/dt) on the penetration δ). The driver's normal
    motion follows its tangential motion, y = ``coupling``·x (a thrust-axis offset or a bending
    mode); its reaction on the structure is neglected. When F_N reaches zero the bodies separate
    and friction vanishes.
    """

    normal_stiffness: float  # [N/m], e.g. the Hertz normal stiffness of the pin
    preload_stiffness: float  # [N/m]
    coupling: float  # [-] normal displacement of the driver per tangential displacement
    normal_damping: float = 0.0  # [N s/m]
    normal_mass: float | None = None  # [kg], None: the slider's mass
    enabled: bool = True  # False: parameters kept, normal force held constant

    def __post_init__(self):
        positive(self.normal_stiffness, "contact.separation.normal_stiffness")
        non_negative(self.preload_stiffness, "contact.separation.preload_stiffness")
        non_negative(self.normal_damping, "contact.separation.normal_damping")
        in_physical_range(self.normal_stiffness, "contact.separation.normal_stiffness",
                          "stiffness")
        if self.preload_stiffness > 0:
            in_physical_range(self.preload_stiffness, "contact.separation.preload_stiffness",
                              "stiffness")
        in_physical_range(self.normal_damping, "contact.separation.normal_damping", "damping")
        if not abs(real(self.coupling, "contact.separation.coupling")) <= 1e3:
            raise ConfigError(f"contact.separation.coupling: must be finite and within ±1e3, "
                              f"got {self.coupling!r}")
        if self.normal_mass is not None:
            positive(self.normal_mass, "contact.separation.normal_mass")
            in_physical_range(self.normal_mass, "contact.separation.normal_mass", "mass")


@dataclass(frozen=True)
class ContactGeometry:
    """The first bodies of the friction contact: a pin (body 1) on a flat pad (body 2).

    ``shape`` is ``"cylinder"`` (line contact along ``length``, the SPA-tribometer's R30 x 10 mm
    pin, §3.2.1.2) or ``"sphere"`` (point contact, no length; Appendix A); ``pin`` and ``pad``
    are their elastic materials. ``stickslip contact hertz`` presses them by the preload.
    """

    shape: str
    radius: float  # [m], of the pin's curved surface
    pin: Material
    pad: Material
    length: float | None = None  # [m], the cylinder's length along its axis (the contact line)

    def __post_init__(self):
        from .contact.hertz import GEOMETRIES

        if not isinstance(self.shape, str) or self.shape not in GEOMETRIES:
            raise unknown_name("contact.geometry.shape", str(self.shape), GEOMETRIES)
        positive(self.radius, "contact.geometry.radius")
        in_physical_range(self.radius, "contact.geometry.radius", "contact_dimension")
        if self.shape == "cylinder":
            if self.length is None:
                raise ConfigError("contact.geometry.length: required for a cylinder pin")
            positive(self.length, "contact.geometry.length")
            in_physical_range(self.length, "contact.geometry.length", "contact_dimension")
        elif self.length is not None:
            raise ConfigError("contact.geometry.length: a sphere pin has no length")
        for key in ("pin", "pad"):
            body = getattr(self, key)
            if not isinstance(body, Material):
                raise ConfigError(f"contact.geometry.{key}: expected a Material, got "
                                  f"{type(body).__name__}")
            in_physical_range(body.youngs_modulus, f"contact.geometry.{key} Young's modulus",
                              "modulus")

    def hertz(self, normal_force: float):
        """The Hertz contact under ``normal_force`` [N] (:func:`stickslip.contact.hertz_contact`)."""
        from .contact.hertz import hertz_contact

        return hertz_contact(self.shape, self.radius, normal_force, self.pin, self.pad,
                             self.length)


@dataclass(frozen=True)
class ThrustOffset:
    """The friction force line at ``offset`` [m] from the actuator's thrust axis (§3.1.1.4,
    Fig.3.1-b, Fig.3.5): the moment F·offset of the friction force F is taken by the contact's
    normal reaction at ``arm`` [m] (the lever from the hinge to the contact along the actuation
    axis), F_N = F_N0 + κ·F with κ = offset/arm. The sign of F makes the two directions differ
    ("chalk on a board"); offset 0 is the co-located M-SPA (§7.3)."""

    offset: float  # [m], signed: > 0 presses the pin when the friction force is positive
    arm: float  # [m]
    # [N·m/rad] K_αM of the hinge (Eq.3.3): set, the moment's bending compliance offset²/K_αM
    # is in series with the structure's ground spring in the run (mechanisms.
    # actuation_structure, Fig.3.5); None: the ground stiffness as given.
    bending_stiffness: float | None = None

    def __post_init__(self):
        positive(self.arm, "contact.thrust_offset.arm")
        if self.bending_stiffness is not None:
            positive(self.bending_stiffness, "contact.thrust_offset.bending_stiffness")
            if not math.isfinite(self.bending_stiffness):
                raise ConfigError("contact.thrust_offset.bending_stiffness: must be finite, got "
                                  f"{self.bending_stiffness!r}")
        in_physical_range(self.arm, "contact.thrust_offset.arm", "contact_dimension")
        offset = real(self.offset, "contact.thrust_offset.offset")
        if not abs(offset) < self.arm:
            raise ConfigError(f"contact.thrust_offset.offset: |{offset:g}| m must be below the "
                              f"arm {self.arm:g} m (κ = offset/arm < 1)")

    @property
    def coupling(self) -> float:
        """κ = offset/arm: the normal force's change per unit friction force [-]."""
        return self.offset / self.arm


@dataclass(frozen=True)
class Contact:
    """The driving friction contact between oscillating and moving mass.

    ``reverse_normal_force`` (default: ``normal_force``) is the preload while the moving mass
    slides backwards on the driver (relative velocity v_slider - v_driver < 0): a
    direction-dependent normal force, one of the asymmetry sources of §2.2.3.3 (e.g. the moment
    of a friction force off the thrust axis, §3.1.1.4).
    """

    normal_force: float  # [N], the preload
    friction: FrictionLaw
    separation: ContactSeparation | None = None
    reverse_normal_force: float | None = None  # [N], preload sliding in the negative sense
    geometry: ContactGeometry | None = None  # pin and pad, for the Hertz contact
    thrust_offset: ThrustOffset | None = None  # friction force off the thrust axis (Fig.3.5)

    def __post_init__(self):
        positive(self.normal_force, "contact.normal_force")
        in_physical_range(self.normal_force, "contact.normal_force", "force")
        if not isinstance(self.friction, FrictionLaw):
            raise ConfigError(f"contact.friction: expected a FrictionLaw, got "
                              f"{type(self.friction).__name__}")
        if self.separation is not None and not isinstance(self.separation, ContactSeparation):
            raise ConfigError(f"contact.separation: expected a ContactSeparation or None, got "
                              f"{type(self.separation).__name__}")
        if self.reverse_normal_force is not None:
            positive(self.reverse_normal_force, "contact.reverse_normal_force")
            if not math.isfinite(self.reverse_normal_force):
                raise ConfigError("contact.reverse_normal_force: must be finite, got "
                                  f"{self.reverse_normal_force!r}")
        if self.geometry is not None and not isinstance(self.geometry, ContactGeometry):
            raise ConfigError(f"contact.geometry: expected a ContactGeometry or None, got "
                              f"{type(self.geometry).__name__}")
        if self.thrust_offset is not None and not isinstance(self.thrust_offset, ThrustOffset):
            raise ConfigError(f"contact.thrust_offset: expected a ThrustOffset or None, got "
                              f"{type(self.thrust_offset).__name__}")

    @property
    def reverse_normal_change(self) -> float:
        """Relative change a of the normal force sliding in the negative sense, F_N·(1 + a)."""
        if self.reverse_normal_force is None:
            return 0.0
        return self.reverse_normal_force / self.normal_force - 1.0

    @property
    def thrust_coupling(self) -> float:
        """κ of the thrust-axis offset (0 without one)."""
        return 0.0 if self.thrust_offset is None else self.thrust_offset.coupling

    @property
    def active_separation(self) -> ContactSeparation | None:
        """The normal degree of freedom when enabled, else None (constant normal force)."""
        return self.separation if self.separation is not None and self.separation.enabled else None


@dataclass(frozen=True)
class Load:
    """External load on the moving mass along the actuation axis.

    * ``constant``: a force ``force`` [N] (negative opposes the forward direction);
    * ``gravity``: the weight at a mounting ``angle`` [rad] from horizontal (π/2: moving up);
    * ``spring``: a spring ``stiffness`` [N/m] whose free end sits at ``position`` [m]
      (the hanging-mode test of Fig.6.12 with ``position`` ahead of the slider);
    * ``external``: a time-varying force ``history`` on the slider [N] — a function of time, a
      Signal (its values in newtons), a ``(time, force)`` table or its CSV file (see
      :func:`stickslip.friction.standalone.external_force`).
    """

    kind: str = "none"
    force: float = 0.0
    angle: float = 0.0
    stiffness: float = 0.0
    position: float = 0.0
    history: object = field(default=None, compare=False)

    def __post_init__(self):
        if not isinstance(self.kind, str) or self.kind not in LOAD_KINDS:
            raise unknown_name("load kind", str(self.kind), LOAD_KINDS)
        for key in ("force", "angle", "stiffness", "position"):
            value = real(getattr(self, key), f"slider.load.{key}")
            if not math.isfinite(value):
                raise ConfigError(f"slider.load.{key}: must be finite, got {value!r}")
        if abs(self.force) > PHYSICAL_RANGES["force"][1]:
            raise ConfigError(f"slider.load.force: {self.force:g} N is beyond "
                              f"{PHYSICAL_RANGES['force'][1]:g} N")
        if self.kind == "spring":
            positive(self.stiffness, "slider.load.stiffness")
        if (self.kind == "external") != (self.history is not None):
            raise ConfigError("slider.load: kind 'external' takes a force history (a function, "
                              "Signal, table or CSV file), and only it does")
        if self.history is not None:
            from .friction.standalone import external_force
            object.__setattr__(self, "history", external_force(self.history))

    def external_force(self, time) -> np.ndarray:
        """The time-varying external force at ``time`` [N] (0 without one)."""
        time = np.asarray(time, dtype=float)
        return np.zeros_like(time) if self.history is None else self.history(time)


@dataclass(frozen=True)
class Slider:
    """The moving mass, its guidance and its load."""

    mass: float  # [kg]
    guidance_damping: float = 0.0  # [N s/m], viscous guidance friction
    guidance_friction: float = 0.0  # [N], dry (Coulomb) guidance friction force level
    load: Load = field(default_factory=Load)

    def __post_init__(self):
        positive(self.mass, "slider.mass")
        non_negative(self.guidance_damping, "slider.guidance_damping")
        non_negative(self.guidance_friction, "slider.guidance_friction")
        in_physical_range(self.mass, "slider.mass", "mass")
        in_physical_range(self.guidance_damping, "slider.guidance_damping", "damping")
        if self.guidance_friction > 0:
            in_physical_range(self.guidance_friction, "slider.guidance_friction", "force")
        if not isinstance(self.load, Load):
            raise ConfigError(f"slider.load: expected a Load, got {type(self.load).__name__}")

    def constant_force(self) -> float:
        """Constant external force on the slider [N] (constant load or weight)."""
        if self.load.kind == "constant":
            return self.load.force
        if self.load.kind == "gravity":
            return -self.mass * STANDARD_GRAVITY * math.sin(self.load.angle)
        return 0.0


@dataclass(frozen=True)
class Motor:
    """A complete motor: actuator, structure, contact, slider, drive signal and amplifier (SI);
    ``mechanism`` (optional, :mod:`stickslip.mechanisms`) is what the slider stands for."""

    name: str
    actuator: Actuator
    structure: object
    contact: Contact
    slider: Slider
    drive: object
    amplifier: Amplifier = field(default_factory=Amplifier)
    provenance: dict = field(default_factory=dict, compare=False, repr=False)
    # The driven mechanism (stickslip.mechanisms) whose equivalent slider is ``slider``: it
    # names the coordinate results are reported in; None: the slider itself.
    mechanism: object = None

    def __post_init__(self):
        for key, kind in (("actuator", Actuator), ("contact", Contact), ("slider", Slider),
                          ("amplifier", Amplifier)):
            if not isinstance(getattr(self, key), kind):
                raise ConfigError(f"motor.{key}: expected a {kind.__name__}, got "
                                  f"{type(getattr(self, key)).__name__}")
        if not hasattr(self.structure, "state_space"):
            raise ConfigError(f"motor.structure: expected a lumped or modal structure, got "
                              f"{type(self.structure).__name__}")
        from .signals import Signal

        if not isinstance(self.drive, Signal):
            raise ConfigError(f"motor.drive: expected a Signal, got {type(self.drive).__name__}")
        if self.mechanism is not None and not hasattr(self.mechanism, "driven_slider"):
            raise ConfigError(f"motor.mechanism: expected a mechanism, got "
                              f"{type(self.mechanism).__name__}")
        if not isinstance(self.name, str):
            raise ConfigError(f"motor.name: expected a string, got {self.name!r:.60}")
        # Drive signals span [0, ΔV] (a tabulated one its samples' range): within the actuator's.
        low, high = self.drive.voltage_range()
        slack = 1e-9 * self.actuator.max_voltage
        if high > self.actuator.max_voltage + slack or low < self.actuator.min_voltage - slack:
            what = (f"amplitude {self.drive.amplitude:g} V" if low == 0.0
                    else f"voltages {low:g}..{high:g} V")
            raise ConfigError(
                f"drive {what} exceeds the actuator's voltage range "
                f"{self.actuator.min_voltage:g}..{self.actuator.max_voltage:g} V"
            )

    def with_drive(self, drive) -> "Motor":
        """A copy driven by ``drive`` (a :class:`~stickslip.signals.Signal`)."""
        return dataclasses.replace(self, drive=drive)

    def replace(self, **changes) -> "Motor":
        """A copy with top-level fields replaced (``actuator=``, ``slider=``, ...)."""
        return dataclasses.replace(self, **changes)

    def linear_model(self, library: str = "control"):
        """The motor linearised with the contact a spring (the model of ``stickslip frf``) as a
        python-control or scipy.signal state-space model, see
        :func:`stickslip.experiments.frf.linear_model`."""
        from .experiments.frf import linear_model

        return linear_model(self, library)

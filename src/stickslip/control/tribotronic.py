"""The tribotronic loop (§8.5, Fig.8.7): drive signals switched on monitored speed to keep the
3rd-body layer healthy, over a million operating cycles.

§8.5 assumes that the impacts of a sharp signal fragment the coating and the glass fibres and so
install a protective 3rd-body layer fast, that in very long tests the layer periodically
fragments (Q_w rises for a while, the speed drops, Fig.4.23) and reforms while material is left,
and that a smooth signal (narrower modal landscape, chapter 6) damages it less. A controller
would form the layer with a sharp signal, keep it with a smooth one, and switch back to the sharp
one when the speed drops. Nothing of this is measured in the thesis; this module makes the
assumption quantitative so that its consequences can be compared.

**Layer state** per operating cycle c (a 2 mm back-and-forth, ``tribology.wear``):

* coverage θ ∈ [0, 1] of the contact by the layer: dθ/dc = k_form(signal)·(1 − θ);
* damage D of the layer: dD/dc = r_damage(signal)·θ; at D = 1 the layer fragments:
  θ → (1 − f)·θ, D → 0, and the fragments (f·θ of a full layer's volume) leave the contact;
* friction: μ = μ_preset·(m_fresh + (m_layer − m_fresh)·θ) (m: factors on the preset's
  coefficients; LT1's running-in rise 15 -> 20 mm/s, Fig.4.16, is the layer raising μ on the
  tribometer, whose speed grows with μ at 800 Hz);
* wear: Archard with k = k_pair·((1 − θ) + w_layer·θ) (the layer carries the load) on the pin's
  2 mm per cycle, plus the fragments.

Within a block of cycles with one signal these are solved in closed form (θ exponential, D its
integral, the fragmentation cycle found by bisection), so 10⁶ cycles cost milliseconds.

**Speed surrogate**: the steady speed of each signal against the friction factor, simulated by
the full model at ``SURROGATE_NODES`` factors and interpolated (monotone cubic); its error
against full simulation at other states is measured by :func:`surrogate_error`.

**Lifetime**: the cycles until the wear flow (Archard + fragments) has used the 3rd-body material
the contact has, the ~5 µm coating on the pad's track (§3.2.1.1, §4.1.3: "available material
incrementally decreases until Ti-6Al-4V substrate is reached"); the
run goes on (unrecorded) beyond the studied cycles until then.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError, unknown_name
from ..motor import Motor
from ..units import positive

SURROGATE_NODES = np.linspace(0.5, 1.5, 9)  # friction factors simulated for the surrogate
SURROGATE_PERIODS = 30  # patterns per surrogate point (steady on the presets)
LT1_RUNNING_IN = 3e4  # [cycles] §4.1.3.2: running-in over the first 3e4 cycles
LT1_FRAGMENTATION = 2.9e5  # [cycles] lifetime.LT1_DROP: the drop just before 3e5 cycles
FRAGMENT_BISECTIONS = 60
MAX_LIFETIME_CYCLES = 1e8  # the run goes on to find the lifetime up to this many cycles


@dataclass(frozen=True)
class LayerModel:
    """Parameters of the 3rd-body layer (each an assumption, see the module and
    ``sources``)."""

    formation_rate: dict = field(default_factory=lambda: {
        "sharp": 3.0 / LT1_RUNNING_IN, "smooth": 0.75 / LT1_RUNNING_IN})
    damage_rate: dict = field(default_factory=lambda: {
        "sharp": 1.0 / LT1_FRAGMENTATION, "smooth": 0.3 / LT1_FRAGMENTATION})
    fragmentation_share: float = 0.6
    fresh_friction: float = 0.75
    layer_friction: float = 1.0
    layer_wear_ratio: float = 0.2
    layer_thickness: float = 5e-6  # [m]
    sources: dict = field(default_factory=lambda: {
        "formation_rate": "assumption: sharp 3 time constants in LT1's 3e4 running-in cycles "
                          "(§4.1.3.2); smooth 4 times slower, no impacts (§8.5)",
        "damage_rate": "assumption: sharp fragments once in LT1's 2.9e5 cycles (Fig.4.16); "
                       "smooth 0.3 of it (§8.5: a smooth signal damages the layer less)",
        "fragmentation_share": "assumption: LT1's drop takes the speed from 15 to about 10 mm/s",
        "fresh_friction": "assumption: LT1 starts at 15 mm/s, the tribometer's speed at 0.75 of "
                          "the preset's μ (the preset gives 19.4 mm/s, Fig.3.8's 20 mm/s)",
        "layer_friction": "assumption: the formed layer is the preset's contact (Fig.3.8)",
        "layer_wear_ratio": "assumption: the protective layer carries the load, the 1st bodies "
                            "wear 5 times less (§4.1.3.2)",
        "layer_thickness": "assumption: a few µm of compacted 3rd body (Fig.4.18-4.20 "
                           "observations, not measured)",
    })

    def __post_init__(self):
        for name in ("formation_rate", "damage_rate"):
            rates = getattr(self, name)
            if set(rates) != {"sharp", "smooth"}:
                raise ConfigError(f"{name}: needs a 'sharp' and a 'smooth' rate")
            for role, rate in rates.items():
                positive(rate, f"{name}.{role}")
        if not 0 < self.fragmentation_share < 1:
            raise ConfigError(f"fragmentation_share: must be in (0, 1), got "
                              f"{self.fragmentation_share!r}")
        positive(self.fresh_friction, "fresh_friction")
        positive(self.layer_friction, "layer_friction")
        positive(self.layer_wear_ratio, "layer_wear_ratio")
        positive(self.layer_thickness, "layer_thickness")

    def friction_factor(self, coverage):
        """Factor on the preset's friction coefficients at layer ``coverage``."""
        return self.fresh_friction + (self.layer_friction - self.fresh_friction) * coverage


def with_friction_factor(motor: Motor, factor: float) -> Motor:
    """``motor`` with its static and dynamic friction coefficients scaled by ``factor``."""
    from ..identify.paths import get_value, with_values

    paths = ("contact.friction.static_coefficient", "contact.friction.dynamic_coefficient")
    return with_values(motor, {path: get_value(motor, path) * factor for path in paths})


@dataclass(frozen=True)
class SpeedSurrogate:
    """Steady speed [m/s] of one signal against the friction factor (monotone cubic through
    full simulations at ``factors``)."""

    signal: str
    factors: np.ndarray
    speeds: np.ndarray

    def __post_init__(self):
        from scipy.interpolate import PchipInterpolator

        object.__setattr__(self, "_curve", PchipInterpolator(self.factors, self.speeds))

    def __call__(self, factor):
        return self._curve(np.clip(factor, self.factors[0], self.factors[-1]))


def steady_speed(motor: Motor, signal: str, factor: float,
                 periods: int = SURROGATE_PERIODS) -> float:
    """The full model's mean speed [m/s] with ``signal`` and the friction scaled by ``factor``
    (the last half of ``periods`` patterns)."""
    from ..signals import changed_signal
    from ..simulate import simulate

    driven = with_friction_factor(motor.with_drive(changed_signal(motor.drive, signal)), factor)
    dataset = simulate(driven, periods).dataset
    time, moving = dataset["time"].values, dataset["moving_displacement"].values
    half = time >= time[-1] / 2
    return float((moving[-1] - moving[half][0]) / (time[-1] - time[half][0]))


def speed_surrogate(motor: Motor, signal: str, factors=SURROGATE_NODES) -> SpeedSurrogate:
    """Build the speed surrogate of ``signal`` on ``motor`` by full simulation."""
    factors = np.asarray(factors, dtype=float)
    speeds = np.array([steady_speed(motor, signal, factor) for factor in factors])
    return SpeedSurrogate(signal, factors, speeds)


def surrogate_error(motor: Motor, surrogate: SpeedSurrogate, factors) -> np.ndarray:
    """Relative error of ``surrogate`` against full simulation at ``factors``."""
    factors = np.asarray(factors, dtype=float)
    full = np.array([steady_speed(motor, surrogate.signal, f) for f in factors])
    return (surrogate(factors) - full) / np.abs(full)


@dataclass
class LayerState:
    """Coverage θ, damage D, and the run's totals: wear volume [m³], fragmentations."""

    coverage: float = 0.0
    damage: float = 0.0
    wear_volume: float = 0.0
    fragmentations: int = 0


def _coverage_integral(coverage: float, rate: float, cycles: float) -> float:
    """∫₀ⁿ (1 − θ(c)) dc for θ(c) = 1 − (1 − θ₀)·exp(−k c)."""
    return (1.0 - coverage) * -math.expm1(-rate * cycles) / rate


def advance(state: LayerState, model: LayerModel, role: str, cycles: float,
            wear_per_cycle: float, layer_volume: float) -> LayerState:
    """The layer after ``cycles`` operating cycles with a ``role`` ("sharp"/"smooth") signal.

    ``wear_per_cycle``: Archard's k_pair·F_N·s of one cycle without a layer [m³];
    ``layer_volume``: a full layer's volume [m³] (fragments leave the contact as wear).
    """
    form, damage_rate = model.formation_rate[role], model.damage_rate[role]
    theta, damage, wear = state.coverage, state.damage, state.wear_volume
    fragmentations = state.fragmentations
    left = cycles
    while left > 0:
        def damage_after(n):
            return damage + damage_rate * (n - _coverage_integral(theta, form, n))

        n = left
        if damage_after(left) >= 1.0:  # the layer fragments within this piece: find when
            low, high = 0.0, left
            for _ in range(FRAGMENT_BISECTIONS):
                middle = 0.5 * (low + high)
                low, high = (middle, high) if damage_after(middle) < 1.0 else (low, middle)
            n = high
        uncovered = _coverage_integral(theta, form, n)
        wear += wear_per_cycle * (uncovered + model.layer_wear_ratio * (n - uncovered))
        theta = 1.0 - (1.0 - theta) * math.exp(-form * n)
        damage = damage_after(n)
        if damage >= 1.0 - 1e-12:
            wear += model.fragmentation_share * theta * layer_volume
            theta *= 1.0 - model.fragmentation_share
            damage = 0.0
            fragmentations += 1
        left -= n
    return LayerState(theta, damage, wear, fragmentations)


class TribotronicController:
    """Form the layer with the sharp signal, keep it with the smooth one, switch back to the
    sharp one when the speed falls ``drop_fraction`` below the best speed since the switch.

    The layer is taken as formed when the speed rose less than ``plateau_tolerance`` (relative)
    over the last ``plateau_blocks`` blocks.
    """

    def __init__(self, drop_fraction: float = 0.05, plateau_tolerance: float = 0.002,
                 plateau_blocks: int = 5):
        if not 0 < drop_fraction < 1:
            raise ConfigError(f"drop_fraction: must be in (0, 1), got {drop_fraction!r}")
        positive(plateau_tolerance, "plateau_tolerance")
        if isinstance(plateau_blocks, bool) or not isinstance(plateau_blocks, int) \
                or plateau_blocks < 1:
            raise ConfigError(f"plateau_blocks: must be an integer >= 1, got {plateau_blocks!r}")
        self.drop_fraction, self.plateau_tolerance = drop_fraction, plateau_tolerance
        self.plateau_blocks = plateau_blocks
        self.role, self.speeds, self.best = "sharp", [], 0.0

    def decide(self, speed: float) -> str:
        """The signal role for the next block after a block at ``speed`` [m/s]."""
        self.speeds.append(speed)
        if self.role == "sharp":
            recent = self.speeds[-(self.plateau_blocks + 1):]
            if len(recent) > self.plateau_blocks and \
                    recent[-1] - recent[0] < self.plateau_tolerance * abs(recent[-1]):
                self.role, self.best, self.speeds = "smooth", 0.0, []
        else:
            self.best = max(self.best, speed)
            if speed < (1.0 - self.drop_fraction) * self.best:
                self.role, self.speeds = "sharp", []
        return self.role


STRATEGIES = ("sharp", "smooth", "loop")


@dataclass
class LifetimeStudy:
    """Per-block history of one strategy and its totals."""

    strategy: str
    cycles: np.ndarray
    speed: np.ndarray
    role: np.ndarray
    coverage: np.ndarray
    wear_volume: np.ndarray
    fragmentations: int
    lifetime: float
    summary: dict


COATING_THICKNESS = 5e-6  # [m] §3.2.1.1: the anodised coating of the Ti-6Al-4V pad, ~5 µm


def track_area(motor: Motor) -> float:
    """Area of the pad's rubbed track [m²]: (stroke of a cycle + contact width) × contact
    length (``tribology.wear``: the pad sees the cycle's stroke, half its 2 mm path)."""
    from ..contact.hertz import cylinder_on_flat
    from ..tribology.wear import OPERATING_CYCLE_PATH

    geometry = _geometry(motor)
    width = cylinder_on_flat(geometry.radius, geometry.length, motor.contact.normal_force,
                             geometry.pin, geometry.pad).contact_width
    return (OPERATING_CYCLE_PATH / 2 + width) * geometry.length


def material_budget(motor: Motor) -> float:
    """The 3rd-body material available [m³]: the coating on the pad's track. §4.1.3: the layer
    forms from the coating and the composite, is ejected as it fragments, "available material
    incrementally decreases until Ti-6Al-4V substrate is reached"."""
    return COATING_THICKNESS * track_area(motor)


def _geometry(motor: Motor):
    geometry = motor.contact.geometry
    if geometry is None or geometry.shape != "cylinder":
        raise ConfigError(f"{motor.name}: the tribotronic study needs the pin-on-pad contact "
                          "geometry of a cylinder pin ([contact.geometry], as SPA-tribometer)")
    return geometry


def lifetime_study(motor: Motor, strategy: str, surrogates: dict, model: LayerModel | None = None,
                   cycles: float = 1e6, block: float = 1e3, controller=None) -> LifetimeStudy:
    """Run ``strategy`` ("sharp", "smooth" open loop, or "loop") over ``cycles`` operating
    cycles in blocks of ``block``; ``surrogates``: {"sharp": SpeedSurrogate, "smooth": ...}."""
    from ..contact.materials import wear_rate
    from ..tribology.wear import OPERATING_CYCLE_PATH

    if strategy not in STRATEGIES:
        raise unknown_name("strategy", str(strategy), STRATEGIES)
    positive(cycles, "cycles")
    positive(block, "block")
    if cycles / block > 1e6:
        raise ConfigError(f"cycles/block: {cycles / block:.3g} blocks, at most 1e6")
    model = LayerModel() if model is None else model
    geometry = _geometry(motor)
    rate = wear_rate(geometry.pin.id, geometry.pad.id).specific_wear_rate
    wear_per_cycle = rate * motor.contact.normal_force * OPERATING_CYCLE_PATH
    layer_volume = model.layer_thickness * track_area(motor)
    controller = TribotronicController() if controller is None and strategy == "loop" \
        else controller
    role = "smooth" if strategy == "smooth" else "sharp"
    count = int(math.ceil(cycles / block))
    done = np.minimum(np.arange(1, count + 1) * block, cycles)
    speed, coverage, wear = (np.empty(count) for _ in range(3))
    roles = np.empty(count, dtype=object)
    budget = material_budget(motor)
    state, previous, lifetime, index, fragmentations = LayerState(), 0.0, math.inf, 0, 0
    # The history covers ``cycles``; the run goes on (unrecorded) until the material is used,
    # so the lifetime counts the fragmentations still to come.
    while index < count or (math.isinf(lifetime) and previous < MAX_LIFETIME_CYCLES):
        end = done[index] if index < count else previous + block
        before = state.wear_volume
        state = advance(state, model, role, end - previous, wear_per_cycle, layer_volume)
        if math.isinf(lifetime) and state.wear_volume >= budget:
            lifetime = float(np.interp(budget, (before, state.wear_volume), (previous, end)))
        previous = end
        block_speed = float(surrogates[role](model.friction_factor(state.coverage)))
        if index < count:
            speed[index], roles[index] = block_speed, role
            coverage[index], wear[index] = state.coverage, state.wear_volume
            fragmentations = state.fragmentations
        if controller is not None:
            role = controller.decide(block_speed)
        index += 1
    settled = done > LT1_RUNNING_IN
    stable = speed[settled] if settled.any() else speed
    summary = {
        "strategy": strategy,
        "cycles": float(cycles),
        "mean_speed": float(np.mean(stable)),
        "speed_variation": float(np.std(stable) / np.mean(stable)),
        "wear_volume": float(wear[-1]),
        "fragmentations": fragmentations,
        "lifetime": lifetime,
        "sharp_share": float(np.mean(roles == "sharp")),
        "material_budget": budget,
    }
    return LifetimeStudy(strategy, done, speed, roles.astype(str), coverage, wear,
                         fragmentations, lifetime, summary)


def compare_strategies(motor: Motor, sharp: str = "x2", smooth: str = "qst3",
                       cycles: float = 1e6, block: float = 1e3,
                       model: LayerModel | None = None) -> dict:
    """Open-loop sharp, open-loop smooth and the loop on ``motor``: {strategy: LifetimeStudy},
    with the surrogates under key ``"surrogates"``."""
    surrogates = {"sharp": speed_surrogate(motor, sharp), "smooth": speed_surrogate(motor, smooth)}
    studies = {strategy: lifetime_study(motor, strategy, surrogates, model, cycles, block)
               for strategy in STRATEGIES}
    return {"surrogates": surrogates, **studies}

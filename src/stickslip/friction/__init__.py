"""Friction laws chosen by name, with one interface.

``FrictionLaw.create("lugre", sigma0=8e7, ...)`` validates and packs a law for the compiled
kernel. The laws:

* ``coulomb``: static/dynamic coefficients with stick-slip switching (Eq.1.12) and a Karnopp-type
  stick band, plus an optional viscous term σ2; with a ``stribeck_velocity`` > 0 the sliding
  force decays from the break-away force μs·F_N to μd·F_N as LuGre's g(v) (Eq.5.2, same
  ``stribeck_exponent``), the Stribeck friction of Simscape's and Modelica's friction blocks;
* ``dahl``: Dahl (1968), dF/dx = σ0 (1 - F/Fc·sgn v);
* ``lugre``: LuGre (Canudas de Wit et al. 1995, thesis Eq.5.2) with a Stribeck curve g(v);
* ``elastoplastic``: Dupont et al. (2000), LuGre without presliding drift below a breakaway
  deflection.

Coefficients are friction coefficients (forces scale with the normal force at run time), so a
varying normal force needs no new parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError, unknown_name
from ..units import real
from . import laws

# name -> (law id, {parameter: default}); None marks a required parameter.
_LAWS = {
    "coulomb": (laws.COULOMB, {"static_coefficient": None, "dynamic_coefficient": None,
                               "viscous_coefficient": 0.0, "stick_band": 1e-6,
                               "stribeck_velocity": 0.0, "stribeck_exponent": 2.0}),
    "dahl": (laws.DAHL, {"sigma0": None, "dynamic_coefficient": None}),
    "lugre": (laws.LUGRE, {"sigma0": None, "sigma1": None, "sigma2": 0.0,
                           "static_coefficient": None, "dynamic_coefficient": None,
                           "stribeck_velocity": None, "stribeck_exponent": 2.0}),
    "elastoplastic": (laws.ELASTOPLASTIC, {"sigma0": None, "sigma1": None, "sigma2": 0.0,
                                           "static_coefficient": None,
                                           "dynamic_coefficient": None,
                                           "stribeck_velocity": None, "stribeck_exponent": 2.0,
                                           "breakaway_ratio": 0.7}),
}
# Largest accepted value of each parameter. assumption: beyond these no contact of an inertia
# motor is meant (σ0 above the Hertz stiffness of hardened steel pins, ~1e9 N/m, by 1e4; a
# damping that sets free oscillations above GHz), and the step they force cannot be run.
UPPER_BOUNDS = {
    "static_coefficient": 100.0, "dynamic_coefficient": 100.0, "viscous_coefficient": 1e7,
    "stick_band": 1.0, "sigma0": 1e13, "sigma1": 1e7, "sigma2": 1e7, "stribeck_velocity": 100.0,
    "stribeck_exponent": 100.0, "breakaway_ratio": 1.0,
}
# Units of each parameter, for parsing config files at the boundary.
PARAMETER_UNITS = {
    "static_coefficient": "", "dynamic_coefficient": "", "viscous_coefficient": "N*s/m",
    "stick_band": "m/s", "sigma0": "N/m", "sigma1": "N*s/m", "sigma2": "N*s/m",
    "stribeck_velocity": "m/s", "stribeck_exponent": "", "breakaway_ratio": "",
}


def law_names() -> list[str]:
    """Names of the friction laws, sorted."""
    return sorted(_LAWS)


@dataclass(frozen=True)
class FrictionLaw:
    """A friction law by name with its coefficients (build it with :meth:`create`)."""

    name: str
    parameters: dict = field(default_factory=dict)

    @classmethod
    def create(cls, name: str, **parameters) -> "FrictionLaw":
        """The law ``name`` with its defaults overridden by ``parameters`` (validated)."""
        if not isinstance(name, str) or name not in _LAWS:
            raise unknown_name("friction law", str(name), _LAWS)
        _, defaults = _LAWS[name]
        unknown = set(parameters) - set(defaults)
        if unknown:
            raise ConfigError(
                f"friction law {name!r}: unknown parameter {sorted(unknown)[0]!r}; "
                f"known: {', '.join(defaults)}"
            )
        values = {}
        for key, default in defaults.items():
            value = parameters.get(key, default)
            if value is None:
                raise ConfigError(f"friction law {name!r}: parameter {key!r} is required")
            values[key] = real(value, f"friction law {name!r}: {key}")
        law = cls(name, values)
        law._validate()
        return law

    def _validate(self) -> None:
        p = self.parameters
        for key, value in p.items():
            if not np.isfinite(value) or value < 0:
                raise ConfigError(f"friction law {self.name!r}: {key} must be >= 0, got {value:g}")
            if value > UPPER_BOUNDS[key]:
                raise ConfigError(f"friction law {self.name!r}: {key} = {value:g} is beyond "
                                  f"{UPPER_BOUNDS[key]:g} {PARAMETER_UNITS[key]}".rstrip())
        positive_keys = ["sigma0", "dynamic_coefficient", "stribeck_exponent"]
        if self.name != "coulomb":  # Coulomb: v_s = 0 is the plain static/dynamic switch
            positive_keys.append("stribeck_velocity")
        for key in positive_keys:
            if key in p and p[key] <= 0:
                raise ConfigError(f"friction law {self.name!r}: {key} must be > 0, got {p[key]:g}")
        if "static_coefficient" in p and p["static_coefficient"] < p["dynamic_coefficient"]:
            raise ConfigError(
                f"friction law {self.name!r}: static_coefficient ({p['static_coefficient']:g}) "
                f"is below dynamic_coefficient ({p['dynamic_coefficient']:g})"
            )
        if self.name == "coulomb" and p["stribeck_velocity"] > 0 and p["stribeck_exponent"] < 1:
            # Below 1 the Stribeck slope is unbounded at rest: the slip has no unique solution.
            raise ConfigError(f"friction law 'coulomb': stribeck_exponent must be >= 1 with a "
                              f"stribeck_velocity, got {p['stribeck_exponent']:g}")
        if "breakaway_ratio" in p and not 0 < p["breakaway_ratio"] < 1:
            raise ConfigError(f"friction law {self.name!r}: breakaway_ratio must be in (0, 1)")

    @property
    def law_id(self) -> int:
        """Integer id of the law in the kernel."""
        return _LAWS[self.name][0]

    def packed(self) -> np.ndarray:
        """Parameter vector in the slot order of :mod:`stickslip.friction.laws`."""
        p = self.parameters
        vector = np.zeros(laws.N_PARAMETERS)
        if self.name == "coulomb":
            values = [p["static_coefficient"], p["dynamic_coefficient"],
                      p["viscous_coefficient"], p["stick_band"], p["stribeck_velocity"],
                      p["stribeck_exponent"]]
        elif self.name == "dahl":
            values = [p["sigma0"], p["dynamic_coefficient"]]
        else:
            values = [p["sigma0"], p["sigma1"], p["sigma2"], p["static_coefficient"],
                      p["dynamic_coefficient"], p["stribeck_velocity"], p["stribeck_exponent"]]
            if self.name == "elastoplastic":
                values.append(p["breakaway_ratio"])
        vector[: len(values)] = values
        return vector

    @property
    def static_coefficient(self) -> float:
        """Static friction coefficient μs (the dynamic one when the law has none)."""
        return self.parameters.get("static_coefficient", self.parameters["dynamic_coefficient"])

    @property
    def dynamic_coefficient(self) -> float:
        """Dynamic (Coulomb) friction coefficient μd."""
        return self.parameters["dynamic_coefficient"]

    @property
    def presliding_stiffness(self) -> float:
        """Tangential stiffness at rest [N/m] (σ0), infinite for Coulomb."""
        return self.parameters.get("sigma0", np.inf)

    @property
    def has_stribeck(self) -> bool:
        """True when the sliding force follows a Stribeck curve g(v)."""
        return self.parameters.get("stribeck_velocity", 0.0) > 0

    def sliding_level(self, velocity, normal_force: float) -> np.ndarray:
        """g(v) [N]: the sliding force level at relative velocity ``velocity`` (Eq.5.2)."""
        v = np.asarray(velocity, dtype=float)
        p = self.parameters
        coulomb = p["dynamic_coefficient"] * normal_force
        if not self.has_stribeck:
            return np.full_like(v, coulomb)
        static = p["static_coefficient"] * normal_force
        return coulomb + (static - coulomb) * np.exp(
            -np.abs(v / p["stribeck_velocity"]) ** p["stribeck_exponent"])

    def stribeck_slope(self, normal_force: float) -> float:
        """Largest |dg/dv| of the Stribeck curve [N s/m] (0 without one): the negative damping
        of the Stribeck decay, max over r of (Fs - Fc)·δ·r^(δ-1)·exp(-r^δ)/v_s, at
        r^δ = (δ - 1)/δ (δ = 1: at r -> 0; δ < 1: unbounded)."""
        p = self.parameters
        if not self.has_stribeck or p["static_coefficient"] == p["dynamic_coefficient"]:
            return 0.0
        delta = p["stribeck_exponent"]
        if delta < 1.0:
            return math.inf
        u = (delta - 1.0) / delta
        peak = delta * u ** u * math.exp(-u) if delta > 1.0 else 1.0
        excess = (p["static_coefficient"] - p["dynamic_coefficient"]) * normal_force
        return excess * peak / p["stribeck_velocity"]

    @property
    def viscous(self) -> float:
        """σ2 [N s/m], the viscous term of every law that has one."""
        p = self.parameters
        return p.get("sigma2", p.get("viscous_coefficient", 0.0))

    def steady_state_force(self, velocity, normal_force: float) -> np.ndarray:
        """F(v) in steady sliding: g(v)·sgn(v) + σ2·v (Eq.5.2 with dz/dt = 0)."""
        v = np.asarray(velocity, dtype=float)
        return self.sliding_level(v, normal_force) * np.sign(v) + self.viscous * v

    def force_bound(self, velocity, normal_force: float) -> np.ndarray:
        """Largest |F| [N] the law can give at relative velocity ``velocity``.

        Coulomb: μs·F_N + σ2|v|. A bristle law keeps |z| ≤ Fs/σ0 from rest, so
        |F| ≤ Fs + σ1·|ż| + σ2|v| with |ż| ≤ |v|·(1 + Fs/g(v)) (Dahl: |F| ≤ Fc)."""
        v = np.abs(np.asarray(velocity, dtype=float))
        p = self.parameters
        static = self.static_coefficient * normal_force
        if self.name == "dahl":
            return np.full_like(v, p["dynamic_coefficient"] * normal_force)
        if self.name == "coulomb":
            return static + self.viscous * v
        z_rate = v * (1.0 + static / self.sliding_level(v, normal_force))
        return static + p["sigma1"] * z_rate + self.viscous * v

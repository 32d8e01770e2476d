"""Several motors on one rigid body: the 3-DoF M-SPA platform (thesis §7.3.3, Fig.7.8).

N motor modules, each with its own actuator, structure, contact and drive, press on one rigid
body of generalised coordinates q = (z, θx, θy) (heave and two small tilts). Motor i touches the
body at (x_i, y_i) and drives along ``sense_i``·z; its contact's tangential displacement is
u_i = G_i·q with the kinematic map G_i = sense_i·(1, y_i, -x_i) (small angles). The body obeys
M q̈ = Gᵀ f + Q_weight, M = diag(m, I_x, I_y), f the contact forces on the body: the virtual
work of the contact forces, Σ f_i·δu_i, is Qᵀδq with Q = Gᵀ f.

The whole platform is one compiled linear part, the N structures and the body side by side
with N friction contacts and N piezo inputs, run by the same kernel as one motor
(:func:`stickslip.kernel.integrator.integrate`). Each motor's drive is chosen per period
(forward, backward or idle at 0 V): :func:`plan` turns a target pose into per-motor step counts
and directions from the motors' calibrated steps. The amplifier of the platform is taken ideal.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..compile import (MIN_STEPS_PER_PATTERN, LinearPart, automatic_step, checked_periods,
                       discretise, linear_part, time_grid)
from ..errors import ConfigError, SimulationError
from ..friction.laws import REVERSE_NORMAL, THRUST_COUPLING
from ..kernel.integrator import CONTACT_DIVERGED, NON_FINITE, integrate
from ..limits import STEPS, guard
from ..motor import STANDARD_GRAVITY, Motor, Slider
from ..units import expect, positive, real

# Contact points closer than this are one contact [m].
SHARED_CONTACT = 1e-6
# The kinematic map is singular when its smallest singular value falls below this fraction of
# its largest (points on a line, or fewer than three motors for three coordinates).
SINGULAR = 1e-9
COORDINATES = ("z", "theta_x", "theta_y")


@dataclass(frozen=True)
class Mount:
    """One motor module on the body: its ``motor`` (actuator, structure, contact, drive; its own
    slider is not used), the contact point (``x``, ``y``) [m] in the body frame and ``sense``
    (+1: a forward step lifts the body)."""

    motor: Motor
    x: float
    y: float
    sense: int = 1

    def __post_init__(self):
        expect(self.motor, Motor, "platform motor")
        for key in ("x", "y"):
            if not math.isfinite(real(getattr(self, key), f"platform mount {key}")):
                raise ConfigError(f"platform mount {key}: must be finite")
        if self.sense not in (1, -1):
            raise ConfigError(f"platform mount sense: +1 or -1, got {self.sense!r}")
        if self.motor.contact.active_separation is not None:
            raise ConfigError(f"platform motor {self.motor.name}: contact separation is not "
                              "supported on a platform")


@dataclass(frozen=True)
class Platform:
    """A rigid body of ``mass`` [kg] and tilt inertias ``inertia_x``, ``inertia_y`` [kg·m²]
    driven by ``mounts``; ``gravity``: the z axis is vertical (the weight loads it)."""

    name: str
    mass: float
    inertia_x: float
    inertia_y: float
    mounts: tuple
    gravity: bool = True

    def __post_init__(self):
        positive(self.mass, "platform.mass")
        positive(self.inertia_x, "platform.inertia_x")
        positive(self.inertia_y, "platform.inertia_y")
        mounts = tuple(self.mounts)
        object.__setattr__(self, "mounts", mounts)
        if len(mounts) < 1:
            raise ConfigError("platform: give at least one motor")
        for mount in mounts:
            expect(mount, Mount, "platform mount")
        for i, a in enumerate(mounts):
            for b in mounts[:i]:
                if math.hypot(a.x - b.x, a.y - b.y) < SHARED_CONTACT:
                    raise ConfigError(
                        f"platform: motors {b.motor.name} and {a.motor.name} share one contact "
                        f"at ({a.x:g}, {a.y:g}) m; each motor needs its own contact point")
        singular = np.linalg.svd(self.kinematic_map(), compute_uv=False)
        if len(mounts) < 3 or singular[-1] < SINGULAR * singular[0]:
            raise ConfigError(
                f"platform: the kinematic map of the {len(mounts)} contact points is singular "
                "(z, θx, θy not all controllable: fewer than three motors, or contact points on "
                "one line)")
        periods = {mount.motor.drive.period for mount in mounts}
        if max(periods) - min(periods) > 1e-12 * max(periods):
            raise ConfigError("platform: every motor's drive must have the same period")

    def kinematic_map(self) -> np.ndarray:
        """G (motors x 3): contact displacements u = G·(z, θx, θy) (small angles)."""
        return np.array([[m.sense, m.sense * m.y, -m.sense * m.x] for m in self.mounts],
                        dtype=float)

    @property
    def mass_matrix(self) -> np.ndarray:
        """M = diag(m, I_x, I_y)."""
        return np.diag([self.mass, self.inertia_x, self.inertia_y])

    def generalized_forces(self, contact_forces) -> np.ndarray:
        """Q = Gᵀ·f of contact forces f on the body (last axis: motors)."""
        return np.asarray(contact_forces) @ self.kinematic_map()

    def share(self, mount: Mount) -> Motor:
        """The mount's motor alone with its share of the body (mass/N, weight/N): the
        single-motor run the platform is compared with (and that sets the time step)."""
        n = len(self.mounts)
        load = {} if not self.gravity else {"load": dataclasses.replace(
            mount.motor.slider.load, kind="gravity", angle=math.pi / 2 * mount.sense)}
        return mount.motor.replace(slider=Slider(self.mass / n, **load), mechanism=None)


@dataclass
class CompiledPlatform:
    """The platform ready for the kernel (``part``: the linear part with one piezo column per
    motor; ``body``: index of z in the state)."""

    platform: Platform
    part: LinearPart
    body: int
    grid: object
    voltage: np.ndarray  # (steps + 1, motors)
    piezo_force: np.ndarray
    matrices: tuple
    schedule: np.ndarray  # (periods, motors) of -1, 0, +1


def platform_part(platform: Platform) -> tuple[LinearPart, int]:
    """One linear part: the N structures, then the body's q and q̇; one contact per motor."""
    from . import actuation_structure  # each module's hinge with its thrust offset (Fig.3.5)

    spaces = [actuation_structure(m.motor).state_space(m.motor.actuator.stiffness,
                                                       m.motor.actuator.damping)
              for m in platform.mounts]
    orders = [s.order for s in spaces]
    body = sum(orders)
    n = body + 6
    nm = len(spaces)
    A = np.zeros((n, n))
    B_piezo = np.zeros((n, nm))
    B_contact = np.zeros((n, nm))
    Cv = np.zeros((nm, n))
    Cx = np.zeros((nm, n))
    C_out = np.zeros((3 * nm, n))
    G = platform.kinematic_map()
    inverse_mass = np.linalg.inv(platform.mass_matrix)
    A[body:body + 3, body + 3:] = np.eye(3)
    b_constant = np.zeros(n)
    if platform.gravity:
        b_constant[body + 3] = -STANDARD_GRAVITY
    params, laws, normals, names = [], [], [], []
    start = 0
    for i, (mount, space) in enumerate(zip(platform.mounts, spaces)):
        block = slice(start, start + space.order)
        A[block, block] = space.A
        B_piezo[block, i] = space.B[:, 0]
        B_contact[block, i] = space.B[:, 1]  # +F on the driver at the contact
        B_contact[body + 3:, i] = -inverse_mass @ G[i]  # -F on the body, through Gᵀ
        Cv[i, block], Cv[i, body + 3:] = -space.C[1], G[i]
        Cx[i, block], Cx[i, body:body + 3] = -space.C[0], G[i]
        C_out[3 * i:3 * i + 3, block] = space.C
        contact = mount.motor.contact
        vector = contact.friction.packed()
        vector[REVERSE_NORMAL] = contact.reverse_normal_change
        vector[THRUST_COUPLING] = contact.thrust_coupling
        params.append(vector)
        laws.append(contact.friction.law_id)
        normals.append(contact.normal_force)
        names += [f"{mount.motor.name}[{i}].{name}" for name in space.state_names]
        start += space.order
    names += list(COORDINATES) + [f"{c}_rate" for c in COORDINATES]
    part = LinearPart(A, B_piezo, B_contact, b_constant, Cv, Cx, C_out, np.zeros(3 * nm),
                      np.zeros(3 * nm), tuple(names), np.array(laws, dtype=np.int64),
                      np.array(params), np.array(normals, dtype=float),
                      -np.ones(nm, dtype=np.int64), np.zeros(n))
    return part, body


def _schedule(platform: Platform, schedule) -> np.ndarray:
    array = np.asarray(schedule)
    if array.ndim != 2 or array.shape[1] != len(platform.mounts) or array.shape[0] < 1:
        raise ConfigError(f"platform schedule: expected (periods, {len(platform.mounts)}) "
                          f"directions, got shape {array.shape}")
    if not np.all(np.isin(array, (-1, 0, 1))):
        raise ConfigError("platform schedule: each entry is -1, 0 or +1")
    checked_periods(int(array.shape[0]))
    return array.astype(np.int64)


def compile_platform(platform: Platform, schedule, step: float | None = None
                     ) -> CompiledPlatform:
    """Arrays for the kernel: ``schedule[k, i]`` is motor i's direction in period k (0: idle)."""
    expect(platform, Platform, "platform")
    schedule = _schedule(platform, schedule)
    part, body = platform_part(platform)
    motors = [m.motor for m in platform.mounts]
    if step is None:  # the finest of the motors' own automatic steps, each with its share
        step = min(automatic_step(platform.share(m), linear_part(platform.share(m)))
                   for m in platform.mounts)
    drive = motors[0].drive
    corners = np.concatenate([np.asarray(s.breakpoints(), float) for m in motors
                              for s in (m.drive, m.drive.reversed())])
    grid = time_grid(drive, schedule.shape[0], step, corners)
    per = grid.steps_per_period
    offsets = grid.time[:per]
    voltage = np.zeros((grid.time.size, len(motors)))
    for i, motor in enumerate(motors):
        patterns = {1: motor.drive.voltage(offsets),
                    -1: motor.drive.reversed().voltage(offsets), 0: np.zeros(per)}
        voltage[:-1, i] = np.concatenate([patterns[int(d)] for d in schedule[:, i]])
        voltage[-1, i] = patterns[int(schedule[-1, i])][0]  # the next period's start
    piezo = np.column_stack([m.actuator.piezo_force(voltage[:, i], m.drive.amplitude)
                             for i, m in enumerate(motors)])
    per_h = [discretise(part, h) for h in grid.h_values]
    matrices = tuple(np.ascontiguousarray(np.stack(parts)) for parts in zip(*per_h))
    return CompiledPlatform(platform, part, body, grid, voltage, piezo, matrices, schedule)


def simulate_platform(platform: Platform, schedule, step: float | None = None) -> xr.Dataset:
    """Run the platform through ``schedule`` (see :func:`compile_platform`): a Dataset over
    time of the pose (z [m], theta_x, theta_y [rad]), each motor's contact displacement,
    driver displacement, voltage and friction force (dimension ``motor``)."""
    compiled = compile_platform(platform, schedule, step)
    part, grid = compiled.part, compiled.grid
    x, force, _, status, failed, _ = integrate(
        grid.step_set, grid.h_values, *compiled.matrices, part.C_relative,
        part.C_relative_position, compiled.piezo_force, part.initial_state, part.law_ids,
        part.law_params, part.normal_force, part.normal_source)
    if status in (NON_FINITE, CONTACT_DIVERGED):
        raise SimulationError(f"{platform.name}: the platform run failed at t = "
                              f"{grid.time[failed]:.6g} s ({'non-finite state' if status == NON_FINITE else 'contact solve did not converge'})")
    b = compiled.body
    q, rate = x[:, b:b + 3], x[:, b + 3:b + 6]
    G = platform.kinematic_map()
    nm = len(platform.mounts)
    outputs = x @ part.C_out.T
    driver = outputs[:, 0::3]
    names = [m.motor.name for m in platform.mounts]
    time = {"units": "s"}
    data = {
        "z": ("time", q[:, 0], {"units": "m", "long_name": "platform heave"}),
        "theta_x": ("time", q[:, 1], {"units": "rad", "long_name": "platform tilt about x"}),
        "theta_y": ("time", q[:, 2], {"units": "rad", "long_name": "platform tilt about y"}),
        "z_rate": ("time", rate[:, 0], {"units": "m/s", "long_name": "heave velocity"}),
        "theta_x_rate": ("time", rate[:, 1], {"units": "rad/s"}),
        "theta_y_rate": ("time", rate[:, 2], {"units": "rad/s"}),
        "contact_displacement": (("time", "motor"), q @ G.T,
                                 {"units": "m", "long_name": "body at each contact, u = G q"}),
        "driver_displacement": (("time", "motor"), driver,
                                {"units": "m", "long_name": "oscillating mass of each motor"}),
        "voltage": (("time", "motor"), compiled.voltage, {"units": "V"}),
        "friction_force": (("time", "motor"), force,
                           {"units": "N", "long_name": "friction force on each contact"}),
    }
    attrs = {"platform": platform.name, "period": motors_period(platform),
             "periods": int(compiled.schedule.shape[0]), "step": float(grid.h_values.max()),
             "motors": nm}
    return xr.Dataset(data, coords={"time": ("time", grid.time, time), "motor": names},
                      attrs=attrs)


def motors_period(platform: Platform) -> float:
    """The drive period shared by the platform's motors [s]."""
    return float(platform.mounts[0].motor.drive.period)


def kinetic_energy(platform: Platform, dataset: xr.Dataset) -> np.ndarray:
    """½ q̇ᵀ M q̇ of the body over time [J]."""
    rate = np.column_stack([dataset[f"{c}_rate"].values for c in COORDINATES])
    return 0.5 * np.einsum("ti,ij,tj->t", rate, platform.mass_matrix, rate)


@dataclass(frozen=True)
class Calibration:
    """Steady step per period of the platform's z with all motors forward and backward [m]."""

    forward_step: float
    backward_step: float
    periods: int


def calibrate(platform: Platform, periods: int = 6, step: float | None = None) -> Calibration:
    """The platform's heave step per period, all motors forward then all backward (the mean of
    the second half of ``periods``)."""
    periods = checked_periods(periods)
    steps = []
    for direction in (1, -1):
        schedule = np.full((periods, len(platform.mounts)), direction)
        data = simulate_platform(platform, schedule, step)
        z = _period_samples(data, "z")
        steps.append(float(np.mean(np.diff(z)[periods // 2:])))
    if not (steps[0] > 0 and steps[1] < 0):
        raise SimulationError(f"{platform.name}: the motors do not step both ways (heave steps "
                              f"{steps[0]:.3g} m forward, {steps[1]:.3g} m backward)")
    return Calibration(steps[0], steps[1], periods)


def _period_samples(dataset, variable: str) -> np.ndarray:
    period = float(dataset.attrs["period"])
    boundaries = np.arange(int(dataset.attrs["periods"]) + 1) * period
    values = dataset[variable].values
    return np.interp(boundaries, dataset["time"].values, values)


def plan(platform: Platform, target, calibration: Calibration, settle: int = 2) -> dict:
    """Per-motor step counts and directions for a target pose (z [m], θx, θy [rad]).

    Each contact must move u = G·target; motor i makes round(|u_i|/s_i) steps of its calibrated
    step s_i (forward or backward), all motors at once, each idling when its count is done,
    then ``settle`` idle periods. Returns ``steps`` (signed counts), ``schedule``
    (periods x motors) and ``contact_target`` (u)."""
    target = np.asarray(target, dtype=float)
    if target.shape != (3,) or not np.all(np.isfinite(target)):
        raise ConfigError(f"--target: expected three finite numbers z,θx,θy, got {target!r:.60}")
    u = platform.kinematic_map() @ target
    steps = np.where(u >= 0, np.rint(u / calibration.forward_step),
                     -np.rint(u / calibration.backward_step)).astype(np.int64)
    total = int(np.max(np.abs(steps))) + int(settle)
    # Sized before the schedule is allocated: every period takes MIN_STEPS_PER_PATTERN steps
    # at least (compile.time_grid), so a move the stepper would refuse is refused here.
    guard(STEPS, float(total) * MIN_STEPS_PER_PATTERN, f"a move of {total} periods")
    schedule = np.zeros((max(total, 1), steps.size), dtype=np.int64)
    for i, count in enumerate(steps):
        schedule[:abs(int(count)), i] = np.sign(count)
    return {"steps": steps, "schedule": schedule, "contact_target": u}


def load_platform(path) -> Platform:
    """A platform file (TOML; see ``docs/mechanisms.md``): ``name``, ``[body]`` (``mass``,
    ``inertia_x``, ``inertia_y``, ``gravity``), an optional ``[drive]`` (``amplitude``,
    ``frequency``, ``dead_time`` applied to every motor's own signal) and ``[[motor]]`` entries, each a ``preset`` or a
    motor ``config`` file (relative to the platform file) at ``angle`` on a circle of
    ``radius`` (or at ``x``, ``y``), with ``sense`` (+1 default)."""
    from pathlib import Path

    from ..config import _Reader, load_motor, read_toml

    data = read_toml(path)
    origin = str(path)
    extra = set(data) - {"name", "description", "reference", "body", "motor", "drive"}
    if extra:
        raise ConfigError(f"{origin}: unknown section {sorted(extra)[0]!r}")
    if "body" not in data:
        raise ConfigError(f"{origin}: section [body] is missing")
    entries = data.get("motor")
    if not isinstance(entries, list) or not entries:
        raise ConfigError(f"{origin}: give the motors as [[motor]] tables")
    provenance: dict = {}
    r = _Reader(data["body"], "body", provenance)
    gravity = r.raw("gravity", True)
    if not isinstance(gravity, bool):
        raise ConfigError(f"[body] gravity must be true or false, got {gravity!r:.40}")
    mass = r.get("mass", "kg")
    inertia = (r.get("inertia_x", "kg*m**2"), r.get("inertia_y", "kg*m**2"))
    r.finish()
    overrides = {}
    if "drive" in data:  # the platform's drive settings on every motor's own signal
        d = _Reader(data["drive"], "drive", provenance)
        for key, unit in (("amplitude", "V"), ("frequency", "Hz"), ("dead_time", "s")):
            value = d.get(key, unit, required=False)
            if value is not None:
                overrides[key] = value
        d.finish()
    mounts = []
    for k, entry in enumerate(entries):
        m = _Reader(entry, f"motor {k + 1}", provenance)
        preset, config = m.raw("preset"), m.raw("config")
        if (preset is None) == (config is None):
            raise ConfigError(f"[[motor]] {k + 1}: give a preset or a config, one of them")
        if config is not None:
            config = Path(path).parent / str(config)
        motor = load_motor(None if preset is None else str(preset), config)
        if overrides:
            from ..signals import signal_from_dict

            motor = motor.with_drive(signal_from_dict({**motor.drive.to_dict(), **overrides}))
        if m.raw("x") is not None or m.raw("y") is not None:
            x, y = m.get("x", "m"), m.get("y", "m")
        else:
            radius, angle = m.get("radius", "m"), m.get("angle", "rad")
            x, y = radius * math.cos(angle), radius * math.sin(angle)
        sense = m.raw("sense", 1)
        m.finish()
        mounts.append(Mount(motor, x, y, sense))
    return Platform(str(data.get("name", Path(origin).stem)), mass, *inertia, tuple(mounts),
                    gravity)


def single_step_tilt(platform: Platform, step: float, motor: int = 0) -> float:
    """Tilt [rad] of the body when motor ``motor`` alone moves its contact by ``step`` [m]
    (the others held): |(θx, θy)| of G⁺·(step·e_motor), the kinematic resolution."""
    u = np.zeros(len(platform.mounts))
    u[motor] = step
    q = np.linalg.pinv(platform.kinematic_map()) @ u
    return float(math.hypot(q[1], q[2]))


def move_report(platform: Platform, dataset: xr.Dataset, target, moves: dict,
                calibration: Calibration) -> dict:
    """What ``stickslip platform`` reports: target, steps, calibration, pose reached and its
    error, resolution (SI)."""
    pose = np.array([float(dataset[c].values[-1]) for c in COORDINATES])
    target = np.asarray(target, dtype=float)
    return {
        "motors": [m.motor.name for m in platform.mounts],
        "target": target.tolist(),
        "contact_target": np.asarray(moves["contact_target"]).tolist(),
        "steps": [int(s) for s in moves["steps"]],
        "periods": int(dataset.attrs["periods"]),
        "calibration": {"forward_step": calibration.forward_step,
                        "backward_step": calibration.backward_step},
        "pose": pose.tolist(),
        "pose_error": (pose - target).tolist(),
        "resolution": single_step_tilt(platform, calibration.forward_step),
    }


def plot_platform(dataset: xr.Dataset, path=None, target=None):
    """Each motor's contact displacement and voltage, and the platform pose, over time."""
    from ..plotting import _pyplot, finish

    plt = _pyplot()
    figure, (motors, volts, heave, tilt) = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    t_ms = dataset["time"].values * 1e3
    for k, name in enumerate(dataset["motor"].values):
        motors.plot(t_ms, dataset["contact_displacement"].values[:, k] * 1e6,
                    label=f"motor {k + 1} ({name})")
        volts.plot(t_ms, dataset["voltage"].values[:, k], label=f"motor {k + 1}")
    motors.set_ylabel("contact displacement [µm]")
    motors.legend(loc="upper left", fontsize="small")
    volts.set_ylabel("voltage [V]")
    heave.plot(t_ms, dataset["z"].values * 1e6, color="k", label="z")
    heave.set_ylabel("heave z [µm]")
    tilt.plot(t_ms, dataset["theta_x"].values * 1e6, label="θx")
    tilt.plot(t_ms, dataset["theta_y"].values * 1e6, label="θy")
    tilt.set_ylabel("tilt [µrad]")
    tilt.set_xlabel("time [ms]")
    tilt.legend(loc="upper left")
    if target is not None:
        heave.axhline(target[0] * 1e6, color="k", ls=":", lw=0.8)
        tilt.axhline(target[1] * 1e6, color="tab:blue", ls=":", lw=0.8)
        tilt.axhline(target[2] * 1e6, color="tab:orange", ls=":", lw=0.8)
    for axis in (motors, volts, heave, tilt):
        axis.grid(alpha=0.3)
    motors.set_title(f"{dataset.attrs['platform']}: move of {dataset.attrs['periods']} periods")
    return finish(figure, path)

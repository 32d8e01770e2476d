"""Motor + drive settings -> arrays for the kernel (state-space, time grid, forces).

The full linear part stacks the structure's state-space and the slider ``[x_mm, v_mm]``. Inputs
are the piezo force, one force per contact (the drive contact, and the guidance's dry friction when
the slider has one) and a constant (loads). Each distinct step length gets its exact discretisation
with first-order hold (augmented matrix exponential).
"""

from __future__ import annotations

import dataclasses
import numbers
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from .electrical import max_frequency_at_full_voltage
from .errors import AmplifierLimitError, ConfigError
from .limits import STEPS, guard
from .friction import FrictionLaw
from .friction.laws import (COULOMB, ELASTOPLASTIC, END_STOP, LUGRE, N_PARAMETERS,
                            NORMAL_CONTACT, REVERSE_NORMAL, THRUST_COUPLING)
from .kernel.integrator import prediction_matrices
from .motor import Motor
from .piezo import slew_corners, slew_windows
from .threads import one_blas_thread
from .units import expect, positive

# Steps per bristle time constant 1/ω_b, and the fewest steps per drive pattern.
STEPS_PER_CONTACT_TIME = 0.9
MIN_STEPS_PER_PATTERN = 200
_GUIDANCE = FrictionLaw.create("coulomb", static_coefficient=1.0, dynamic_coefficient=1.0)


@dataclass
class LinearPart:
    """The motor's linear dynamics with its contacts: dx/dt = A x + inputs (see the module)."""

    A: np.ndarray
    B_piezo: np.ndarray
    B_contact: np.ndarray  # (n, nc)
    b_constant: np.ndarray
    C_relative: np.ndarray  # (nc, n): relative velocity of each contact
    C_relative_position: np.ndarray  # (nc, n): relative displacement of each contact
    C_out: np.ndarray  # structure outputs on the full state
    D_piezo: np.ndarray
    D_contact: np.ndarray
    state_names: tuple
    law_ids: np.ndarray
    law_params: np.ndarray
    normal_force: np.ndarray  # nominal normal force of each contact [N]
    normal_source: np.ndarray  # index of the contact whose force is this one's F_N, or -1
    initial_state: np.ndarray  # at rest, before the drive starts
    B_external: np.ndarray | None = None  # a time-varying external force's column, or None


# The linear part does not depend on the drive: a sweep over drives builds it once per motor.
_LINEAR_PARTS: dict = {}
_LINEAR_PARTS_KEPT = 32


def linear_part_key(motor: Motor):
    """What the linear part depends on, or None where part of it cannot be hashed."""
    try:
        key = (motor.structure, motor.actuator, motor.slider, repr(motor.contact),
               motor.mechanism)  # a mechanism's backlash and end stops (mechanisms.transmission)
        hash(key)
    except TypeError:  # a structure holding arrays (modal): built each time
        return None
    return key


def linear_part(motor: Motor) -> LinearPart:
    """The full linear part of ``motor``: structure, slider and normal DOF, with its contacts.

    Motors that differ only in their drive share it (a copy each: its arrays are read only)."""
    key = linear_part_key(motor)
    part = _LINEAR_PARTS.get(key) if key is not None else None
    if part is None:
        part = _build_linear_part(motor)
        if key is not None:
            if len(_LINEAR_PARTS) >= _LINEAR_PARTS_KEPT:
                _LINEAR_PARTS.clear()
            _LINEAR_PARTS[key] = part
    return dataclasses.replace(part, initial_state=part.initial_state.copy())


def _build_linear_part(motor: Motor) -> LinearPart:
    from .mechanisms import actuation_structure  # a thrust-axis offset's hinge (Fig.3.5)

    structure = actuation_structure(motor).state_space(motor.actuator.stiffness,
                                                       motor.actuator.damping)
    if np.any(structure.D[:2] != 0):
        raise ConfigError("structure: contact displacement/velocity must not feed through inputs")
    ns = structure.order
    slider = motor.slider
    m = slider.mass
    separation = motor.contact.active_separation
    n = ns + 2 + (2 if separation else 0)
    A = np.zeros((n, n))
    A[:ns, :ns] = structure.A
    A[ns, ns + 1] = 1.0
    A[ns + 1, ns + 1] = -slider.guidance_damping / m
    b_constant = np.zeros(n)
    constant = slider.constant_force()
    if slider.load.kind == "spring":
        A[ns + 1, ns] = -slider.load.stiffness / m
        constant += slider.load.stiffness * slider.load.position
    b_constant[ns + 1] = constant / m
    B_external = None
    if slider.load.kind == "external":
        B_external = np.zeros(n)
        B_external[ns + 1] = 1.0 / m
    B_piezo = np.zeros(n)
    B_piezo[:ns] = structure.B[:, 0]
    # Each contact: (force column, relative velocity row, relative displacement row, law, F_N,
    # normal source). A contact force F acts as -F on the relative coordinate.
    contacts = []

    def contact(law_id, params, normal, source=-1):
        contacts.append([np.zeros(n), np.zeros(n), np.zeros(n), law_id, params, normal, source])
        return contacts[-1]

    friction = motor.contact.friction.packed()
    friction[REVERSE_NORMAL] = motor.contact.reverse_normal_change  # §2.2.3.3
    friction[THRUST_COUPLING] = motor.contact.thrust_coupling  # §3.1.1.4, Fig.3.5
    drive = contact(motor.contact.friction.law_id, friction, motor.contact.normal_force)
    drive[0][:ns] = structure.B[:, 1]  # +F on the structure at the contact point
    drive[0][ns + 1] = -1.0 / m  # -F on the slider
    drive[1][:ns], drive[1][ns + 1] = -structure.C[1], 1.0
    drive[2][:ns], drive[2][ns] = -structure.C[0], 1.0
    if slider.guidance_friction > 0:
        guide = contact(_GUIDANCE.law_id, _GUIDANCE.packed(), slider.guidance_friction)
        guide[0][ns + 1] = -1.0 / m
        guide[1][ns + 1] = guide[2][ns] = 1.0
    state_names = structure.state_names + ("moving_displacement", "moving_velocity")
    initial_state = np.zeros(n)
    if separation:
        # Normal states [y, v_y] of the pressed body; penetration δ = coupling·x_contact - y.
        y, vy = ns + 2, ns + 3
        mass = separation.normal_mass or m
        rest = -motor.contact.normal_force / separation.normal_stiffness  # y at rest (x = 0)
        A[y, vy] = 1.0
        A[vy, y] = -separation.preload_stiffness / mass
        A[vy, :ns] += separation.preload_stiffness / mass * separation.coupling * structure.C[0]
        # The preload spring pushes with F_N0 at rest: -F_N0 - k_p·(y - coupling·x - rest).
        b_constant[vy] = (-motor.contact.normal_force + separation.preload_stiffness * rest) / mass
        normal = contact(NORMAL_CONTACT, _normal_parameters(separation), 0.0)
        normal[0][vy] = 1.0 / mass  # +F_N pushes the pressed body away
        normal[1][:ns], normal[1][vy] = separation.coupling * structure.C[1], -1.0
        normal[2][:ns], normal[2][y] = separation.coupling * structure.C[0], -1.0
        drive[6] = len(contacts) - 1  # the friction scales with this contact's force
        state_names += ("normal_displacement", "normal_velocity")
        initial_state[y] = rest
    C_out = np.zeros((3, n))
    C_out[:, :ns] = structure.C
    columns, velocity_rows, position_rows, law_ids, params, normals, sources = zip(*contacts)
    part = LinearPart(A, B_piezo, np.column_stack(columns), b_constant, np.array(velocity_rows),
                      np.array(position_rows), C_out, structure.D[:, 0].copy(),
                      structure.D[:, 1].copy(), state_names, np.array(law_ids, dtype=np.int64),
                      np.array(params), np.array(normals, dtype=float),
                      np.array(sources, dtype=np.int64), initial_state, B_external)
    # The driven side's backlash and end stops: extra states and the last contacts.
    from .mechanisms.transmission import extend_part

    return extend_part(motor, part)


def _normal_parameters(separation) -> np.ndarray:
    vector = np.zeros(N_PARAMETERS)
    vector[:2] = separation.normal_stiffness, separation.normal_damping
    return vector


def _generator(part: LinearPart) -> tuple[np.ndarray, int, int]:
    """Augmented generator M of the linear part with inputs held up to second order, and
    (q driving inputs, m inputs in all).

    M = [[A, B, 0, 0], [0, 0, I, 0], [0, 0, 0, I], [0, 0, 0, 0]]: the top row of exp(M·h) is
    [Φ, J0, J1, J2] with Jk = ∫0^h Φ(h - s)·B·s^k/k! ds, the responses to inputs constant,
    linear and quadratic in time over the step. exp(M·2h) = exp(M·h)², which gives the halved
    steps of the error-controlled kernel from one exponential.
    """
    n = part.A.shape[0]
    # One piezo column, or one per motor (B_piezo (n, motors): several motors on one body).
    driving = [part.B_piezo] if part.B_piezo.ndim == 1 else list(part.B_piezo.T)
    driving += [] if part.B_external is None else [part.B_external]
    inputs = np.column_stack([*driving, part.B_contact, part.b_constant])
    m = inputs.shape[1]
    M = np.zeros((n + 3 * m, n + 3 * m))
    M[:n, :n] = part.A
    M[:n, n:n + m] = inputs
    M[n:n + 2 * m, n + m:] = np.eye(2 * m)
    return M, len(driving), m


def _hold_matrices(part: LinearPart, E: np.ndarray, h: float, q: int, m: int):
    """(Φ, Γp0, Γp1, Γp2, Γc0, Γc_hold, Γe, Γerr) over a step h from E = exp(M·h)
    (:func:`_generator`); Γerr: the response to each contact force's departure from its hold
    (the error-controlled kernel's estimate, kernel.integrator._hold_defect).

    An input u(σ) = a + b·σ + c·σ², σ = s/h in [0, 1], adds Γ0·a + Γ1·b + Γ2·c to the state:
    Γ0 = J0, Γ1 = J1/h, Γ2 = 2·J2/h².
    """
    n = part.A.shape[0]
    # E may be a stack (..., N, N) of exponentials, h then broadcast against it (..., 1, 1).
    Phi = E[..., :n, :n]
    G0 = E[..., :n, n:n + m]
    G1 = E[..., :n, n + m:n + 2 * m] / h
    G2 = E[..., :n, n + 2 * m:] * (2.0 / (h * h))
    non_smooth = np.array([law in (COULOMB, NORMAL_CONTACT, END_STOP) for law in part.law_ids])
    hold = np.where(non_smooth, G0[..., q:-1], G1[..., q:-1])
    # The hold's error columns: a force held linear departs from its chord by D·(σ² - σ)
    # (D = F''h²/2), one held at its end value by D·(σ - 1) (D = its change over the step).
    error = np.where(non_smooth, G1[..., q:-1] - G0[..., q:-1], G2[..., q:-1] - G1[..., q:-1])
    return (Phi, G0[..., :q], G1[..., :q], G2[..., :q], G0[..., q:-1], hold,
            G0[..., -1], error)


def discretise(part: LinearPart, h: float):
    """Exact discretisation over a step h: (Φ, Γp0, Γp1, Γc0, Γc_hold, Γe).

    The piezo force (and a time-varying external force, whose column is then a second column
    of Γp0/Γp1) is held first-order (linear over the step). A bristle contact force too
    (second order, smooth); a Coulomb or normal-contact force is held constant at its end value
    (an end stop too) instead (zero-order), which keeps stick and separation exact and free of the ringing a linear
    hold gives a non-smooth force.
    """
    M, q, m = _generator(part)
    Phi, drive0, drive1, _, contact0, hold, constant, _ = _hold_matrices(part, expm(M * h), h,
                                                                        q, m)
    if q == 1:
        drive0, drive1 = drive0[:, 0], drive1[:, 0]
    return Phi, drive0, drive1, contact0, hold, constant


def discretise_steps(part: LinearPart, h_values) -> tuple:
    """:func:`discretise` over each step length of ``h_values``, stacked (sets, ...): one
    generator and one batched exponential for them all (``scipy.linalg.expm`` on the stack
    gives each slice the very array a call of its own gives), a map point's set-up."""
    M, q, m = _generator(part)
    h = np.asarray(h_values, dtype=float)[:, None, None]
    Phi, drive0, drive1, _, contact0, hold, constant, _ = _hold_matrices(part, expm(M * h), h,
                                                                        q, m)
    if q == 1:
        drive0, drive1 = drive0[..., 0], drive1[..., 0]
    return tuple(np.ascontiguousarray(a) for a in (Phi, drive0, drive1, contact0, hold,
                                                   constant))


def topology_key(part: LinearPart) -> tuple:
    """What decides the shapes and hold orders of a linear part's discretisation: parts with
    the same key are discretised together by :func:`discretise_stack`."""
    # The inputs of _generator: the piezo column(s), an external force's, the contacts'.
    return (part.A.shape[0], part.B_piezo.shape, part.B_external is None,
            part.law_ids.tobytes())


def discretise_stack(parts: list[LinearPart], h_values: np.ndarray) -> tuple:
    """:func:`discretise` of many linear parts of one :func:`topology_key`, each over its own
    step lengths ``h_values`` (cases, sets): (Φ, Γp0, Γp1, Γc0, Γc_hold, Γe), each stacked
    (cases, sets, ...), the driving inputs as columns. All the augmented exponentials are
    taken in one call (:func:`stickslip.expm.expm_stack`)."""
    from .expm import expm_stack

    h_values = np.asarray(h_values, dtype=float)
    generators = [_generator(part) for part in parts]
    _, q, m = generators[0]
    M = np.stack([g[0] for g in generators])  # (cases, N, N)
    E = expm_stack(M[:, None] * h_values[:, :, None, None])
    Phi, drive0, drive1, _, contact0, hold, constant, _ = _hold_matrices(
        parts[0], E, h_values[:, :, None, None], q, m)
    return tuple(np.ascontiguousarray(a) for a in (Phi, drive0, drive1, contact0, hold,
                                                   constant))


def discretise_levels(part: LinearPart, h_values, levels: int) -> tuple:
    """The discretisations of the steps h·2^-l, l = 0..levels-1, for each h of ``h_values``:
    (Φ, Γp0, Γp1, Γp2, Γc0, Γc_hold, Γe, Γerr), each stacked (sets, levels, ...), driving inputs as
    columns. One exponential per h, at the finest level; each coarser level is its square."""
    M, q, m = _generator(part)
    per_set = []
    for h in h_values:
        finest = h / 2 ** (levels - 1)
        E = expm(M * finest)
        ladder = []
        for level in range(levels - 1, -1, -1):
            ladder.append(_hold_matrices(part, E, h / 2 ** level, q, m))
            E = E @ E
        per_set.append([np.stack(parts) for parts in zip(*ladder[::-1])])
    return tuple(np.ascontiguousarray(np.stack(parts)) for parts in zip(*per_set))


def presliding_part(part: LinearPart):
    """The linear part with a single bristle contact's presliding spring inside it, or None.

    A bristle force F = σ0·z + σ1·ż + σ2·v with ż = v - w (LuGre, elastoplastic: Eq.5.2, w the
    drift σ0|v|z/g(v)) is linear in the state [x, z] but for w: dx/dt = (A + (σ1 + σ2)·B_c·C_v)x
    + σ0·B_c·z - σ1·B_c·w + ..., dz/dt = C_v·x - w. Exact propagation of this part carries the
    stiff bristle mode (53 kHz on SPA35XS) for any step; only w is held. Applies to one contact
    at a constant normal force (the kernel's one-contact path); None otherwise."""
    if (part.law_ids.size != 1 or part.law_ids[0] not in (LUGRE, ELASTOPLASTIC)
            or part.normal_source[0] >= 0 or part.law_params[0, THRUST_COUPLING] != 0.0):
        return None
    sigma0, sigma1, sigma2 = part.law_params[0, :3]
    n = part.A.shape[0]
    b_c, c_v = part.B_contact[:, 0], part.C_relative[0]
    A = np.zeros((n + 1, n + 1))
    A[:n, :n] = part.A + (sigma1 + sigma2) * np.outer(b_c, c_v)
    A[:n, n] = sigma0 * b_c
    A[n, :n] = c_v
    drift = np.append(-sigma1 * b_c, -1.0)[:, None]
    pad = (lambda column: None if column is None
           else np.concatenate([column, np.zeros((1,) + column.shape[1:])]))
    return dataclasses.replace(part, A=A, B_piezo=pad(part.B_piezo), B_contact=drift,
                               b_constant=pad(part.b_constant), B_external=pad(part.B_external),
                               C_relative=np.append(c_v, 0.0)[None, :],
                               C_relative_position=np.append(part.C_relative_position[0],
                                                             0.0)[None, :])


# The presliding discretisation of a motor it does not apply to: eight empty arrays.
_NO_PRESLIDING = tuple(np.zeros((0,) * dimensions) for dimensions in (4, 4, 4, 4, 4, 4, 3, 4))


def discretise_presliding_levels(part: LinearPart, h_values, levels: int) -> tuple:
    """:func:`discretise_levels` of :func:`presliding_part` (its held input the drift w), or
    eight empty arrays where it does not apply."""
    presliding = presliding_part(part)
    if presliding is None:
        return _NO_PRESLIDING
    return discretise_levels(presliding, h_values, levels)


def without_presliding(levels: tuple) -> tuple:
    """A compiled motor's ``levels`` with the presliding discretisation left out: the
    error-controlled kernel then holds the contact force on every step, as it does for several
    contacts (what the checks of the one-contact solve compare)."""
    return levels[:8] + _NO_PRESLIDING


# Contact stiffness standing for a stuck Coulomb contact, per kg of the lighter body [N/m/kg].
_RIGID_CONTACT = 1e12


def stuck_contact_force(motor: Motor, part: LinearPart) -> np.ndarray:
    """Row giving the drive contact's force F = σ0·Δx + (σ1 + σ2)·Δv from the state, the contact
    closed by its presliding spring. A Coulomb contact has no presliding stiffness; it is closed
    by a spring stiff enough to lock."""
    p = motor.contact.friction.parameters
    stiffness = p.get("sigma0", _RIGID_CONTACT * motor.slider.mass)
    damping = p.get("sigma1", 0.0) + p.get("sigma2", 0.0)
    return stiffness * part.C_relative_position[0] + damping * part.C_relative[0]


def stuck_system(motor: Motor, part: LinearPart) -> np.ndarray:
    """System matrix with the drive contact stuck (see :func:`stuck_contact_force`)."""
    # The friction force acts as -F on the relative coordinate (B_contact).
    return part.A + np.outer(part.B_contact[:, 0], stuck_contact_force(motor, part))


_STUCK_POLES: dict = {}


def stuck_poles(motor: Motor, part: LinearPart | None = None) -> np.ndarray:
    """Eigenvalues of :func:`stuck_system`. The drive does not enter: they are kept per linear
    part (every point of a speed map shares them), for ``part`` None or ``motor``'s own."""
    key = linear_part_key(motor)
    shared = _LINEAR_PARTS.get(key) if key is not None else None
    if part is not None and (shared is None or any(
            getattr(part, name) is not getattr(shared, name)
            for name in ("A", "B_contact", "C_relative", "C_relative_position"))):
        key = None  # a part of its own (another body's, a modified copy): computed
    poles = _STUCK_POLES.get(key) if key is not None else None
    if poles is None:
        with one_blas_thread():
            part = linear_part(motor) if part is None else part
            poles = np.linalg.eigvals(stuck_system(motor, part))
        if key is not None:
            if len(_STUCK_POLES) >= _LINEAR_PARTS_KEPT:
                _STUCK_POLES.clear()
            _STUCK_POLES[key] = poles
    return poles


def stuck_modes(motor: Motor, part: LinearPart) -> tuple[np.ndarray, np.ndarray]:
    """Modes of the motor while the moving mass sticks: (frequency [Hz], |residue|).

    The residue is that of the transfer from piezo force to oscillating-mass displacement, so the
    loudest mode is the free oscillation seen after each slip (Fig.5.6, Fig.5.7).
    """
    A = stuck_system(motor, part)
    poles, vectors = np.linalg.eig(A)
    left = np.linalg.solve(vectors, part.B_piezo)
    residues = (part.C_out[0] @ vectors) * left
    oscillatory = poles.imag > 0
    frequency = np.abs(poles[oscillatory]) / (2 * np.pi)
    order = np.argsort(frequency)
    return frequency[order], np.abs(residues[oscillatory])[order]


def free_oscillation(motor: Motor, part: LinearPart) -> float:
    """Frequency of the stuck mode with the largest piezo-to-oscillating-mass residue [Hz]."""
    frequency, residue = stuck_modes(motor, part)
    return float(frequency[np.argmax(residue)]) if frequency.size else float("nan")


def automatic_step(motor: Motor, part: LinearPart) -> float:
    """Step from the fastest eigenvalue of the linear part, with a bristle contact stuck.

    A stuck Coulomb contact is handled exactly by the implicit solve, so it sets no time scale.
    """
    bristles = motor.contact.friction.name != "coulomb"
    poles = stuck_poles(motor, part) if bristles else np.linalg.eigvals(part.A)
    fastest = max(float(np.max(np.abs(poles))), 1e-30)
    h = min(STEPS_PER_CONTACT_TIME / fastest,
            motor.drive.pattern_duration / MIN_STEPS_PER_PATTERN)
    slope = motor.contact.friction.stribeck_slope(motor.contact.normal_force) if not bristles else 0.0
    if slope > 0:
        # Stribeck Coulomb: keep |gain·dg/dv| below 1/2 (one root of the slip equation), with
        # the relative velocity's gain ≈ h·|dv_rel/dt per unit force|.
        mobility = abs(float(part.C_relative[0] @ part.B_contact[:, 0]))
        h = min(h, 0.5 / (slope * mobility))
    if not motor.amplifier.ideal and motor.drive.amplitude > 0:  # 0 V span: a constant hold
        slew_time = motor.actuator.capacitance * motor.drive.amplitude / max(
            motor.amplifier.current_limit, motor.amplifier.limit(-1.0))
        h = min(h, slew_time / 4)  # the faster of the rising and falling ramps
    return h


# Error control (issue 11). The kernel steps each grid step ("base step") in 2^-l fractions,
# l = 0..levels-1, chosen by the local error estimate; the base steps end on the breakpoints.
# The recommended tolerance: SPA35XS's periods 1-4 within 1e-4 of LSODA at rtol 1e-10 (4.4e-5), a
# sixth of the automatic fixed step's 2.9e-4 (simulate's default), in 1310 contact solves
# (rejected steps included) instead of its 2324 (benchmarks/bench_kernel.py, validation/kernel.py).
DEFAULT_TOLERANCE = 3e-5
BASE_STEPS_PER_PATTERN = 40  # base steps per drive pattern (the longest step taken)
FINEST_PER_CONTACT_STEP = 64  # the finest substep: automatic_step / this, or finer
FIXED_STEP_LEVELS = 11  # halvings available to a given step whose contact solve fails


def checked_tolerance(tolerance) -> float:
    """A tolerance of the error-controlled kernel: a number in (0, 0.1]."""
    if isinstance(tolerance, bool) or not isinstance(tolerance, numbers.Real):
        raise ConfigError(f"tolerance: expected a number, got {tolerance!r:.60}")
    tolerance = float(tolerance)
    if not 0.0 < tolerance <= 0.1:  # NaN fails this too
        raise ConfigError(f"tolerance must be in (0, 0.1], got {tolerance:.6g}")
    return tolerance


def longest_step(motor: Motor, part: LinearPart) -> float:
    """Base step of the error-controlled kernel: 1/BASE_STEPS_PER_PATTERN of the pattern, and
    no longer than :func:`automatic_step`'s Stribeck bound (a Coulomb slip equation with one
    root at every step length)."""
    h = motor.drive.pattern_duration / BASE_STEPS_PER_PATTERN
    slope = (motor.contact.friction.stribeck_slope(motor.contact.normal_force)
             if motor.contact.friction.name == "coulomb" else 0.0)
    if slope > 0:
        mobility = abs(float(part.C_relative[0] @ part.B_contact[:, 0]))
        h = min(h, 0.5 / (slope * mobility))
    return h


def step_levels(longest: float, finest: float) -> int:
    """Levels 0..L-1 of halvings from ``longest`` down to ``finest`` or below."""
    return 1 + max(0, int(np.ceil(np.log2(longest / finest) - 1e-9)))


def error_weights(motor: Motor, part: LinearPart, longest: float) -> np.ndarray:
    """Weights of the state in the kernel's error estimate: the moving mass's displacement
    over the actuator's stroke at the drive amplitude (Eq.1.6) and its velocity times the base
    step over that stroke (a velocity error becomes a displacement error while the mass slips);
    the structure follows the contact force exactly and needs no weight of its own."""
    actuator = motor.actuator
    stroke = actuator.free_stroke * max(motor.drive.amplitude / actuator.max_voltage, 1e-3)
    weights = np.zeros(part.A.shape[0])
    index = part.state_names.index("moving_displacement")
    weights[index] = 1.0 / stroke
    weights[index + 1] = longest / stroke
    return weights


@dataclass
class TimeGrid:
    """Step boundaries of a run: times, which step length each step uses, the lengths."""

    time: np.ndarray  # (N+1,)
    step_set: np.ndarray  # (N,) index into h_values
    h_values: np.ndarray
    steps_per_period: int


def _segments(signal, h_target: float, corners=()) -> tuple[np.ndarray, np.ndarray]:
    """(lengths, step counts as floats) of the segments of one period between breakpoints."""
    period = signal.period
    points = np.unique(np.concatenate([[0.0, period], np.asarray(signal.breakpoints(), float),
                                       np.asarray(corners, float)]))
    points = points[(points >= 0) & (points <= period)]
    lengths = np.diff(points)
    lengths = lengths[lengths > period * 1e-12]
    return lengths, np.maximum(1.0, np.ceil(lengths / h_target - 1e-9))


def segment_starts(signal, periods: int, h_target: float, corners=()) -> np.ndarray:
    """Whether each step of :func:`time_grid` starts a segment, at a breakpoint of the signal
    or a corner (where an input may have a kink), as uint8 flags."""
    counts = _segments(signal, h_target, corners)[1].astype(np.int64)
    first = np.zeros(int(counts.sum()), dtype=np.uint8)
    first[np.cumsum(counts) - counts] = 1
    return np.tile(first, periods)


def planned_steps(signal, periods: int, h_target: float, corners=()) -> float:
    """Steps :func:`time_grid` will make, computed without allocating them (the resource guard
    compares it with :data:`stickslip.limits.STEPS`)."""
    return float(periods) * float(_segments(signal, h_target, corners)[1].sum())


def time_grid(signal, periods: int, h_target: float, corners=()) -> TimeGrid:
    """Steps of at most ``h_target`` whose boundaries fall on the signal's breakpoints and on
    the extra ``corners`` (offsets within a period, e.g. where the amplifier stops slewing)."""
    lengths, counts = _segments(signal, h_target, corners)
    # Sized before anything is allocated: a tiny step would overflow the integer counts.
    guard(STEPS, float(periods) * float(counts.sum()),  # = planned_steps
          f"periods={periods} at a step of {h_target:.3g} s")
    return _grid(signal.period, periods, lengths, counts)


def _grid(period: float, periods: int, lengths: np.ndarray, counts: np.ndarray) -> TimeGrid:
    """The steps of :func:`time_grid` from its segments' lengths and step counts."""
    counts = counts.astype(np.int64)
    steps = lengths / counts
    h_values, set_of_segment = np.unique(np.round(steps, 15), return_inverse=True)
    one_period_sets = np.repeat(set_of_segment, counts)
    one_period_dt = np.repeat(steps, counts)
    starts = np.concatenate([[0.0], np.cumsum(one_period_dt)[:-1]])
    per = one_period_sets.size
    offsets = np.repeat(np.arange(periods) * period, per)
    time = np.concatenate([offsets + np.tile(starts, periods), [periods * period]])
    return TimeGrid(time, np.tile(one_period_sets, periods).astype(np.int64), h_values, per)


# Samples per period on which the applied voltage's crossings of an asymmetric actuator's pivot
# are found (then interpolated in the sample interval: the voltage is smooth there).
PIVOT_SAMPLES_PER_PERIOD = 4096
_PIVOT_CROSSINGS: dict = {}  # the last drives' crossings: every compile of a map point asks
_PIVOT_CACHE = 64


def input_corners(motor: Motor, start_level: float = 0.0) -> np.ndarray:
    """Offsets within a period where a kernel input has a kink [s], to be step boundaries: where
    the amplifier stops slewing, and where the applied voltage crosses the pivot of an actuator
    with a contraction force ratio (its force changes slope there, piezo.Actuator.piezo_force)."""
    corners = slew_corners(motor.drive, motor.amplifier, motor.actuator.capacitance,
                           start_level=start_level)
    if motor.actuator.contraction_force_ratio == 1.0:
        return corners
    key = (motor.drive, motor.amplifier, float(motor.actuator.capacitance), float(start_level))
    try:
        crossings = _PIVOT_CROSSINGS.get(key)
    except TypeError:  # an unhashable drive: computed each time
        key = crossings = None
    if crossings is None:
        crossings = _pivot_crossings(motor, start_level, corners)
        if key is not None:
            if len(_PIVOT_CROSSINGS) >= _PIVOT_CACHE:
                _PIVOT_CROSSINGS.clear()
            _PIVOT_CROSSINGS[key] = crossings
    return np.unique(np.concatenate([corners, crossings]))


def _pivot_crossings(motor: Motor, start_level: float, corners: np.ndarray) -> np.ndarray:
    """Offsets within a period where the applied voltage crosses amplitude/2, over the first
    period from ``start_level`` and the periodic one."""
    drive = motor.drive
    # The first period is the periodic one where the amplifier starts it as it starts every
    # other (the same windows to rounding, none running over the period's end: a run continued
    # on the periodic voltage, a map point's): then one period is sampled, the same crossings.
    periodic = slew_windows(drive, motor.amplifier, motor.actuator.capacitance)
    initial = slew_windows(drive, motor.amplifier, motor.actuator.capacitance, initial=True,
                           start_level=start_level)
    periods = 1 if _same_windows(initial, periodic, drive) else 2
    # A fixed sampling, not a run: outside the step limit.
    samples = _segments(drive, drive.period / PIVOT_SAMPLES_PER_PERIOD, corners)
    grid = _grid(drive.period, periods, *samples)
    _, voltage = drive_voltage(motor, grid, start_level)
    excursion = voltage - 0.5 * drive.amplitude
    below = excursion < 0.0
    i = np.flatnonzero(below[:-1] != below[1:])
    t0, t1 = grid.time[i], grid.time[i + 1]
    crossings = t0 + (t1 - t0) * excursion[i] / (excursion[i] - excursion[i + 1])
    return np.mod(crossings, drive.period)


def _same_windows(first, other, drive) -> bool:
    """Whether two lists of slew windows are the same to rounding (1e-12 of the period and of
    the amplitude), none running over the period's end."""
    time, level = 1e-12 * drive.period, 1e-12 * max(drive.amplitude, 1.0)
    return len(first) == len(other) and all(
        a.sign == b.sign and abs(a.start - b.start) <= time and abs(a.end - b.end) <= time
        and abs(a.level - b.level) <= level and b.end <= drive.period
        for a, b in zip(first, other))


def drive_voltage(motor: Motor, grid: TimeGrid,
                  start_voltage: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(commanded, applied) voltage on the grid's times; the amplifier's output starts at
    ``start_voltage`` (0 V from rest).

    The command is periodic and so is the grid: it is evaluated over one period and repeated.
    Inside the amplifier's slew windows the applied voltage is the ramp (exact).
    """
    per = grid.steps_per_period
    periods = (grid.time.size - 1) // per
    offsets = grid.time[:per]
    one_period = motor.drive.voltage(offsets)
    command = np.concatenate([np.tile(one_period, periods), one_period[:1]])
    applied = command.copy()
    amplifier, capacitance = motor.amplifier, motor.actuator.capacitance
    periodic = slew_windows(motor.drive, amplifier, capacitance)
    initial = slew_windows(motor.drive, amplifier, capacitance, initial=True,
                           start_level=start_voltage)
    period, time = motor.drive.period, grid.time
    tolerance = 1e-12 * period  # a grid time a rounding before a window's start is its start
    for first, windows in ((True, initial), (False, periodic)):
        cycles = np.zeros(1) if first else np.arange(1 if periods > 0 else 0, periods + 1)
        for window in windows:
            # The grid is sorted: each cycle's window is one slice of it (linear in the periods).
            t0 = cycles * period + window.start
            low = np.searchsorted(time, t0 - tolerance, side="left")
            high = np.searchsorted(time, cycles * period + window.end - tolerance, side="left")
            counts = np.maximum(high - low, 0)
            if not counts.sum():
                continue
            inside = np.repeat(low - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())
            ramp_time = np.maximum(time[inside] - np.repeat(t0, counts), 0.0)
            rate = amplifier.slew_rate(capacitance, window.sign)
            applied[inside] = window.level + window.sign * rate * ramp_time
    return command, applied


@dataclass(frozen=True)
class RunState:
    """Where a run ended, to continue another run from it without a restart transient.

    ``state``: the linear part's state (named ``state_names``); ``contacts``: the kernel's contact
    state (forces and friction states, stuck flags); ``voltage``: the amplifier's output [V];
    ``time``: when the run ended [s], counted from the start of the first run.
    """

    time: float
    state: np.ndarray
    contacts: tuple
    voltage: float
    state_names: tuple


@dataclass
class CompiledMotor:
    """A motor ready for the kernel: linear part, time grid, voltages, discretised matrices."""

    motor: Motor
    part: LinearPart
    grid: TimeGrid
    command: np.ndarray
    voltage: np.ndarray
    piezo_force: np.ndarray
    matrices: tuple  # stacked (Φ, Γp0, Γp1, Γc0, Γc_hold, Γe) over h_values
    external_force: np.ndarray | None = None  # [N] on the grid, a time-varying slider load
    start: RunState | None = None  # the state the run continues from, None: from rest
    # The error-controlled kernel's (None: the fixed-step kernel, kernel.integrator.integrate): matrices
    # per set and level (discretise_levels), the driving inputs at the grid's times and the
    # midpoints of its steps (rows 0, 1/2, 1, 3/2, ...), the tolerance (inf: a given step,
    # halved only where the contact solve does not converge) and the error estimate's weights.
    levels: tuple | None = None
    inputs_midpoints: np.ndarray | None = None
    tolerance: float = float("inf")
    error_weights: np.ndarray | None = None
    voltage_midpoints: np.ndarray | None = None  # the applied voltage there [V]
    record_time: np.ndarray | None = None  # [s] of the last run's records (simulate.run_compiled)
    # (N,) uint8 under error control: the base steps that start a segment of the grid, where an
    # input may have a kink (the kernel's hold there does not reach back across it).
    kinks: np.ndarray | None = None
    # The kernel's prediction products of ``levels`` and the levels they were made from.
    _predictions: tuple | None = dataclasses.field(default=None, init=False, repr=False,
                                                   compare=False)
    _predicted_levels: tuple | None = dataclasses.field(default=None, init=False, repr=False,
                                                        compare=False)

    @property
    def predictions(self) -> tuple:
        """The error-controlled kernel's prediction products of :attr:`levels`
        (kernel.integrator.prediction_matrices), made on first use and again where ``levels``
        was replaced (compile.without_presliding)."""
        if self._predicted_levels is not self.levels:
            self._predictions = prediction_matrices(self.levels, self.part.C_relative,
                                                    self.part.C_relative_position)
            self._predicted_levels = self.levels
        return self._predictions

    @property
    def inputs(self) -> np.ndarray:
        """The kernel's driving inputs: the piezo force, and the external force as a second
        column when the slider has one."""
        if self.external_force is None:
            return self.piezo_force
        return np.column_stack([self.piezo_force, self.external_force])


def check_amplifier(motor: Motor) -> None:
    """Refuse a drive the amplifier cannot follow (electrical.max_frequency_at_full_voltage:
    the smooth parts within I_lim, each slewed edge short against the pattern)."""
    drive = motor.drive
    if motor.amplifier.ideal or drive.amplitude == 0:  # a constant voltage: nothing to follow
        return
    limit = motor.amplifier.lowest_limit  # the slower of the rising and falling ramps
    try:
        highest = max_frequency_at_full_voltage(drive, motor.actuator.capacitance, limit)
    except ConfigError as error:
        raise AmplifierLimitError(f"the amplifier cannot follow {drive.name}: {error}") from None
    if drive.frequency > highest:
        raise AmplifierLimitError(
            f"the amplifier cannot follow {drive.name} at {drive.frequency:.4g} Hz and "
            f"{drive.amplitude:.4g} V with {limit:.3g} A into "
            f"{motor.actuator.capacitance * 1e6:.3g} µF; highest frequency {highest:.4g} Hz")


# The coarsest step accepted: a drive pattern resolved by fewer steps than this is not simulated.
MIN_STEPS_PER_PATTERN_GIVEN = 10


def checked_periods(periods) -> int:
    """``periods`` as an int >= 1 (a bool, float or string is a ConfigError)."""
    if isinstance(periods, bool) or not isinstance(periods, numbers.Integral):
        raise ConfigError(f"periods: expected an integer, got {periods!r:.60}")
    if periods < 1:
        raise ConfigError(f"periods must be >= 1, got {periods}")
    return int(periods)


def checked_step(step, drive) -> float:
    """A given time step: > 0 and at most 1/MIN_STEPS_PER_PATTERN_GIVEN of the drive pattern
    (the lower end is bounded by the step count, see :data:`stickslip.limits.STEPS`)."""
    longest = drive.pattern_duration / MIN_STEPS_PER_PATTERN_GIVEN
    step = positive(step, "step")
    if step > longest:
        raise ConfigError(f"step: {step:.3g} s is longer than 1/{MIN_STEPS_PER_PATTERN_GIVEN} of "
                          f"the {drive.pattern_duration:.3g} s drive pattern ({longest:.3g} s)")
    return step


def compile_motor(motor: Motor, periods: int, step: float | None = None,
                  start: RunState | None = None,
                  tolerance: float | None = None) -> CompiledMotor:
    """Arrays for the kernel: ``periods`` drive periods, from rest or from ``start``.

    ``tolerance`` (relative local error of the contact forces per step, see
    :data:`DEFAULT_TOLERANCE`): the error-controlled kernel, on base steps of
    :func:`longest_step` halved where the error estimate asks. ``step``: that fixed step, halved
    only where the contact solve does not converge. Neither: the fixed automatic step of the
    fixed-step kernel (:func:`stickslip.kernel.integrator.integrate`).

    The small dense algebra (matrix exponentials, eigenvalues) runs on one BLAS thread
    (:mod:`stickslip.threads`)."""
    with one_blas_thread():
        return _compile_motor(motor, periods, step, start, tolerance)


def _compile_motor(motor: Motor, periods: int, step: float | None, start: RunState | None,
                   tolerance: float | None = None) -> CompiledMotor:
    expect(motor, Motor, "motor")
    periods = checked_periods(periods)
    if step is not None and tolerance is not None:
        raise ConfigError("give a step or a tolerance, not both")
    if step is not None:
        checked_step(step, motor.drive)
    if tolerance is not None:
        tolerance = checked_tolerance(tolerance)
    check_amplifier(motor)
    part = linear_part(motor)
    start_voltage = 0.0
    if start is not None:
        if tuple(start.state_names) != tuple(part.state_names):
            raise ConfigError(
                f"{motor.name}: cannot continue a run whose states are "
                f"{', '.join(start.state_names)} with one whose states are "
                f"{', '.join(part.state_names)}")
        if start.contacts[0].shape[1] != part.law_ids.size:
            raise ConfigError(f"{motor.name}: cannot continue a run with "
                              f"{start.contacts[0].shape[1]} contacts on {part.law_ids.size}")
        part.initial_state = np.array(start.state, dtype=float)
        start_voltage = float(start.voltage)
    automatic = automatic_step(motor, part)
    if tolerance is not None:
        h_target = longest_step(motor, part)
        levels = step_levels(h_target, automatic / FINEST_PER_CONTACT_STEP)
    else:
        h_target = automatic if step is None else step
        levels = FIXED_STEP_LEVELS
    corners = input_corners(motor, start_voltage)
    grid = time_grid(motor.drive, periods, h_target, corners)
    ladder = step is not None or tolerance is not None
    # The error-controlled kernel holds the inputs quadratic over a step: it needs them at the
    # midpoints of the steps too (exact for the parabolic x² and the slew ramps).
    sampled = _with_midpoints(grid) if ladder else grid
    command, voltage = drive_voltage(motor, sampled, start_voltage)
    actuator = motor.actuator
    piezo_force = actuator.piezo_force(voltage, motor.drive.amplitude)
    offset = 0.0 if start is None else float(start.time)  # a time-varying load runs on
    external = (motor.slider.load.external_force(sampled.time + offset)
                if part.B_external is not None else None)
    inputs_midpoints = voltage_midpoints = None
    if ladder:
        voltage_midpoints = voltage[1::2]
        inputs_midpoints = (piezo_force[:, None] if external is None
                            else np.column_stack([piezo_force, external]))
        command, voltage, piezo_force = command[::2], voltage[::2], piezo_force[::2]
        external = None if external is None else external[::2]
        matrices = ()
        # The presliding step runs under error control only: a given step holds the force.
        stacked = discretise_levels(part, grid.h_values, levels) + (
            discretise_presliding_levels(part, grid.h_values, levels) if tolerance is not None
            else _NO_PRESLIDING)
    else:
        matrices = discretise_steps(part, grid.h_values)
        stacked = None
    return CompiledMotor(motor, part, grid, command, voltage, piezo_force, matrices, external,
                         start, stacked, inputs_midpoints,
                         float("inf") if tolerance is None else tolerance,
                         error_weights(motor, part, h_target), voltage_midpoints,
                         kinks=(segment_starts(motor.drive, periods, h_target, corners)
                                if tolerance is not None else None))


def _with_midpoints(grid: TimeGrid) -> TimeGrid:
    """The grid with the midpoint of every step added (twice the steps, the same period)."""
    middle = 0.5 * (grid.time[:-1] + grid.time[1:])
    time = np.empty(2 * grid.time.size - 1)
    time[0::2], time[1::2] = grid.time, middle
    return TimeGrid(time, np.repeat(grid.step_set, 2), grid.h_values / 2,
                    2 * grid.steps_per_period)

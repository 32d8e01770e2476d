"""Exact linear propagation + implicit contact forces: the compiled time stepper.

Over a step of length h the linear part (structure + slider) is propagated exactly, with the piezo
force linear in time between its step-end values (first-order hold):

    x1 = Φ x0 + Γp0·Fp0 + Γp1·(Fp1 - Fp0) + Γc0·F0 + Γc_hold·(F1 - F0) + Γe

The driving inputs Fp are the piezo force and, when the slider has a time-varying external load,
that force too (one column of Γp0/Γp1 each; ``integrate`` takes a single input as a vector).

where Γc_hold is Γc1 for a contact force held first-order and Γc0 for one held zero-order (see
compile.discretise). Only the contact forces F1 are unknown; each contact's relative velocity at
the end of the step is affine in them, so each contact solves one scalar implicit equation
(friction.laws.contact_step). Several contacts (e.g. drive contact + guidance friction, or the
normal contact of the impact mode) are coupled by Gauss-Seidel sweeps. The tests measure the
scheme's error against an adaptive reference (stickslip.reference) and under step halving.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..friction import laws
from ..friction.laws import (COULOMB, END_STOP, N_PARAMETERS, NORMAL_CONTACT, STUCK_VELOCITY,
                             THRUST_COUPLING, bristle_friction, bristle_rate, contact_step)
from .cache import drop_stale_cache

drop_stale_cache(__file__, laws.__file__)

OK, NON_FINITE, CONTACT_DIVERGED = 0, 1, 2
_SWEEPS = 50


@njit(cache=True, inline="always")
def _row_dot(rows, j, x):
    """rows[j] · x without taking the row as an array (see :func:`_parameters`)."""
    total = 0.0
    for i in range(x.size):
        total += rows[j, i] * x[i]
    return total


@njit(cache=True, inline="always")
def _store(out, row, values):
    """out[row] = values, element by element (no row view, see :func:`_parameters`).

    For the records before and after the step loop only: called under the loop's record
    branch, its array arguments were still reference-counted there (12 % of the
    error-controlled kernel's time on SPA35XS, perf), so the step loops write their records
    element by element in place."""
    for i in range(values.size):
        out[row, i] = values[i]


assert N_PARAMETERS == 10  # the tuple of _parameters
_NO_PARAMETERS = (0.0,) * N_PARAMETERS


@njit(cache=True, inline="always")
def _parameters(params, j):
    """Contact ``j``'s parameter row as a tuple of scalars, not as an array.

    Every array a compiled loop makes (a row view such as params[j]) or hands to an inlined
    function (each array argument) has its reference count changed atomically where it is
    made and where it is dropped: on SPA35XS those increments and decrements took 41-45 % of
    the stepper's time (perf, both kernels). The hot loops therefore pass scalars and tuples."""
    return (params[j, 0], params[j, 1], params[j, 2], params[j, 3], params[j, 4], params[j, 5],
            params[j, 6], params[j, 7], params[j, 8], params[j, 9])


# Reassociation and fused multiply-adds vectorise the small matrix products; no flag assumes
# finite values, so the non-finite check below still holds.
KERNEL_FASTMATH = {"contract", "reassoc", "nsz", "arcp"}


@njit(cache=True, inline="always")
def normal_scale(p, forces, j, source, nominal):
    """Present normal force of contact ``j`` over its nominal one: the force of its normal
    source (the normal contact of contact separation) or the nominal, plus the thrust-axis
    offset's κ·F_j (slot THRUST_COUPLING: the moment of the friction force F_j off the thrust
    axis presses or lifts the pin, §3.1.1.4, Fig.3.5). F_j is the solve's latest iterate: with
    κ != 0 the Gauss-Seidel sweeps iterate it to the fixed point F = F(F_N0 + κ·F)."""
    coupling = p[THRUST_COUPLING]
    if source < 0:  # constant nominal normal force (0 for a contact that has none, a stop)
        return 1.0 if coupling == 0.0 else 1.0 + coupling * forces[j] / nominal
    return (forces[source] + coupling * forces[j]) / nominal


# Steps between two writes of the steps done (``done[0]``), which a progress bar reads from
# another thread while the stepper runs without the GIL.
PROGRESS_EVERY = 4096


@njit(cache=True, fastmath=KERNEL_FASTMATH, nogil=True, inline="always")
def _contact_forces(G_hold, gains, gains_x, Cv, Cx, xp, h, law_ids, params, normal_force,
                    normal_source, velocity, z, force, guess, stuck, new_force, new_z,
                    new_stuck):
    """The contact forces at the end of a step: each contact's law solved implicitly for its
    own force (friction.laws.contact_step), Gauss-Seidel sweeps between contacts (and on one
    contact whose normal force follows its own friction force, a thrust-axis offset).

    ``xp``: the state (its first n entries) at the end of the step with every contact force held
    at its start value ``force``; ``G_hold`` (n, nc): the state's response to a change of each
    end force, ``gains`` / ``gains_x`` that of each contact's relative velocity / displacement to
    its own force; ``guess``: each force's extrapolation (the implicit solve's start). The normal
    force of a contact is :func:`normal_scale` of its nominal one. Writes ``new_force``,
    ``new_z``, ``new_stuck``; returns OK, CONTACT_DIVERGED or NON_FINITE.
    """
    n = G_hold.shape[0]  # xp may hold more than the state (_run_levels)
    nc = law_ids.size
    coupled = False  # a thrust-axis offset makes one contact's solve a fixed point too
    for j in range(nc):
        new_force[j] = force[j]
        coupled = coupled or params[j, THRUST_COUPLING] != 0.0
    for sweep in range(_SWEEPS):
        change = 0.0
        for j in range(nc):
            v_pred = 0.0
            x_pred = 0.0
            for i in range(n):
                shift = xp[i]
                for m in range(nc):
                    if m != j:
                        shift += G_hold[i, m] * (new_force[m] - force[m])
                v_pred += Cv[j, i] * shift
                x_pred += Cx[j, i] * shift
            p = _parameters(params, j)
            scale = normal_scale(p, new_force, j, normal_source[j], normal_force[j])
            f1, z1, v1, st1, converged = contact_step(
                law_ids[j], p, normal_force[j], scale, h, velocity[j], v_pred, gains[j],
                x_pred, gains_x[j], z[j], force[j], guess[j], stuck[j])
            if not converged:
                return CONTACT_DIVERGED if np.isfinite(v_pred) else NON_FINITE
            change = max(change, abs(f1 - new_force[j]))
            new_force[j] = f1
            new_z[j] = z1
            new_stuck[j] = st1
        if nc == 1 and not coupled:
            break
        largest = 0.0
        for j in range(nc):
            largest = max(largest, abs(new_force[j]))
        if change <= 1e-12 * (1.0 + largest):
            break
    return OK


@njit(cache=True, fastmath=KERNEL_FASTMATH, nogil=True, inline="always")
def _single_contact(law, p, normal_force, h, v0, v_pred, gain, x_pred, gain_x, z0, force0,
                    guess0, stuck0):
    """:func:`_contact_forces` of a motor with one contact at a constant normal force (no
    sweeps): (status, F1, z1, stuck1). Scalars and a parameter tuple only, so the steppers call
    it without the reference counting of _contact_forces' array arguments (see
    :func:`_parameters`): 2-2.4x faster steps on SPA35XS, the same numbers."""
    f1, z1, _, st1, converged = contact_step(law, p, normal_force, 1.0, h, v0, v_pred, gain,
                                             x_pred, gain_x, z0, force0, guess0, stuck0)
    if converged:
        return OK, f1, z1, st1
    return (CONTACT_DIVERGED if np.isfinite(v_pred) else NON_FINITE), f1, z1, st1


_MAX_DRIFT_ITERATIONS = 20


@njit(cache=True, fastmath=KERNEL_FASTMATH, nogil=True, inline="always")
def _drift_solve(law, p, normal_force, w0, guess, v_pred, gain_v, z_pred, gain_z):
    """The presliding step's contact solve: the end drift w1 = rate(z1, v1)·z1 (Eq.5.2's
    σ0|v|z/g(v)) with v1 and z1 linear in w1 (v_pred + gain_v·(w1 - w0), z_pred +
    gain_z·(w1 - w0)). Newton from ``guess`` to a thousandth of the Stribeck velocity, the last
    correction applied to v1 and z1 on the linearisation. Returns (converged, w1, v1, z1, rate1).
    """
    w = guess
    tolerance = 1e-3 * p[5]
    v = v_pred
    z = z_pred
    rate = 0.0
    for _ in range(_MAX_DRIFT_ITERATIONS):
        v = v_pred + gain_v * (w - w0)
        z = z_pred + gain_z * (w - w0)
        rate, rate_slope = bristle_rate(law, p, normal_force, z, v)
        residual = w - rate * z
        derivative = 1.0 - rate_slope * gain_v * z - rate * gain_z
        if not derivative > 0.1:  # the drift is not slow over this step: the step is halved
            return False, w, v, z, rate
        step = -residual / derivative
        w += step
        if abs(step) <= tolerance:
            return True, w, v + gain_v * step, z + gain_z * step, rate
    return False, w, v, z, rate


@njit(cache=True, fastmath=KERNEL_FASTMATH, nogil=True)
def _run(step_set, n_steps, h_values, Phi, Gp0, Gp1, Gc0, G_hold, Ge, Cv, Cx, piezo, x0,
         law_ids, params, normal_force, normal_source, stride, x_out, force_out, z_out,
         contact_state, stuck_state, x_end, done):
    """Integrate ``n_steps`` steps; store every ``stride``-th state. Returns (status, step).

    ``contact_state`` (4, nc) holds each contact's force, its two previous values (the guess of
    the implicit solve) and its friction state z; ``stuck_state`` (nc,) whether it sticks. They
    are read as the state at the start and, after a run that succeeds, hold the final state: a
    run continues from where the last one ended (no restart transient); ``x_end`` gets the
    final state whatever the stride. ``done[0]`` holds the steps integrated so far (every
    PROGRESS_EVERY steps, and at the end).
    """
    n = x0.size
    nc = law_ids.size
    n_inputs = piezo.shape[1]
    x = x0.copy()
    xp = np.empty(n)
    force = contact_state[0].copy()
    previous_force = contact_state[1].copy()
    older_force = contact_state[2].copy()
    z = contact_state[3].copy()
    stuck = stuck_state.copy()
    velocity = np.zeros(nc)
    new_force = np.zeros(nc)
    new_z = np.zeros(nc)
    new_stuck = np.ones(nc, dtype=np.bool_)
    guess = np.zeros(nc)
    # Sensitivity of each contact's relative velocity/displacement to its own force, per set.
    gains = np.zeros((h_values.size, nc))
    gains_x = np.zeros((h_values.size, nc))
    for s in range(h_values.size):
        for j in range(nc):
            for i in range(n):
                gains[s, j] += Cv[j, i] * G_hold[s, i, j]
                gains_x[s, j] += Cx[j, i] * G_hold[s, i, j]
    single = nc == 1 and normal_source[0] < 0 and params[0, THRUST_COUPLING] == 0.0
    p0 = _parameters(params, 0) if nc > 0 else _NO_PARAMETERS
    held_set = -1
    G_hold_s = np.empty((n, nc))
    gains_s = np.empty(nc)
    gains_x_s = np.empty(nc)
    for j in range(nc):
        velocity[j] = _row_dot(Cv, j, x)
    _store(x_out, 0, x)
    _store(force_out, 0, force)
    _store(z_out, 0, z)
    record = 1
    for k in range(n_steps):
        s = step_set[k]
        h = h_values[s]
        for i in range(n):
            acc = Ge[s, i]
            for q in range(n_inputs):
                acc += Gp0[s, i, q] * piezo[k, q] + Gp1[s, i, q] * (piezo[k + 1, q] - piezo[k, q])
            for m in range(n):
                acc += Phi[s, i, m] * x[m]
            for j in range(nc):
                acc += Gc0[s, i, j] * force[j]
            xp[i] = acc
        for j in range(nc):  # quadratic extrapolation over equal steps
            guess[j] = 3.0 * (force[j] - previous_force[j]) + older_force[j]
        if s != held_set:  # the set's hold matrices, copied where the set changes (no views)
            held_set = s
            for j in range(nc):
                gains_s[j] = gains[s, j]
                gains_x_s[j] = gains_x[s, j]
                for i in range(n):
                    G_hold_s[i, j] = G_hold[s, i, j]
        if single:
            status, new_force[0], new_z[0], new_stuck[0] = _single_contact(
                law_ids[0], p0, normal_force[0], h, velocity[0], _row_dot(Cv, 0, xp), gains_s[0],
                _row_dot(Cx, 0, xp), gains_x_s[0], z[0], force[0], guess[0], stuck[0])
        else:
            status = _contact_forces(G_hold_s, gains_s, gains_x_s, Cv, Cx, xp, h, law_ids,
                                     params, normal_force, normal_source, velocity, z, force,
                                     guess, stuck, new_force, new_z, new_stuck)
        if status != OK:
            return status, k
        for i in range(n):
            acc = xp[i]
            for j in range(nc):
                acc += G_hold[s, i, j] * (new_force[j] - force[j])
            x[i] = acc
        finite = True
        for i in range(n):
            if not np.isfinite(x[i]):
                finite = False
        if not finite:
            return NON_FINITE, k
        for j in range(nc):
            older_force[j] = previous_force[j]
            previous_force[j] = force[j]
            force[j] = new_force[j]
            z[j] = new_z[j]
            stuck[j] = new_stuck[j]
            velocity[j] = _row_dot(Cv, j, x)
        if (k + 1) % stride == 0:  # written out, not _store (reference counting)
            for i in range(n):
                x_out[record, i] = x[i]
            for j in range(nc):
                force_out[record, j] = force[j]
                z_out[record, j] = z[j]
            record += 1
        if (k + 1) % PROGRESS_EVERY == 0:
            done[0] = k + 1
    done[0] = n_steps
    contact_state[0] = force
    contact_state[1] = previous_force
    contact_state[2] = older_force
    contact_state[3] = z
    stuck_state[:] = stuck
    x_end[:] = x
    return OK, n_steps


# Rows of the contact state the error-controlled kernel keeps beyond the four of ``_run``: the
# two previous step lengths (the force extrapolation's and the error estimate's nodes) and the
# level last used; the bristle drift w at the last two step ends (the presliding step's hold).
STEP_PREVIOUS, STEP_OLDER, LEVEL, DRIFT, DRIFT_PREVIOUS = 4, 5, 6, 7, 8
CONTACT_STATE_ROWS = 9
# The presliding step (compile.presliding_part: the bristle spring inside the linear part, only
# the drift w = rate·z held) is taken where the drift is slow over the step, rate·h below this
# at both ends; elsewhere the bristle force is held, and the bristle update relaxes z exactly
# over a slip's fast drift. 0.1, 0.5 and 2 took about as many solves on SPA35XS.
PRESLIDING_RATE_STEP = 0.5
BUFFER_FULL = 3
# An error estimate (per unit base step, O(h²)) below this fraction of the tolerance lets the
# next step double: the doubled one then stays within the tolerance (4x the estimate) with a
# margin. With the corner hold, 0.15 took 7 % fewer solves than 0.1 on SPA35XS (20 periods,
# tolerance 3e-4: 2834 against 3039, error 7.3e-4 against 9.7e-4) and its errors fall with the
# tolerance on the five one-contact presets; at 0.2 and 0.25 they do not on LSPA35XS and
# SPA30uXS (4 periods, tolerances 3e-4...1e-5).
COARSEN_BELOW = 0.15


@njit(cache=True, fastmath=KERNEL_FASTMATH, nogil=True, inline="always")
def _extrapolation_weights(h, h1, h2):
    """Weights of the forces at 0, -h1, -h1-h2 in their quadratic extrapolation to +h (a node
    with a zero step is missing: linear, then constant)."""
    if h1 <= 0.0:
        return 1.0, 0.0, 0.0
    if h2 <= 0.0:
        return 1.0 + h / h1, -h / h1, 0.0
    h12 = h1 + h2
    return (h + h1) * (h + h12) / (h1 * h12), -h * (h + h12) / (h1 * h2), h * (h + h1) / (h12 * h2)


@njit(cache=True, fastmath=KERNEL_FASTMATH, nogil=True, inline="always")
def _retry_weights(h, h1):
    """Weights of the forces at 0, -h1 and at 2h (the end of a rejected step) in their quadratic
    interpolation to +h, the end of its half (without a previous step: linear in 0 and 2h)."""
    if h1 <= 0.0:
        return 0.5, 0.0, 0.5
    return (h + h1) / (2.0 * h1), -h * h / (h1 * (h1 + 2.0 * h)), (h + h1) / (2.0 * (h1 + 2.0 * h))


@njit(cache=True, fastmath=KERNEL_FASTMATH, nogil=True, inline="always")
def _backward_slope(f0, f1, f2, h1, h2):
    """dF/dt at the last step end from the end values at 0, -h1, -h1-h2 (the derivative of
    their parabola; without the older node the chord's slope)."""
    s1 = (f0 - f1) / h1
    if h2 <= 0.0:
        return s1
    return s1 + h1 * (s1 - (f1 - f2) / h2) / (h1 + h2)


@njit(cache=True, fastmath=KERNEL_FASTMATH, nogil=True, inline="always")
def _hold_defect(law, f_new, f0, ratio, history):
    """The coefficient of a contact's hold-error column (compile.discretise_levels' Γerr): the
    departure of the force from the hold over the step just taken (F0 at 0 -> F_new at h).

    A force held linear (bristle laws) departs from its chord by F''·s(s - h)/2: the coefficient
    is F''h²/2 with F'' the second divided difference through the end values at -h1, 0, h. A
    force held constant at its end value (Coulomb, normal contact, end stop) departs from it by
    F'·(s - h): the coefficient is the force's change over the step. With ``ratio`` = h/(h + h1)
    and ``older`` = h²/(h1·(h + h1)) (0 without history: no curvature to measure yet) that is
    (F_new - F0)·ratio - history with ``history`` = (F0 - F1)·older. On the first substep after
    an input corner the parabola is the one through F0 and F_new with the slope F'(0) of the
    forces before it (:func:`_backward_slope`): ``ratio`` 1 and ``history`` h·F'(0)."""
    if law == COULOMB or law == NORMAL_CONTACT or law == END_STOP:
        return f_new - f0
    return (f_new - f0) * ratio - history


@njit(cache=True, fastmath=KERNEL_FASTMATH, nogil=True)
def _prediction_matrix(Phi, G0, G_err, Gp0, Gp1, Gp2, Ge, outputs):
    """P = [Φ Γ0 Γerr Γp0 Γp1 Γp2 Γe] per set and level, a contiguous row for each state, then
    one row of outputs·P for each row of ``outputs`` (a contact's relative velocity or
    displacement): the step's prediction is P·y with y = [state, held inputs at their start
    values, older hold terms, input terms, 1] (see _run_levels)."""
    sets, levels, n = Phi.shape[0], Phi.shape[1], Phi.shape[2]
    nc = G0.shape[3]
    n_inputs = Gp0.shape[3]
    width = n + 2 * nc + 3 * n_inputs + 1
    P = np.zeros((sets, levels, n + outputs.shape[0], width))
    for s in range(sets):
        for l in range(levels):
            for i in range(n):
                for m in range(n):
                    P[s, l, i, m] = Phi[s, l, i, m]
                for j in range(nc):
                    P[s, l, i, n + j] = G0[s, l, i, j]
                    P[s, l, i, n + nc + j] = G_err[s, l, i, j]
                for q in range(n_inputs):
                    P[s, l, i, n + 2 * nc + q] = Gp0[s, l, i, q]
                    P[s, l, i, n + 2 * nc + n_inputs + q] = Gp1[s, l, i, q]
                    P[s, l, i, n + 2 * nc + 2 * n_inputs + q] = Gp2[s, l, i, q]
                P[s, l, i, width - 1] = Ge[s, l, i]
            for r in range(outputs.shape[0]):
                for i in range(n):
                    for m in range(width):
                        P[s, l, n + r, m] += outputs[r, i] * P[s, l, i, m]
    return P


@njit(cache=True, fastmath=KERNEL_FASTMATH, nogil=True)
def _run_levels(step_set, h_values, base_time, P, G_hold, G_err, P_k, Gw_hold, Gw_err, Cv, Cx,
                inputs, x0,
                law_ids, params, normal_force, normal_source, weights, tolerance,
                record_substeps, stride, period_steps, t_out, x_out, force_out, z_out,
                contact_state, stuck_state, x_end, done, kinks):
    """Integrate the base steps of ``step_set``, each in substeps of 2^-l of it (l < levels).

    Error control (``tolerance`` finite), an embedded estimate at no extra solve: the step's
    local error is the response Γerr·D of the state to the departure D of each contact force
    from its hold over the step (:func:`_hold_defect`: the force's curvature through the last
    three step ends for a force held linear, its change for one held constant). A bristle force
    is then held on that parabola (third order) and D estimates the error of its linear hold
    (local extrapolation: the error stays below the estimate and falls with it). Its weighted
    size max_i weights_i·|Δx_i| per unit base step (the fraction d of it) above ``tolerance``
    rejects the step, which is halved and taken again; below COARSEN_BELOW·tolerance the next
    step doubles (at a boundary of the doubled step). Where the motor sticks the forces follow
    the smooth drive and the steps grow to the base step; they shrink around slip and the
    transitions. ``tolerance`` inf: single substeps at the level-0 step, halved only where the
    contact solve does not converge (as is any substep, down to the finest level). The inputs
    are held quadratic over a base step through their samples at its start, middle and end
    (``inputs`` rows 2k, 2k+1, 2k+2). ``kinks[k]`` != 0: base step k starts where an input may
    have a kink (a breakpoint of the drive, a slew corner). The contact force then keeps its
    slope there, but its curvature jumps with the input's slope: a parabola through the force
    before the corner would see only h/(h + h1) of the new curvature, in its hold and in the
    estimate. The first substep after a corner therefore holds the force (and the drift) on the
    parabola through its two ends with the slope the forces before the corner give at it.
    ``record_substeps``: store every ``stride``-th substep and each end of ``period_steps`` base
    steps; else every ``stride``-th base step's end.
    ``done[0]``: the base steps done (progress); ``done[1]``, where ``done`` has it: the
    substeps rejected by the error estimate or a contact solve that did not converge.
    Returns (status, base step, records).
    """
    n = x0.size
    nc = law_ids.size
    n_inputs = inputs.shape[1]
    levels = G_hold.shape[1]
    finest = levels - 1
    units = 1 << finest
    n_steps = step_set.size
    capacity = t_out.size
    controlled = np.isfinite(tolerance)
    count_rejected = done.size > 1
    x = x0.copy()
    forces = contact_state[:3].copy()  # the forces at the last three step ends
    force_now = forces[0].copy()  # forces[0] as its own array (the contact solve's)
    single = nc == 1 and normal_source[0] < 0 and params[0, THRUST_COUPLING] == 0.0
    p0 = _parameters(params, 0) if nc > 0 else _NO_PARAMETERS
    h1 = contact_state[STEP_PREVIOUS, 0]  # the two previous step lengths
    h2 = contact_state[STEP_OLDER, 0]
    z = contact_state[3].copy()
    stuck = stuck_state.copy()
    level = min(max(int(contact_state[LEVEL, 0]), 0), finest)
    if controlled and h1 <= 0.0:
        # A run from rest has no force history to estimate its error from (_hold_defect): it
        # starts at the finest step and coarsens as the estimate allows.
        level = finest
    xp = np.zeros(n + 2 * nc)  # the state, then each contact's v_pred, then its x_pred
    x_new = np.empty(n)
    velocity = np.zeros(nc)
    new_force = np.zeros(nc)
    new_z = np.zeros(nc)
    new_stuck = np.ones(nc, dtype=np.bool_)
    guess = np.zeros(nc)
    defect = np.zeros(nc)
    history = np.zeros(nc)
    weighted = np.flatnonzero(weights)  # the states the estimate measures (compile.error_weights)
    a = np.empty(n_inputs)
    b = np.empty(n_inputs)
    c = np.empty(n_inputs)
    gains = np.zeros((h_values.size, levels, nc))
    gains_x = np.zeros((h_values.size, levels, nc))
    gains_err = np.zeros((h_values.size, levels, nc))
    gains_x_err = np.zeros((h_values.size, levels, nc))
    for s in range(h_values.size):
        for l in range(levels):
            for j in range(nc):
                for i in range(n):
                    gains[s, l, j] += Cv[j, i] * G_hold[s, l, i, j]
                    gains_x[s, l, j] += Cx[j, i] * G_hold[s, l, i, j]
                    gains_err[s, l, j] += Cv[j, i] * G_err[s, l, i, j]
                    gains_x_err[s, l, j] += Cx[j, i] * G_err[s, l, i, j]
    smooth = np.zeros(nc)  # 1: a force held linear, which a third-order hold may refine
    for j in range(nc):
        smooth[j] = 0.0 if (law_ids[j] == COULOMB or law_ids[j] == NORMAL_CONTACT
                            or law_ids[j] == END_STOP) else 1.0
    # The step's prediction is the product P·y (prediction_matrices), y = [x, F0, older terms,
    # input terms, 1].
    width = P.shape[3]
    # The rows the contact solve reads: a single contact its v_pred (and x_pred for a normal
    # contact or a stop), several contacts only the state (_contact_forces sums their shifts).
    predicted_rows = n
    if single:
        predicted_rows = n + 2 * nc if (law_ids[0] == NORMAL_CONTACT
                                        or law_ids[0] == END_STOP) else n + nc
    y = np.empty(width)  # y[:n] is x
    y[:n] = x
    y[width - 1] = 1.0
    # The presliding step (compile.presliding_part): the state [x, z] propagated with the bristle
    # spring inside, the drift w held (linear, under error control its parabola); its product
    # P_k·y_k with y_k = [x, z, w0, older drift term, input terms, 1], one more row for C_v.
    presliding = controlled and single and P_k.shape[0] > 0
    nk = n + 1
    width_k = nk + 2 + 3 * n_inputs + 1
    drift_gain = np.zeros((P_k.shape[0], levels))
    drift_gain_err = np.zeros((P_k.shape[0], levels))
    for s in range(P_k.shape[0]):
        for l in range(levels):
            for i in range(n):
                drift_gain[s, l] += Cv[0, i] * Gw_hold[s, l, i, 0]
                drift_gain_err[s, l] += Cv[0, i] * Gw_err[s, l, i, 0]
    y_k = np.zeros(width_k)
    y_k[width_k - 1] = 1.0
    G_drift = np.empty(nk)
    drift_gain_eff = 0.0
    # The drift at the last two step ends and its rate (contact_state rows DRIFT...; from the
    # bristle state where the run has no step history).
    drift = contact_state[DRIFT, 0] if nc > 0 else 0.0
    drift_previous = contact_state[DRIFT_PREVIOUS, 0] if nc > 0 else 0.0
    drift_rate = 0.0
    use_presliding = converged = False
    hold_force = False  # this substep holds the force (a presliding attempt handed it back)
    drift_new = v_new = z_new = rate_new = 0.0
    if presliding:
        drift_rate = bristle_rate(law_ids[0], p0, normal_force[0], z[0], _row_dot(Cv, 0, x))[0]
        if h1 <= 0.0:
            drift = drift_previous = drift_rate * z[0]
    G_eff = np.empty((n, nc))
    held_set, held_level, held_h1, held_h2, held_corner = -1, -1, -1.0, -1.0, False
    drift_history = 0.0
    ratio = older = w0 = w1 = w2 = 0.0
    retry = False  # the step is the half of a rejected one whose solve converged
    gain_eff = np.empty(nc)
    gain_x_eff = np.empty(nc)
    for j in range(nc):
        velocity[j] = _row_dot(Cv, j, x)
    t_out[0] = base_time[0]
    _store(x_out, 0, x)
    _store(force_out, 0, force_now)
    _store(z_out, 0, z)
    record = 1
    accepted = 0
    for k in range(n_steps):
        s = step_set[k]
        H = h_values[s]
        for q in range(n_inputs):  # u(τ) = a + b·τ + c·τ² through the three samples
            u0 = inputs[2 * k, q]
            um = inputs[2 * k + 1, q]
            u1 = inputs[2 * k + 2, q]
            a[q] = u0
            b[q] = -3.0 * u0 + 4.0 * um - u1
            c[q] = 2.0 * u0 - 4.0 * um + 2.0 * u1
        position = 0
        while position < units:
            size = 1 << (finest - level)
            tau = position / units
            d = size / units
            h = H / (1 << level)
            at_corner = controlled and kinks[k] != 0 and position == 0 and h1 > 0.0
            # Under error control a force held linear gets a third-order hold: its parabola
            # through the last two step ends and the new one, i.e. the linear hold plus
            # Γerr·D(F1) with D linear in F1 (_hold_defect): weight r = h/(h + h1) on F1 - F0,
            # the older change F0 - F-1 known. Solved implicitly with the contact.
            if (s != held_set or level != held_level or h1 != held_h1 or h2 != held_h2
                    or at_corner != held_corner):
                # The step's coefficients, recomputed only where the steps change (1-2 %)
                held_set, held_level, held_h1, held_h2, held_corner = s, level, h1, h2, at_corner
                ratio = 0.0
                older = 0.0
                if at_corner:
                    ratio = 1.0
                elif controlled and h1 > 0.0:
                    ratio = h / (h + h1)
                    older = h * h / (h1 * (h + h1))
                w0, w1, w2 = _extrapolation_weights(h, h1, h2)
                for j in range(nc):
                    w = ratio * smooth[j]
                    gain_eff[j] = gains[s, level, j] + w * gains_err[s, level, j]
                    gain_x_eff[j] = gains_x[s, level, j] + w * gains_x_err[s, level, j]
                    for i in range(n):
                        G_eff[i, j] = G_hold[s, level, i, j] + w * G_err[s, level, i, j]
                if presliding:  # the drift held on its parabola likewise
                    drift_gain_eff = drift_gain[s, level] + ratio * drift_gain_err[s, level]
                    for i in range(nk):
                        G_drift[i] = Gw_hold[s, level, i, 0] + ratio * Gw_err[s, level, i, 0]
            # The hold's known part: the older change, or after an input corner h·F'(0) (the
            # drift's slope from its last two values, the only ones kept).
            if at_corner:
                for j in range(nc):
                    history[j] = h * _backward_slope(forces[0, j], forces[1, j], forces[2, j],
                                                     h1, h2)
                drift_history = h * (drift - drift_previous) / h1
            else:
                for j in range(nc):
                    history[j] = older * (forces[0, j] - forces[1, j])
                drift_history = older * (drift - drift_previous)
            use_presliding = (presliding and not hold_force
                              and drift_rate * h < PRESLIDING_RATE_STEP)
            if use_presliding:
                for i in range(n):
                    y_k[i] = x[i]
                y_k[n] = z[0]
                y_k[nk] = drift
                y_k[nk + 1] = -drift_history
                for q in range(n_inputs):
                    y_k[nk + 2 + q] = a[q] + (b[q] + c[q] * tau) * tau
                    y_k[nk + 2 + n_inputs + q] = (b[q] + 2.0 * c[q] * tau) * d
                    y_k[nk + 2 + 2 * n_inputs + q] = c[q] * d * d
                # The relative velocity's row first: where v changes sign even with w held the
                # substep holds F without the state's rows (465 of the 2231 presliding tries on
                # SPA35XS at tolerance 3e-4).
                acc = 0.0
                for m in range(width_k):
                    acc += P_k[s, level, nk, m] * y_k[m]
                xp[nk] = acc
                if acc * velocity[0] < 0.0:
                    hold_force = True
                    continue
                for i in range(nk):
                    acc = 0.0
                    for m in range(width_k):
                        acc += P_k[s, level, i, m] * y_k[m]
                    xp[i] = acc  # xp[n]: z predicted
                drift_guess = drift
                if h1 > 0.0:
                    drift_guess = drift + (drift - drift_previous) * h / h1
                converged, drift_new, v_new, z_new, rate_new = _drift_solve(
                    law_ids[0], p0, normal_force[0], drift, drift_guess, xp[nk], drift_gain_eff,
                    xp[n], G_drift[n])
                if converged and (not rate_new * h < PRESLIDING_RATE_STEP
                                  or v_new * velocity[0] < 0.0):
                    # The drift turns fast within the step, or the relative velocity changes
                    # sign, where w = σ0|v|z/g has a kink its hold cannot follow (the bristle
                    # ringing shows in w rectified): the substep is taken again holding F.
                    hold_force = True
                    continue
                status = OK if converged else (CONTACT_DIVERGED if np.isfinite(xp[nk])
                                               else NON_FINITE)
                new_force[0] = bristle_friction(p0, z_new, v_new - drift_new, v_new)
                new_z[0] = z_new
                new_stuck[0] = abs(v_new) < STUCK_VELOCITY
                error = 0.0
                if status == OK:
                    # The estimate: the larger of the drift's hold defect and the force's (the
                    # hold this step replaces), whose curvature sees the bristle ringing the
                    # drift shows only rectified; both through their exact response columns.
                    drift_defect = _hold_defect(law_ids[0], drift_new, drift, ratio,
                                                drift_history)
                    force_defect = _hold_defect(law_ids[0], new_force[0], forces[0, 0], ratio,
                                                history[0])
                    change = drift_new - drift
                    for i in range(n):
                        acc = xp[i] + G_drift[i] * change
                        x_new[i] = acc
                        if not np.isfinite(acc):
                            status = NON_FINITE
                    for r in range(weighted.size):
                        i = weighted[r]
                        error = max(error, weights[i] * abs(Gw_err[s, level, i, 0] * drift_defect),
                                    weights[i] * abs(G_err[s, level, i, 0] * force_defect))
                    error /= d  # per unit base step
            else:
                for j in range(nc):
                    y[n + j] = forces[0, j]
                    y[n + nc + j] = -smooth[j] * history[j]
                for q in range(n_inputs):
                    y[n + 2 * nc + q] = a[q] + (b[q] + c[q] * tau) * tau
                    y[n + 2 * nc + n_inputs + q] = (b[q] + 2.0 * c[q] * tau) * d
                    y[n + 2 * nc + 2 * n_inputs + q] = c[q] * d * d
                for i in range(predicted_rows):
                    acc = 0.0
                    for m in range(width):
                        acc += P[s, level, i, m] * y[m]
                    xp[i] = acc
                if retry:
                    # The rejected attempt's end force (at 2h) interpolated with the last two step
                    # ends: a closer start for its half than the extrapolation from them.
                    r0, r1, r2 = _retry_weights(h, h1)
                    for j in range(nc):
                        guess[j] = r0 * forces[0, j] + r1 * forces[1, j] + r2 * new_force[j]
                else:
                    for j in range(nc):
                        guess[j] = w0 * forces[0, j] + w1 * forces[1, j] + w2 * forces[2, j]
                if single:
                    status, new_force[0], new_z[0], new_stuck[0] = _single_contact(
                        law_ids[0], p0, normal_force[0], h, velocity[0], xp[n],
                        gain_eff[0], xp[n + nc], gain_x_eff[0], z[0], force_now[0],
                        guess[0], stuck[0])
                else:
                    status = _contact_forces(G_eff, gain_eff, gain_x_eff, Cv, Cx, xp, h, law_ids,
                                             params, normal_force, normal_source, velocity, z,
                                             force_now, guess, stuck, new_force, new_z, new_stuck)
                error = 0.0
                if status == OK:
                    for j in range(nc):
                        defect[j] = _hold_defect(law_ids[j], new_force[j], forces[0, j], ratio,
                                                 history[j]) if controlled else 0.0
                    for i in range(n):
                        acc = xp[i]
                        for j in range(nc):
                            acc += G_eff[i, j] * (new_force[j] - forces[0, j])
                        x_new[i] = acc
                        if not np.isfinite(acc):
                            status = NON_FINITE
                    for r in range(weighted.size):
                        i = weighted[r]
                        estimate = 0.0
                        for j in range(nc):
                            estimate += G_err[s, level, i, j] * defect[j]
                        error = max(error, weights[i] * abs(estimate))
                    error /= d  # per unit base step
            retry = status == OK
            if status != OK or error > tolerance:
                if level < finest:
                    level += 1  # halve and take it again
                    if count_rejected:
                        done[1] += 1
                    continue
                if status != OK:
                    return status, k, record
            retry = False
            if use_presliding:
                velocity[0] = v_new
                drift_previous = drift
                drift = drift_new
                drift_rate = rate_new
            elif single:  # Cv·x_new as v_pred + gain·(F1 - F0): one product less on the chain
                velocity[0] = xp[n] + gain_eff[0] * (new_force[0] - forces[0, 0])
                if presliding:
                    drift_rate = bristle_rate(law_ids[0], p0, normal_force[0], new_z[0],
                                              velocity[0])[0]
                    drift_previous = drift
                    drift = drift_rate * new_z[0]
            for j in range(nc):
                forces[2, j] = forces[1, j]
                forces[1, j] = forces[0, j]
                forces[0, j] = new_force[j]
                force_now[j] = new_force[j]
                z[j] = new_z[j]
                stuck[j] = new_stuck[j]
            for i in range(n):  # y's state part is written here, not copied from x (the chain)
                x[i] = x_new[i]
                y[i] = x_new[i]
            if not single:  # the other contacts' forces move each contact's velocity too
                for j in range(nc):
                    velocity[j] = _row_dot(Cv, j, x)
            hold_force = False
            h2 = h1
            h1 = h
            position += size
            accepted += 1
            if level > 0 and error <= COARSEN_BELOW * tolerance and position % (2 * size) == 0:
                level -= 1
            if record_substeps and (accepted % stride == 0 or (
                    position == units and (k + 1) % period_steps == 0)):
                if record >= capacity:
                    return BUFFER_FULL, k, record
                t_out[record] = (base_time[k] + H * tau + h if position < units
                                 else base_time[k + 1])
                for i in range(n):  # written out, not _store (reference counting)
                    x_out[record, i] = x[i]
                for j in range(nc):
                    force_out[record, j] = force_now[j]
                    z_out[record, j] = z[j]
                record += 1
        if not record_substeps and (k + 1) % stride == 0:
            t_out[record] = base_time[k + 1]
            for i in range(n):
                x_out[record, i] = x[i]
            for j in range(nc):
                force_out[record, j] = force_now[j]
                z_out[record, j] = z[j]
            record += 1
        if (k + 1) % PROGRESS_EVERY == 0:
            done[0] = k + 1
    if record_substeps and t_out[record - 1] != base_time[n_steps]:  # the final state
        if record >= capacity:
            return BUFFER_FULL, n_steps, record
        t_out[record] = base_time[n_steps]
        _store(x_out, record, x)
        _store(force_out, record, force_now)
        _store(z_out, record, z)
        record += 1
    done[0] = n_steps
    contact_state[:3] = forces
    contact_state[3] = z
    contact_state[STEP_PREVIOUS] = h1
    contact_state[STEP_OLDER] = h2
    contact_state[LEVEL] = level
    if nc > 0:
        contact_state[DRIFT, 0] = drift
        contact_state[DRIFT_PREVIOUS, 0] = drift_previous
    stuck_state[:] = stuck
    x_end[:] = x
    return OK, n_steps, record


def prediction_matrices(levels, Cv, Cx) -> tuple[np.ndarray, np.ndarray]:
    """The error-controlled kernel's prediction products of a discretisation ``levels``
    (compile.discretise_levels + discretise_presliding_levels), computed once per compiled
    motor (:attr:`stickslip.compile.CompiledMotor.predictions`), not on every run.

    The force-held step's prediction xp = Φx + Γc0·F0 - Γerr·(older term) + Γp0·u + Γp1·u'd +
    Γp2·u''d²/2 + Γe is one product P·y per set and level: P = [Φ Γc0 Γerr Γp0 Γp1 Γp2 Γe], a
    contiguous row each (one loop of n + 2nc + 3·inputs + 1 terms per row instead of six: 6 %
    faster steps on SPA35XS). Its rows n.. are Cv·P and Cx·P: each contact's predicted relative
    velocity and displacement come from y directly, not after xp (a shorter chain from one
    step's solve to the next: 3-5 %). P_k is the presliding step's product on [x, z] with one
    more row for the relative velocity (empty where the presliding step does not apply)."""
    (Phi, Gp0, Gp1, Gp2, Gc0, _, Ge, G_err,
     Phi_k, Gp0_k, Gp1_k, Gp2_k, Gw0, _, Ge_k, Gw_err) = levels
    P = _prediction_matrix(Phi, Gc0, G_err, Gp0, Gp1, Gp2, Ge,
                           np.ascontiguousarray(np.concatenate((Cv, Cx))))
    n, n_inputs = Phi.shape[2], Gp0.shape[3]
    if Phi_k.shape[0] == 0:
        return P, np.zeros((0, Phi.shape[1], n + 2, n + 3 + 3 * n_inputs + 1))
    velocity_k = np.zeros((1, n + 1))  # the relative velocity's row on [x, z]
    velocity_k[0, :n] = Cv[0]
    return P, _prediction_matrix(Phi_k, Gw0, Gw_err, Gp0_k, Gp1_k, Gp2_k, Ge_k, velocity_k)


def integrate_levels(step_set, h_values, base_time, levels, inputs, x0, Cv, Cx, law_ids, params,
                     normal_force, normal_source, weights, tolerance, stride=1,
                     record_substeps=True, period_steps=1, done=None, contact_state=None,
                     kinks=None, predictions=None):
    """Integrate one compiled motor with the error-controlled kernel (see :func:`_run_levels`).

    ``levels``: the stacked (Φ, Γp0, Γp1, Γp2, Γc0, Γc_hold, Γe, Γerr) of
    :func:`stickslip.compile.discretise_levels`; ``inputs`` (2·steps + 1, inputs): the driving
    inputs at the base steps' ends and midpoints; ``tolerance`` inf: no error control (a given
    step, halved only where the contact solve does not converge); ``kinks`` (steps,) the base
    steps that start at an input corner (compile.segment_starts; None: none); ``predictions``
    :func:`prediction_matrices` of ``levels`` (None: computed here). Returns
    (t, x, force, z, status, failed_step, contact_state) with the records' times ``t``.
    """
    n_steps = step_set.size
    done = np.zeros(1, dtype=np.int64) if done is None else done
    if contact_state is None:
        contact_state = initial_contact_state(law_ids.size)
    forces = np.zeros((CONTACT_STATE_ROWS, law_ids.size))
    given = np.asarray(contact_state[0], dtype=float)
    forces[:given.shape[0]] = given  # a state of the fixed-step kernel has no step history
    stuck = np.array(contact_state[1], dtype=np.bool_)
    inputs = np.ascontiguousarray(np.asarray(inputs, dtype=float).reshape(2 * n_steps + 1, -1))
    kinks = (np.zeros(n_steps, dtype=np.uint8) if kinks is None
             else np.ascontiguousarray(kinks, dtype=np.uint8))
    if kinks.shape != (n_steps,):  # the stepper reads kinks[k] for every base step k
        raise ValueError(f"kinks: expected one flag per base step ({n_steps}), got shape "
                         f"{kinks.shape}")
    P, P_k = prediction_matrices(levels, Cv, Cx) if predictions is None else predictions
    capacity = (n_steps // stride + 2) if not record_substeps else 16 * (n_steps + 2) // stride
    while True:
        t_out = np.empty(capacity)
        x_out = np.empty((capacity, x0.size))
        force_out = np.empty((capacity, law_ids.size))
        z_out = np.empty((capacity, law_ids.size))
        state, flags, x_end = forces.copy(), stuck.copy(), x0.copy()
        status, step, records = _run_levels(
            step_set, h_values, base_time, P, levels[5], levels[7], P_k, levels[13], levels[15],
            Cv, Cx, inputs, x0, law_ids, params,
            normal_force, normal_source, weights, float(tolerance), record_substeps,
            stride, period_steps, t_out, x_out, force_out, z_out, state, flags, x_end, done,
            kinks)
        if status != BUFFER_FULL:
            break
        capacity *= 4  # rare: more substeps than the first guess; run again with room
    keep = slice(0, records)
    return (t_out[keep], x_out[keep], force_out[keep], z_out[keep], status, step,
            (state, flags, x_end))


def initial_contact_state(contacts: int) -> tuple[np.ndarray, np.ndarray]:
    """Contact state at rest: no force, no bristle deflection, every contact stuck (rows: see
    ``_run`` and, for the step history of the error-controlled kernel, CONTACT_STATE_ROWS)."""
    return np.zeros((CONTACT_STATE_ROWS, contacts)), np.ones(contacts, dtype=np.bool_)


def _input_columns(piezo, Gp0, Gp1, piezo_rank):
    """The inputs as columns: a single input vector (rank ``piezo_rank``) gets an input axis."""
    piezo = np.asarray(piezo, dtype=float)
    if piezo.ndim == piezo_rank:
        return (np.ascontiguousarray(piezo[..., None]), np.ascontiguousarray(Gp0[..., None]),
                np.ascontiguousarray(Gp1[..., None]))
    return piezo, Gp0, Gp1


def integrate(step_set, h_values, Phi, Gp0, Gp1, Gc0, G_hold, Ge, Cv, Cx, piezo, x0,
              law_ids, params, normal_force, normal_source, stride=1, done=None,
              contact_state=None):
    """Integrate one compiled motor. Returns (x, force, z, status, failed_step, contact_state).

    ``piezo`` is (steps + 1,) for the piezo force alone, with Γp0/Γp1 (sets, n), or
    (steps + 1, inputs) with Γp0/Γp1 (sets, n, inputs). ``done``: an int64 array of one element
    the stepper updates with the steps integrated (for a progress bar in another thread; the
    stepper releases the GIL). ``contact_state`` (from a previous call, or
    :func:`initial_contact_state`; None: at rest) is the contacts' state at the start; the
    returned one (forces, stuck, final state x) is the state at the end.
    """
    piezo, Gp0, Gp1 = _input_columns(piezo, Gp0, Gp1, 1)
    n_steps = step_set.size
    done = np.zeros(1, dtype=np.int64) if done is None else done
    rows = n_steps // stride + 1
    x_out = np.empty((rows, x0.size))  # every row is written unless the run fails (status)
    force_out = np.zeros((rows, law_ids.size))
    z_out = np.zeros((rows, law_ids.size))
    if contact_state is None:
        contact_state = initial_contact_state(law_ids.size)
    forces, stuck = contact_state[0].copy(), contact_state[1].copy()
    x_end = x0.copy()
    status, step = _run(step_set, n_steps, h_values, Phi, Gp0, Gp1, Gc0, G_hold, Ge, Cv, Cx,
                        piezo, x0, law_ids, params, normal_force, normal_source, stride, x_out,
                        force_out, z_out, forces, stuck, x_end, done)
    return x_out, force_out, z_out, status, step, (forces, stuck, x_end)

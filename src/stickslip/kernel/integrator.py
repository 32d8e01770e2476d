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
from numba import njit, prange

from ..friction import laws
from ..friction.laws import THRUST_COUPLING, contact_step
from .cache import drop_stale_cache

drop_stale_cache(__file__, laws.__file__)

OK, NON_FINITE, CONTACT_DIVERGED = 0, 1, 2
_SWEEPS = 50


@njit(cache=True)
def _dot(a, b):
    total = 0.0
    for i in range(a.size):
        total += a[i] * b[i]
    return total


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
    # Sensitivity of each contact's relative velocity/displacement to its own force, per set.
    coupled = False  # a thrust-axis offset makes one contact's solve a fixed point too
    for j in range(nc):
        coupled = coupled or params[j, THRUST_COUPLING] != 0.0
    gains = np.zeros((h_values.size, nc))
    gains_x = np.zeros((h_values.size, nc))
    for s in range(h_values.size):
        for j in range(nc):
            for i in range(n):
                gains[s, j] += Cv[j, i] * G_hold[s, i, j]
                gains_x[s, j] += Cx[j, i] * G_hold[s, i, j]
    for j in range(nc):
        velocity[j] = _dot(Cv[j], x)
    x_out[0] = x
    force_out[0] = force
    z_out[0] = z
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
        for j in range(nc):
            new_force[j] = force[j]
        for sweep in range(_SWEEPS):
            change = 0.0
            for j in range(nc):
                v_pred = 0.0
                x_pred = 0.0
                for i in range(n):
                    shift = xp[i]
                    for m in range(nc):
                        if m != j:
                            shift += G_hold[s, i, m] * (new_force[m] - force[m])
                    v_pred += Cv[j, i] * shift
                    x_pred += Cx[j, i] * shift
                gain = gains[s, j]
                gain_x = gains_x[s, j]
                scale = normal_scale(params[j], new_force, j, normal_source[j], normal_force[j])
                f1, z1, v1, st1, converged = contact_step(
                    law_ids[j], params[j], normal_force[j], scale, h, velocity[j], v_pred, gain,
                    x_pred, gain_x, z[j], force[j],
                    3.0 * (force[j] - previous_force[j]) + older_force[j],  # quadratic guess
                    stuck[j])
                if not converged:
                    return (CONTACT_DIVERGED if np.isfinite(v_pred) else NON_FINITE), k
                change = max(change, abs(f1 - new_force[j]))
                new_force[j] = f1
                new_z[j] = z1
                new_stuck[j] = st1
            if (nc == 1 and not coupled) or change <= 1e-12 * (1.0 + np.max(np.abs(new_force))):
                break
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
            velocity[j] = _dot(Cv[j], x)
        if (k + 1) % stride == 0:
            x_out[record] = x
            force_out[record] = force
            z_out[record] = z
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


def initial_contact_state(contacts: int) -> tuple[np.ndarray, np.ndarray]:
    """Contact state at rest: no force, no bristle deflection, every contact stuck."""
    return np.zeros((4, contacts)), np.ones(contacts, dtype=np.bool_)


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


@njit(parallel=True, cache=True)
def _run_batch(step_set, n_steps, h_values, Phi, Gp0, Gp1, Gc0, G_hold, Ge, Cv, Cx, piezo, x0,
               law_ids, params, normal_force, normal_source, stride, x_out, force_out, z_out,
               status, failed, done):
    nc = law_ids.shape[1]
    for c in prange(x0.shape[0]):
        status[c], failed[c] = _run(step_set[c], n_steps[c], h_values[c], Phi[c], Gp0[c],
                                    Gp1[c], Gc0[c], G_hold[c], Ge[c], Cv[c], Cx[c], piezo[c],
                                    x0[c], law_ids[c], params[c], normal_force[c],
                                    normal_source[c], stride[c], x_out[c], force_out[c],
                                    z_out[c], np.zeros((4, nc)), np.ones(nc, dtype=np.bool_),
                                    np.empty(x0.shape[1]), done[c])


def integrate_batch(cases, rows):
    """Integrate many compiled motors (padded to common shapes) in parallel threads.

    ``cases`` is a dict of stacked arrays (see ``stickslip.experiments.batch._stack``); each case
    stores ``rows`` states, every ``stride[c]``-th step. Returns (x, force, z, status, failed).
    """
    cases = dict(cases)
    cases["piezo"], cases["Gp0"], cases["Gp1"] = _input_columns(cases["piezo"], cases["Gp0"],
                                                                cases["Gp1"], 2)
    count, n = cases["x0"].shape
    nc = cases["law_ids"].shape[1]
    x_out = np.full((count, rows, n), np.nan)
    force_out = np.zeros((count, rows, nc))
    z_out = np.zeros((count, rows, nc))
    status = np.zeros(count, dtype=np.int64)
    failed = np.zeros(count, dtype=np.int64)
    _run_batch(cases["step_set"], cases["n_steps"], cases["h_values"], cases["Phi"],
               cases["Gp0"], cases["Gp1"], cases["Gc0"], cases["G_hold"], cases["Ge"], cases["Cv"],
               cases["Cx"], cases["piezo"], cases["x0"], cases["law_ids"], cases["params"],
               cases["normal_force"], cases["normal_source"], cases["stride"], x_out, force_out,
               z_out, status, failed, np.zeros((count, 1), dtype=np.int64))
    return x_out, force_out, z_out, status, failed

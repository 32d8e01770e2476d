"""Friction laws, compiled, with one interface.

Each law is an integer id and a parameter vector (see :mod:`stickslip.friction`). The kernel
calls :func:`contact_step` once per step and contact: given the relative velocity the linear part
predicts at the end of the step if the friction force stayed at its start value (``v_pred``), and
the sensitivity ``gain = d v_end / d F_end`` (< 0) of that velocity to the end-of-step force, it
returns the end-of-step force, friction state and relative velocity, solved implicitly. Implicit
contact forces keep the step stable at bristle stiffnesses of 1e8 N/m on sub-gram masses.

Relative velocity ``v = v_slider - v_driver``; the friction force ``F`` is the force the driver
exerts *against* that velocity on the slider's side (it acts as ``-F`` on the slider and ``+F`` on
the driver), so ``F = g(v)·sign(v) + σ2·v`` in steady sliding.

Bristle laws (Dahl, LuGre, elastoplastic) share ``dz/dt = v - rate(z, v)·z``: for a frozen rate
this ODE is linear in z, so its exponential update is exact in steady sliding however large
``rate·h`` is (σ0|v|/g reaches 1e7 1/s while sliding).
"""

from __future__ import annotations

import math

from numba import njit

COULOMB, DAHL, LUGRE, ELASTOPLASTIC, NORMAL_CONTACT, END_STOP = 0, 1, 2, 3, 4, 5
N_PARAMETERS = 10
# Parameter slots. Coulomb: [μs, μd, σ2, stick_band, v_s, stribeck_exponent] (v_s = 0: no
# Stribeck decay). Dahl: [σ0, μd]. LuGre: [σ0, σ1, σ2, μs, μd, v_s, stribeck_exponent].
# Elastoplastic: LuGre's seven plus [breakaway_ratio]. Normal contact (not a friction law: the
# unilateral normal spring-damper of contact separation): [k_n, c_n]. End stop (a standalone
# block meeting a stop, friction.standalone): [k, c], the same spring-damper acting only while
# the penetration is positive.
# Every friction law: slot REVERSE_NORMAL holds a, the relative change of the normal force while
# sliding in the negative sense (F_N·(1 + a) for v < 0; 0: symmetric), a direction-dependent
# preload (thesis §2.2.3.3).
REVERSE_NORMAL = 8
# Every friction law: slot THRUST_COUPLING holds κ, the normal force's change per unit friction
# force from the moment of a friction force off the actuator's thrust axis (F_N = F_N0 + κ·F,
# sign-dependent; 0: co-located, §3.1.1.4, Fig.3.5); the kernel solves it with the contact.
THRUST_COUPLING = 9
_MAX_ITERATIONS = 60
_STRIBECK_NEGLIGIBLE = 37.0  # |v/v_s| beyond which exp(-|v/v_s|^δ), δ >= 1, is below 1e-16


@njit(cache=True, inline="always")
def directed_normal(p, normal_force, v):
    """The normal force while sliding with relative velocity ``v`` (slot REVERSE_NORMAL)."""
    return normal_force * (1.0 + p[REVERSE_NORMAL]) if v < 0.0 else normal_force


@njit(cache=True, inline="always")
def stribeck_curve(static, dynamic, velocity_scale, exponent, v):
    """g(v) = Fc + (Fs - Fc)·exp(-|v/v_s|^δ) (Eq.5.2, δ = 2 in the thesis) and dg/dv, for
    force levels Fs = ``static``, Fc = ``dynamic``."""
    excess = static - dynamic
    ratio = abs(v / velocity_scale)
    if ratio > _STRIBECK_NEGLIGIBLE and exponent >= 1.0:
        return dynamic, 0.0  # exp(-ratio^δ) below 1e-16: skip it (sliding, the common case)
    if exponent == 2.0:
        power = ratio * ratio
        dpower = 2.0 * ratio
    else:
        power = ratio ** exponent
        dpower = exponent * ratio ** (exponent - 1.0) if ratio > 0.0 else 0.0
    decay = math.exp(-power)
    sign = 1.0 if v >= 0.0 else -1.0
    return dynamic + excess * decay, -excess * decay * dpower * sign / velocity_scale


@njit(cache=True, inline="always")
def stribeck(p, normal_force, v):
    """A bristle law's g(v) and dg/dv (Eq.5.2) at the normal force of the sense of ``v``."""
    normal = directed_normal(p, normal_force, v)
    return stribeck_curve(p[3] * normal, p[4] * normal, p[5], p[6], v)


# φ1(x) = (1 - e^-x)/x = Σ (-x)^k/(k+1)! and φ1'(x) = Σ (-1)^(k+1)·(k+1)·x^k/(k+2)!, k <= 12:
# below _SERIES_BELOW the first term left out is below 4e-19 of the sum.
_SERIES_BELOW = 0.25
_PHI1_SERIES = tuple((-1.0) ** k / math.factorial(k + 1) for k in range(13))
_PHI1_SLOPE_SERIES = tuple((-1.0) ** (k + 1) * (k + 1) / math.factorial(k + 2) for k in range(13))


@njit(cache=True, inline="always")
def _polynomial13(a, x):
    """Σ a_k x^k, k <= 12, by Estrin's scheme (a short dependency chain)."""
    x2 = x * x
    x4 = x2 * x2
    low = (a[0] + a[1] * x) + x2 * (a[2] + a[3] * x) + x4 * ((a[4] + a[5] * x)
                                                            + x2 * (a[6] + a[7] * x))
    high = (a[8] + a[9] * x) + x2 * (a[10] + a[11] * x) + x4 * a[12]
    return low + (x4 * x4) * high


@njit(cache=True, inline="always")
def _phi1(x):
    """e^-x, φ1(x) = (1 - e^-x)/x and dφ1/dx. Below _SERIES_BELOW (85-95 % of the bristle
    updates on SPA35XS) from the series, e^-x = 1 - x·φ1: no exp and no division on the solve's
    chain (5 % faster steps; within 2e-16 of the exact φ1, the truncated series used below 1e-3
    before was 4e-11 off, its derivative 2.5e-7)."""
    if x < _SERIES_BELOW:
        value = _polynomial13(_PHI1_SERIES, x)
        return 1.0 - x * value, value, _polynomial13(_PHI1_SLOPE_SERIES, x)
    decay = math.exp(-x) if x < 40.0 else 0.0  # e^-40 is below 1e-17
    value = (1.0 - decay) / x
    return decay, value, (decay - value) / x


@njit(cache=True, inline="always")
def bristle_rate(law, p, normal_force, z, v):
    """rate(z, v) in dz/dt = v - rate·z [1/s] and d rate/dv."""
    if normal_force <= 0.0:
        return 0.0, 0.0
    sign = 1.0 if v >= 0.0 else -1.0
    if law == DAHL:
        per_velocity = p[0] / (p[1] * directed_normal(p, normal_force, v))
        return per_velocity * abs(v), per_velocity * sign
    g, dg = stribeck(p, normal_force, v)
    rate = p[0] * abs(v) / g
    slope = p[0] * (sign * g - abs(v) * dg) / (g * g)
    if law == ELASTOPLASTIC:
        # Dupont et al. (2000): no drift below the breakaway deflection z_ba = β·z_ss, so
        # presliding is purely elastic and stiction holds without creep. The weight α is held
        # constant in the slope (Newton then converges linearly in the transition band only).
        if z * v <= 0.0:
            return 0.0, 0.0
        z_ss = g / p[0]
        z_ba = p[7] * z_ss
        magnitude = abs(z)
        if magnitude <= z_ba:
            return 0.0, 0.0
        if magnitude < z_ss:
            alpha = 0.5 * math.sin(math.pi * (magnitude - 0.5 * (z_ss + z_ba)) / (z_ss - z_ba)) + 0.5
            return alpha * rate, alpha * slope
    return rate, slope


# A bristle contact whose relative velocity ends a step below this [m/s] counts as stuck.
STUCK_VELOCITY = 1e-9


@njit(cache=True, inline="always")
def bristle_friction(p, z, z_dot, v):
    """Eq.5.2's friction force σ0·z + σ1·ż + σ2·v (LuGre, elastoplastic)."""
    return p[0] * z + p[1] * z_dot + p[2] * v


@njit(cache=True, inline="always")
def bristle_force(law, p, normal_force, h, z0, v0, v1):
    """End-of-step bristle deflection z1, force, dF/dv1 and dz1/dv1 for a step with v: v0 -> v1
    (linear).

    z is advanced with the rate frozen at the mean velocity: exact for constant velocity.
    """
    v_mean = 0.5 * (v0 + v1)
    rate, rate_slope = bristle_rate(law, p, normal_force, z0, v_mean)
    decay, phi, phi_slope = _phi1(rate * h)
    z1 = z0 * decay + v_mean * h * phi
    # dz1/dv1 through v_mean (= v1/2) directly and through the rate.
    dz_dv = 0.5 * (h * phi + (v_mean * h * phi_slope - z0 * decay) * h * rate_slope)
    if law == DAHL:
        return z1, p[0] * z1, p[0] * dz_dv, dz_dv
    rate_end, rate_end_slope = bristle_rate(law, p, normal_force, z1, v1)
    z_dot = v1 - rate_end * z1
    force = bristle_friction(p, z1, z_dot, v1)
    dz_dot = 1.0 - rate_end_slope * z1 - rate_end * dz_dv
    slope = p[0] * dz_dv + p[1] * dz_dot + p[2]
    return z1, force, slope, dz_dv


@njit(cache=True, inline="always")
def _bristle_step(law, p, normal_force, scale, h, v0, v_pred, gain, z0, force0, force_guess):
    """Solve F1 = scale·F_bristle(v1) with v1 = v_pred + gain·(F1 - F0) for v1 (safeguarded
    Newton), starting from the force ``force_guess`` (extrapolated from the previous steps)."""
    # R(v) = F0 + (v - v_pred)/gain - F(v) decreases with v (gain < 0 dominates), so each sign
    # tells on which side the root lies; Newton steps that leave the bracket are bisected.
    # A Newton step below a hundredth of the Stribeck velocity (Dahl: 1 nm/s) is taken on the
    # linearisation without a new evaluation: what it neglects is O(step²/v_s²) of the force,
    # 1e-4 of it at most (the benchmark's error on SPA35XS does not change in 3 digits).
    tolerance = 1e-9 if law == DAHL else 1e-2 * p[5]
    low = -math.inf
    high = math.inf
    v = v_pred + gain * (force_guess - force0)
    for _ in range(_MAX_ITERATIONS):
        z1, force, slope, dz_dv = bristle_force(law, p, normal_force, h, z0, v0, v)
        force *= scale
        slope *= scale
        residual = force0 + (v - v_pred) / gain - force
        if residual > 0.0:
            low = v
        else:
            high = v
        derivative = 1.0 / gain - slope
        step = -residual / derivative if derivative < 0.0 else -residual * gain
        if abs(step) <= tolerance + 1e-9 * abs(v) and derivative < 0.0:
            return force + slope * step, z1 + dz_dv * step, v + step, True
        candidate = v + step
        if not (low < candidate < high) and not (math.isinf(low) or math.isinf(high)):
            candidate = 0.5 * (low + high)
        v = candidate
    return force, z1, v, False


@njit(cache=True, inline="always")
def _stribeck_slip(static, dynamic, velocity_scale, exponent, viscous, direction, v_pred, gain,
                   force0):
    """End-of-step slip velocity v (direction·v > 0) with the sliding force
    direction·g(v) + σ2·v of a Stribeck curve: the root of v = T(v) = (v_pred + gain·(direction·
    g(v) - F0))/(1 - gain·σ2).

    g lies between Fc and Fs, so the root lies between T at Fs and T at Fc (a bracket); T
    increases with |v| (g decreases), more slowly than v while |gain·dg/dv| < 1: the root is
    then unique. Safeguarded Newton."""
    scale = 1.0 / (1.0 - gain * viscous)
    low = (v_pred + gain * (direction * static - force0)) * scale  # T with g = Fs
    high = (v_pred + gain * (direction * dynamic - force0)) * scale  # T with g = Fc
    if low > high:
        low, high = high, low
    v = 0.5 * (low + high)
    for _ in range(_MAX_ITERATIONS):
        g, dg = stribeck_curve(static, dynamic, velocity_scale, exponent, v)
        residual = (v_pred + gain * (direction * g - force0)) * scale - v
        if residual > 0.0:  # T(v) - v decreases through the root
            low = v
        else:
            high = v
        derivative = gain * direction * dg * scale - 1.0
        candidate = v - residual / derivative if derivative != 0.0 else 0.5 * (low + high)
        if not (low <= candidate <= high):
            candidate = 0.5 * (low + high)
        if abs(candidate - v) <= 1e-12 * abs(v) + 1e-15 * velocity_scale:
            v = candidate
            break
        v = candidate
    g, _ = stribeck_curve(static, dynamic, velocity_scale, exponent, v)
    return direction * g + viscous * v, v


@njit(cache=True, inline="always")
def _coulomb_step(p, normal_force, v0, v_pred, gain, force0, stuck0):
    """Coulomb with static/dynamic coefficients (Eq.1.12), solved as a time-stepping problem.

    Without Stribeck decay (v_s = 0) stick holds while the force needed to cancel the relative
    velocity stays within μs·F_N; a Karnopp band |v| < stick_band lets a slow slip re-stick,
    and sliding is at μd·F_N. With a Stribeck velocity v_s the sliding force is
    g(v) = Fc + (Fs - Fc)·exp(-|v/v_s|^δ) (LuGre's g of Eq.5.2): it slips when the force to stick
    exceeds the break-away force g(0) = Fs of that sense, and re-sticks when it falls back within
    it (a slip ending within the step). The normal force of each sense is F_N, or
    F_N·(1 + a) in the negative one (slot REVERSE_NORMAL). Returns (F1, v1, stuck1).
    """
    normal = max(normal_force, 0.0)
    viscous = p[2]
    force_to_stick = force0 - v_pred / gain
    if p[4] > 0.0:
        for direction in (1.0, -1.0):
            sense_normal = normal if direction > 0.0 else normal * (1.0 + p[REVERSE_NORMAL])
            static = p[0] * sense_normal
            if direction * force_to_stick > static:
                force, v1 = _stribeck_slip(static, p[1] * sense_normal, p[4], p[5], viscous,
                                           direction, v_pred, gain, force0)
                return force, v1, False
        return force_to_stick, 0.0, True
    # The sense the contact would slide in decides which normal force holds it.
    sense_normal = normal if force_to_stick >= 0.0 else normal * (1.0 + p[REVERSE_NORMAL])
    static = p[0] * sense_normal
    dynamic = p[1] * sense_normal
    may_stick = stuck0 or abs(v0) < p[3]
    if (may_stick and abs(force_to_stick) <= static) or abs(force_to_stick) <= dynamic:
        return force_to_stick, 0.0, True
    for direction in (1.0, -1.0):
        level = p[1] * (normal if direction > 0.0 else normal * (1.0 + p[REVERSE_NORMAL]))
        v1 = (v_pred + gain * (direction * level - force0)) / (1.0 - gain * viscous)
        if v1 * direction > 0.0:
            return direction * level + viscous * v1, v1, False
    return force_to_stick, 0.0, True


@njit(cache=True, inline="always")
def _normal_step(p, x_pred, gain_x, v_pred, gain_v, force0):
    """Unilateral normal contact F = max(0, k_n·δ + c_n·dδ/dt) on the penetration δ, held
    constant over the step and solved exactly. Returns (F1, δ̇1, in_contact)."""
    stiffness, damping = p[0], p[1]
    force = (stiffness * (x_pred - gain_x * force0) + damping * (v_pred - gain_v * force0)) / (
        1.0 - stiffness * gain_x - damping * gain_v)
    if force <= 0.0:  # the bodies separate: no contact force
        force = 0.0
    return force, v_pred + gain_v * (force - force0), force > 0.0


@njit(cache=True, inline="always")
def _stop_step(p, x_pred, gain_x, v_pred, gain_v, force0):
    """End stop: F = max(0, k·δ + c·δ̇) while the penetration δ > 0, else 0 (no damper force
    before the bodies touch). Returns (F1, δ̇1, in_contact)."""
    if x_pred - gain_x * force0 <= 0.0:  # without a stop force the block ends the step free
        return 0.0, v_pred - gain_v * force0, False
    return _normal_step(p, x_pred, gain_x, v_pred, gain_v, force0)


@njit(cache=True, inline="always")
def contact_step(law, p, normal_force, scale, h, v0, v_pred, gain, x_pred, gain_x, z0, force0,
                 force_guess, stuck0):
    """One implicit contact step. Returns (F1, z1, v1, stuck1, converged).

    ``scale`` is the present normal force over the nominal ``normal_force`` (1 without contact
    separation). A bristle law's force is scaled by it while its state keeps the nominal g(v):
    z is then a normalised deflection and F_N -> 0 is regular (no LuGre singularity, in the
    spirit of Nakashima et al. 2015); at constant normal force this is Eq.5.2 exactly.
    ``x_pred``/``gain_x`` are the relative displacement and its sensitivity (normal contact).
    """
    if law == NORMAL_CONTACT:
        force, v1, closed = _normal_step(p, x_pred, gain_x, v_pred, gain, force0)
        return force, 0.0, v1, closed, True
    if law == END_STOP:
        force, v1, closed = _stop_step(p, x_pred, gain_x, v_pred, gain, force0)
        return force, 0.0, v1, closed, True
    if law == COULOMB:
        force, v1, stuck = _coulomb_step(p, normal_force * scale, v0, v_pred, gain, force0,
                                         stuck0)
        return force, 0.0, v1, stuck, True
    force, z1, v1, converged = _bristle_step(law, p, normal_force, scale, h, v0, v_pred, gain,
                                             z0, force0, force_guess)
    return force, z1, v1, abs(v1) < STUCK_VELOCITY, converged


@njit(cache=True)
def bristle_rhs(law, p, normal_force, z, v):
    """Continuous-time dz/dt and F for the adaptive reference solver."""
    rate, _ = bristle_rate(law, p, normal_force, z, v)
    z_dot = v - rate * z
    if law == DAHL:
        return z_dot, p[0] * z
    return z_dot, bristle_friction(p, z, z_dot, v)

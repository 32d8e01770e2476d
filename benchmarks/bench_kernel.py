"""Kernel accuracy and cost (issue 11): SPA35XS, 20 drive periods, one core, after JIT warm-up.

Every solver integrates the same model (reference.py's right-hand side for the ODE solvers).
The error is the largest |x - x_ref| of the moving mass over max |x_ref|, at each solver's own
output times, against scipy LSODA at rtol 1e-10 sampled every 50 ns. Rows:

  * the error-controlled kernel at several tolerances (and the default), with its steps in
    stick and in slip and the steps its error estimate rejected,
  * the same with the contact force held on every step (the presliding step left out,
    compile.without_presliding: the kernel before it, the baseline of that change),
  * the fixed automatic step (simulate's default, the batch kernel's, the kernel before
    error control),
  * numbalsoda (compiled LSODA, numba cfunc right-hand side) at several rtol, if installed,
  * scipy LSODA with the numba right-hand side at several rtol.

It also measures what a linear step through the stick phases would neglect (issue 11, route
"exact propagation while stuck"): LuGre's drift term σ0·|v|·z/g(v) integrated over the steps
where the contact's relative velocity stays below the Stribeck velocity, over the largest
displacement, against the 0.1 % and 0.01 % targets: why the presliding step holds the drift
rather than dropping it.

For each target accuracy (0.1 %, 0.01 %) it prints the cheapest run of each solver within it,
the kernel's ratios against them and whether the issue's targets are met: the kernel
<= 0.5 ms at <= 0.1 % and <= 1.5 ms at <= 0.01 %, >= 10x numbalsoda, >= 200x scipy LSODA.
Times are medians; run it on an idle core (``python benchmarks/bench_kernel.py``).
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from stickslip.compile import DEFAULT_TOLERANCE, compile_motor, without_presliding  # noqa: E402
from stickslip.config import load_preset  # noqa: E402
from stickslip.friction.laws import stribeck  # noqa: E402
from stickslip.reference import _rhs, reference_problem  # noqa: E402
from stickslip.simulate import run_compiled, to_dataset  # noqa: E402
from stickslip.validation.kernel import lsoda_reference, solves  # noqa: E402
from timing import median_time  # noqa: E402

PERIODS = 20
REPEATS = 15
TOLERANCES = (3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6)
ODE_RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)
TARGETS = ((1e-3, 0.5e-3), (1e-4, 1.5e-3))  # (max error, kernel time [s])
SPEEDUP_NUMBALSODA, SPEEDUP_LSODA = 10.0, 200.0
SAMPLES_PER_PERIOD = 400  # output of the ODE solvers


def kernel_row(motor, presliding=True, **options):
    """(seconds, time, x, steps in stick, steps in slip, rejected steps) of one kernel run
    (``presliding`` False: the contact force held on every step)."""
    compiled = compile_motor(motor, PERIODS, **options)
    if not presliding:
        compiled.levels = without_presliding(compiled.levels)
    seconds = median_time(lambda: run_compiled(compiled), REPEATS, warm_up=True)
    dataset = to_dataset(compiled, *run_compiled(compiled))
    # The error-controlled kernel counts its rejected steps.
    rejected = solves(compiled)[1] if compiled.levels is not None else 0
    # A step ends in slip where the contact's relative velocity exceeds the Stribeck velocity
    # (LuGre's presliding regime below it).
    relative = np.abs(dataset["moving_velocity"].values - dataset["oscillating_velocity"].values)
    slipping = relative[1:] >= motor.contact.friction.parameters["stribeck_velocity"]
    return (seconds, dataset["time"].values, dataset["moving_displacement"].values,
            int(np.sum(~slipping)), int(np.sum(slipping)), rejected)


def stick_drift(motor, scale):
    """(fraction of the time below the Stribeck velocity, signed and absolute integral of
    LuGre's drift term σ0·|v|·z/g(v) over those steps, each over ``scale``) on the kernel's
    tol 1e-6 run: what a linear (elastic-bristle) step through the stick phases neglects."""
    compiled = compile_motor(motor, PERIODS, tolerance=1e-6)
    dataset = to_dataset(compiled, *run_compiled(compiled))
    part = compiled.part
    params, normal = part.law_params[0], float(part.normal_force[0])
    time = dataset["time"].values
    v = dataset["moving_velocity"].values - dataset["oscillating_velocity"].values
    z = dataset["bristle_deflection"].values
    g = np.array([stribeck(params, normal, value)[0] for value in v])
    drift = params[0] * np.abs(v) * z / g  # Eq.5.2's σ0|v|z/g(v)
    below = np.abs(v) < params[5]
    stuck = below[1:] & below[:-1]
    dt = np.diff(time)
    mean = 0.5 * (drift[1:] + drift[:-1])
    return (float(np.sum(dt[stuck]) / time[-1]), float(np.sum((mean * dt)[stuck]) / scale),
            float(np.sum((np.abs(mean) * dt)[stuck]) / scale))


def segments(motor):
    """(t_eval per segment) for the ODE solvers, 400 samples per period."""
    _, edges, _, _ = reference_problem(motor, PERIODS)
    period = motor.drive.period
    return [np.linspace(t0, t1, max(2, int(round((t1 - t0) / period * SAMPLES_PER_PERIOD)) + 1))
            for t0, t1 in zip(edges[:-1], edges[1:])]


def scipy_row(motor, rtol):
    args, _, y0, part = reference_problem(motor, PERIODS)
    pieces = segments(motor)

    def run():
        y, out_t, out_x = y0, [np.zeros(1)], [y0[None, part.A.shape[0] - 2]]
        for t_eval in pieces:
            solution = solve_ivp(_rhs, (t_eval[0], t_eval[-1]), y, method="LSODA",
                                 t_eval=t_eval, rtol=rtol, atol=rtol * 1e-5, args=args)
            y = solution.y[:, -1]
            out_t.append(solution.t[1:])
            out_x.append(solution.y[part.A.shape[0] - 2, 1:])
        return np.concatenate(out_t), np.concatenate(out_x)

    seconds = median_time(run, 3, warm_up=True)
    return (seconds, *run())


def numbalsoda_row(motor, rtol):
    """Compiled LSODA on the same right-hand side, or None when numbalsoda is not installed."""
    try:
        from numba import carray, cfunc
        from numbalsoda import lsoda, lsoda_sig
    except ImportError:
        return None
    args, _, y0, part = reference_problem(motor, PERIODS)
    size = y0.size
    A, B_piezo, B_contact, b_constant, C_relative, law_ids, params, normal, table_t, table_f = args

    @cfunc(lsoda_sig)
    def rhs(t, u, du, p):
        derivative = _rhs(t, carray(u, (size,)), A, B_piezo, B_contact, b_constant, C_relative,
                          law_ids, params, normal, table_t, table_f)
        for i in range(size):
            du[i] = derivative[i]

    pointer = rhs.address
    pieces = segments(motor)
    index = part.A.shape[0] - 2

    def run():
        y, out_t, out_x = y0.copy(), [np.zeros(1)], [np.zeros(1)]
        for t_eval in pieces:
            solution, ok = lsoda(pointer, y, t_eval, rtol=rtol, atol=rtol * 1e-5,
                                 mxstep=1_000_000)
            y = solution[-1].copy()
            out_t.append(t_eval[1:])
            out_x.append(solution[1:, index])
        return np.concatenate(out_t), np.concatenate(out_x)

    seconds = median_time(run, 5, warm_up=True)
    return (seconds, *run())


def main() -> None:
    motor = load_preset("SPA35XS")
    reference_t, reference_x = lsoda_reference(motor, PERIODS)
    scale = np.max(np.abs(reference_x))

    def error(times, values):
        return float(np.max(np.abs(values - np.interp(times, reference_t, reference_x))) / scale)

    rows = {"kernel": [], "force held": [], "fixed": [], "numbalsoda": [], "scipy": []}
    phases = []
    for tolerance in TOLERANCES:
        for presliding, group, name in ((True, "kernel", "kernel"),
                                        (False, "force held", "force held")):
            seconds, t, x, *counts = kernel_row(motor, presliding, tolerance=tolerance)
            label = f"{name} tol {tolerance:g}" + (
                " (recommended)" if tolerance == DEFAULT_TOLERANCE and presliding else "")
            rows[group].append((label, seconds, error(t, x), t.size))
            phases.append((label, *counts))
    seconds, t, x, *counts = kernel_row(motor)
    rows["fixed"].append(("fixed automatic step (default)", seconds, error(t, x), t.size))
    phases.append(("fixed automatic step (default)", *counts))
    for rtol in ODE_RTOLS:
        row = numbalsoda_row(motor, rtol)
        if row is not None:
            rows["numbalsoda"].append((f"numbalsoda rtol {rtol:g}", row[0], error(*row[1:]),
                                       row[1].size))
        row = scipy_row(motor, rtol)
        rows["scipy"].append((f"scipy LSODA rtol {rtol:g}", row[0], error(*row[1:]),
                              row[1].size))
    print(f"SPA35XS, {PERIODS} periods of {motor.drive.name} at {motor.drive.frequency:g} Hz "
          f"(+{motor.drive.dead_time * 1e3:g} ms dead time); error at each solver's own samples "
          f"against LSODA rtol 1e-10")
    print(f"{'solver':34s} {'time [ms]':>10s} {'max error':>10s} {'samples':>8s}")
    for group in rows.values():
        for label, seconds, err, samples in group:
            print(f"{label:34s} {seconds * 1e3:10.3f} {err:10.2e} {samples:8d}")
    print("\nsteps per phase (slip: |relative velocity| >= the Stribeck velocity at the step's "
          "end; per-step time = run time / (steps + rejected))")
    print(f"{'solver':34s} {'stick':>7s} {'slip':>7s} {'rejected':>8s} {'ns/step':>8s}")
    timed = {label: seconds for group in rows.values() for label, seconds, *_ in group}
    for label, stick, slip, rejected in phases:
        per_step = timed[label] / (stick + slip + rejected) * 1e9
        print(f"{label:34s} {stick:7d} {slip:7d} {rejected:8d} {per_step:8.0f}")
    if not rows["numbalsoda"]:
        print("numbalsoda is not installed (pip install numbalsoda; it needs gfortran)")
    fraction, signed, absolute = stick_drift(motor, scale)
    print(f"\nlinear stick step: below the Stribeck velocity {fraction:.0%} of the time; LuGre's "
          f"drift σ0|v|z/g there integrates to {signed:.2e} (signed) / {absolute:.2e} (absolute)"
          f" of the largest displacement: {'within' if abs(signed) <= TARGETS[0][0] else 'above'}"
          f" 0.1 %, {'within' if abs(signed) <= TARGETS[1][0] else 'above'} 0.01 %")
    print()
    for accuracy, budget in TARGETS:
        best = {}
        for name, group in rows.items():
            within = [r for r in group if r[2] <= accuracy]
            best[name] = min(within, key=lambda r: r[1]) if within else None
        kernel = best["kernel"]
        print(f"at <= {accuracy:.2%} max error:")
        for name, row in best.items():
            text = "none of its runs" if row is None else f"{row[0]}: {row[1] * 1e3:.3f} ms"
            print(f"  cheapest {name:10s} {text}")
        if kernel is None:
            print("  target not met: no kernel tolerance reaches this accuracy")
            continue
        print(f"  target kernel <= {budget * 1e3:g} ms: "
              f"{'met' if kernel[1] <= budget else 'not met'} ({kernel[1] * 1e3:.3f} ms)")
        for name, factor in (("force held", 1.0), ("fixed", 1.0),
                             ("numbalsoda", SPEEDUP_NUMBALSODA), ("scipy", SPEEDUP_LSODA)):
            other = best[name]
            if other is None:
                print(f"  vs {name}: no run within the accuracy")
                continue
            ratio = other[1] / kernel[1]
            goal = "" if factor == 1.0 else (
                f" (target >= {factor:g}x: {'met' if ratio >= factor else 'not met'})")
            print(f"  vs {name}: {ratio:.1f}x faster{goal}")


if __name__ == "__main__":
    main()

"""3-motor platform (MSPA-3dof, Fig.7.8) vs three independent single-motor runs, 20 periods.

The platform is one compiled system: three MSPA-linear structures and the rigid body (z, θx,
θy), three friction contacts coupled by Gauss-Seidel sweeps, three piezo inputs. The baseline
is each module alone with its share of the body (mass/3, weight/3) on the same time step and
grid: three single-motor kernel runs. Prints, after JIT warm-up, the median wall time of the
kernel and of compile + kernel for both, their ratio platform / (three singles), and the steps
and contact sweeps behind it. Run: python benchmarks/bench_platform.py
"""

from __future__ import annotations

import os
from importlib import resources

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from stickslip.compile import compile_motor  # noqa: E402
from stickslip.kernel.integrator import integrate  # noqa: E402
from stickslip.mechanisms.platform import (compile_platform, load_platform,  # noqa: E402
                                           simulate_platform)
from stickslip.simulate import run_compiled  # noqa: E402

from bench_modal import median_time  # noqa: E402  (this folder: run as a script)

PERIODS = 20


def main() -> None:
    platform = load_platform(resources.files("stickslip") / "data" / "platforms"
                             / "MSPA-3dof.toml")
    schedule = np.ones((PERIODS, len(platform.mounts)), dtype=np.int64)
    compiled = compile_platform(platform, schedule)
    step = float(compiled.grid.h_values.max())
    singles = [compile_motor(platform.share(m), PERIODS, step) for m in platform.mounts]

    def platform_kernel():
        part, grid = compiled.part, compiled.grid
        integrate(grid.step_set, grid.h_values, *compiled.matrices, part.C_relative,
                  part.C_relative_position, compiled.piezo_force, part.initial_state,
                  part.law_ids, part.law_params, part.normal_force, part.normal_source)

    def singles_kernel():
        for single in singles:
            run_compiled(single)

    rows = [
        ("kernel", median_time(platform_kernel), median_time(singles_kernel)),
        ("compile + kernel", median_time(lambda: simulate_platform(platform, schedule, step)),
         median_time(lambda: [run_compiled(compile_motor(platform.share(m), PERIODS, step))
                              for m in platform.mounts])),
    ]
    print(f"MSPA-3dof, {PERIODS} periods, step {step:.3g} s, "
          f"{compiled.grid.step_set.size} steps (platform) and "
          f"{sum(s.grid.step_set.size for s in singles)} in all (three singles)")
    print(f"{'':<20}{'platform [s]':>14}{'3 singles [s]':>15}{'ratio':>8}")
    for name, together, apart in rows:
        print(f"{name:<20}{together:14.4f}{apart:15.4f}{together / apart:8.2f}")


if __name__ == "__main__":
    main()

"""Hybrid model with 6 retained modes vs the lumped chain, SPA-tribometer, 20 drive periods.

The modal structure is the embedded FEM of the tribometer geometry (12 modes computed, the 6
carrying most mass along the actuation axis retained, two-way coupling); the lumped one is the
SPA-tribometer preset; drive, contact and slider are the preset's. Prints, after JIT warm-up, the
median wall time of ``simulate`` (compile + kernel + dataset) and of the kernel alone, the steps
each takes (the automatic step follows the fastest stuck eigenvalue) and the ratios
hybrid / lumped. Run: python benchmarks/bench_modal.py
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from stickslip.compile import compile_motor  # noqa: E402
from stickslip.config import load_preset  # noqa: E402
from stickslip.fem.geometries import load_geometry  # noqa: E402
from stickslip.simulate import run_compiled, simulate  # noqa: E402
from stickslip.structure.modal import ModalModel, cempf  # noqa: E402
from stickslip.structure.modal_structure import ModalStructure  # noqa: E402
from timing import median_time  # noqa: E402

PERIODS = 20
REPEATS = 11
COMPUTED_MODES = 12
RETAINED_MODES = 6




def six_mode_structure() -> ModalStructure:
    model = load_geometry("tribometer").modal_model(COMPUTED_MODES)
    largest = np.argsort(-cempf(model).fraction, kind="stable")[:RETAINED_MODES]
    kept = tuple(model.modes[i] for i in sorted(largest))
    return ModalStructure(ModalModel(modes=kept, direction=model.direction,
                                     total_mass=model.total_mass, source=model.source))


def main() -> None:
    lumped = load_preset("SPA-tribometer")
    structure = six_mode_structure()
    hybrid = lumped.replace(structure=structure)
    rows = []
    for name, motor in (("lumped (preset)", lumped), (f"{RETAINED_MODES} modes", hybrid)):
        compiled = compile_motor(motor, PERIODS)
        rows.append((name, median_time(lambda: simulate(motor, PERIODS), REPEATS, warm_up=True),
                     median_time(lambda: run_compiled(compiled), REPEATS, warm_up=True),
                     compiled.grid.step_set.size,
                     compiled.part.A.shape[0]))
    frequencies = ", ".join(f"{m.frequency:.0f}" for m in structure.retained_model.modes)
    print(f"SPA-tribometer, {PERIODS} periods of {lumped.drive.name} at "
          f"{lumped.drive.frequency:g} Hz (+{lumped.drive.dead_time * 1e3:g} ms dead time); "
          f"retained modes at {frequencies} Hz")
    print(f"{'structure':16s} {'simulate [ms]':>14s} {'kernel [ms]':>12s} {'steps':>8s} "
          f"{'states':>7s} {'kernel/step [ns]':>17s}")
    for name, total, kernel, steps, states in rows:
        print(f"{name:16s} {total * 1e3:14.2f} {kernel * 1e3:12.2f} {steps:8d} {states:7d} "
              f"{kernel / steps * 1e9:17.1f}")
    (_, lumped_total, lumped_kernel, lumped_steps, _), (_, total, kernel, steps, _) = rows
    print(f"ratio {RETAINED_MODES} modes / lumped: simulate {total / lumped_total:.2f}x, "
          f"kernel {kernel / lumped_kernel:.2f}x, kernel per step "
          f"{kernel / steps / (lumped_kernel / lumped_steps):.2f}x (target <= 2x)")


if __name__ == "__main__":
    main()

"""FMU cost per simulated second against the direct simulation (issue 16: within 3x).

SPA35XS (Table 5.1, Fig.5.6's drive) for 20 drive periods (20 ms): ``stickslip simulate`` (the
baseline), the FMU's co-simulation stepper alone (``CoSimulation.advance``, no FMI; with its
inputs held, and with ``run_ahead=False``, the cost when the external force changes at every
communication point), and the exported FMU stepped by FMPy's low-level ``doStep`` at
communication steps of 1/5, 1/20 (the FMU's default experiment) and 1/100 of a period, each
reading the slider position after the step as an importer does. Medians of 5 runs, interleaved with the baseline, after a warm-up
(numba, the FMU's Python). Run: python benchmarks/bench_fmu.py
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from stickslip.config import load_preset
from stickslip.fmu import CoSimulation, export_fmu
from stickslip.simulate import simulate

PERIODS, REPEATS = 20, 5
DIVISIONS = (5, 20, 100)  # communication steps per drive period


def direct(motor) -> None:
    simulate(motor, PERIODS)


def stepper(motor, dt: float, run_ahead: bool = True) -> None:
    co = CoSimulation(motor, run_ahead=run_ahead)
    for k in range(1, int(round(PERIODS * motor.drive.period / dt)) + 1):
        co.advance(k * dt)


def fmu_steps(unzipped: str, description, dt: float, stop: float) -> None:
    slave = FMU2Slave(guid=description.guid, unzipDirectory=unzipped,
                      modelIdentifier=description.coSimulation.modelIdentifier,
                      instanceName="bench")
    position = [v.valueReference for v in description.modelVariables
                if v.name == "slider_position"]
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    steps = int(round(stop / dt))
    for k in range(steps):
        slave.doStep(currentCommunicationPoint=k * dt, communicationStepSize=dt)
        slave.getReal(position)
    slave.terminate()
    slave.freeInstance()


def timed(function, *args) -> float:
    start = time.perf_counter()
    function(*args)
    return time.perf_counter() - start


def main() -> None:
    motor = load_preset("SPA35XS")
    period = motor.drive.period
    stop = PERIODS * period
    with tempfile.TemporaryDirectory() as folder:
        path = export_fmu(motor, Path(folder) / "SPA35XS.fmu")
        description = read_model_description(str(path))
        unzipped = extract(str(path), unzipdir=str(Path(folder) / "unzipped"))
        direct(motor)
        fmu_steps(unzipped, description, period / 20, 2 * period)  # warm-up
        rows = []
        for divisions in DIVISIONS:
            dt = period / divisions
            base, alone, each, through = [], [], [], []
            for _ in range(REPEATS):
                base.append(timed(direct, motor))
                alone.append(timed(stepper, motor, dt))
                each.append(timed(stepper, motor, dt, False))
                through.append(timed(fmu_steps, unzipped, description, dt, stop))
            rows.append((divisions, dt, *map(statistics.median, (base, alone, each, through))))
    steps = simulate(motor, 1).dataset.sizes["time"] - 1
    print(f"SPA35XS, {PERIODS} periods ({stop * 1e3:g} ms simulated, {steps} kernel steps per "
          f"period), median of {REPEATS}; cost per simulated second")
    print(f"  {'comm. step':>12} {'direct':>9} {'stepper':>9} {'per point':>10} "
          f"{'FMU (FMPy)':>11} {'stepper/direct':>15} {'per point/direct':>17} "
          f"{'FMU/direct':>11}")
    for divisions, dt, base, alone, each, through in rows:
        print(f"  {dt * 1e6:9.1f} µs {base / stop:7.3f} s {alone / stop:7.3f} s "
              f"{each / stop:8.3f} s {through / stop:9.3f} s {alone / base:14.2f}x "
              f"{each / base:16.2f}x {through / base:10.2f}x")
    ratios = np.array([row[5] / row[2] for row in rows])
    print(f"  within 3x of the direct simulation at communication steps of "
          f"{', '.join(f'1/{d}' for d, r in zip(DIVISIONS, ratios) if r <= 3) or 'none'} "
          "period")


if __name__ == "__main__":
    main()

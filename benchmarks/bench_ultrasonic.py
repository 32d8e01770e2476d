"""Cost of an ultrasonic run: US-SPA at 22 kHz for 2000 cycles against 2 kHz over the same time.

The US-SPA preset (two modes at 22.0 and 45.1 kHz, hybrid model with the thrust-axis offset) is
driven by its
Eq.6.11 QST at 22 kHz for 2000 cycles (90.9 ms), and by the same signal at 2 kHz for the same
simulated time (182 cycles), and without the offset (``co_located``). All use the automatic step (no manual setting). Prints, after JIT
warm-up, the median wall time of ``simulate`` (11 runs, ``timing.median_time``), the steps
taken, the automatic step against the 45.1 kHz mode (steps per period of the second mode) and,
for the 22 kHz run both ways (Φ and Φ + π), the change of the mean speed when the step is halved
twice (``convergence_check``: the step resolves the modes when it changes the speed by well under
1 %). Run: python benchmarks/bench_ultrasonic.py
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from stickslip.config import load_preset  # noqa: E402
from stickslip.signals import changed_signal  # noqa: E402
from stickslip.simulate import convergence_check, simulate  # noqa: E402
from stickslip.ultrasonic import co_located, reversed_drive  # noqa: E402
from timing import median_time  # noqa: E402

CYCLES = 2000
SECOND_MODE = 45.1e3  # [Hz] Fig.6.19


def main() -> None:
    motor = load_preset("US-SPA")
    duration = CYCLES / motor.drive.frequency
    slow = motor.with_drive(changed_signal(motor.drive, frequency=2e3))
    runs = {"22 kHz": (motor, CYCLES), "2 kHz": (slow, round(duration * 2e3)),
            "22 kHz co-located": (co_located(motor), CYCLES)}
    timings = {}
    for label, (candidate, periods) in runs.items():
        result = simulate(candidate, periods=periods)
        step = float(result.dataset.attrs["step"])
        seconds = median_time(lambda: simulate(candidate, periods=periods), repeats=11)
        timings[label] = seconds
        print(f"{label}: {periods} periods ({periods / candidate.drive.frequency * 1e3:.1f} ms), "
              f"{result.dataset.sizes['time'] - 1} steps of {step * 1e9:.0f} ns "
              f"({1 / (SECOND_MODE * step):.1f} per 45.1 kHz period), "
              f"{seconds:.3f} s, {result.metrics()['mean_speed'] * 1e3:.2f} mm/s")
    print(f"22 kHz / 2 kHz wall time: {timings['22 kHz'] / timings['2 kHz']:.2f}; the thrust "
          f"offset's fixed point (F_N = F_N0 + κF) costs "
          f"{timings['22 kHz'] / timings['22 kHz co-located']:.2f}x the co-located run")
    for label, candidate in (("forward", motor),
                             ("backward", motor.with_drive(reversed_drive(motor.drive)))):
        check = convergence_check(candidate, periods=300, halvings=2)
        changes = ", ".join(f"{c:.2%}" for c in check["relative_changes"])
        print(f"22 kHz {label}, 300 periods, step halved twice from "
              f"{check['steps'][0] * 1e9:.0f} ns: speed changes {changes}")


if __name__ == "__main__":
    main()

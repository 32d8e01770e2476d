"""Cost of an ultrasonic run: US-SPA at 22 kHz for 2000 cycles against 2 kHz over the same time.

The US-SPA preset (two modes at 22.0 and 45.1 kHz, the thesis' hybrid model) is driven by its
Eq.6.11 QST at 22 kHz for 2000 cycles (90.9 ms), and by the same signal at 2 kHz for the same
simulated time (182 cycles). Both use the automatic step (no manual setting). Prints, after JIT
warm-up, the median wall time of ``simulate`` (11 runs), the steps taken, the automatic step against the
45.1 kHz mode (steps per period of the second mode) and, for the 22 kHz run, the change of the
mean speed when the step is halved twice (``convergence_check``: the step resolves the modes when
it changes the speed by well under 1 %). Run: python benchmarks/bench_ultrasonic.py
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from bench_modal import median_time  # noqa: E402  (warm-up, then the median of 11 runs)
from stickslip.config import load_preset  # noqa: E402
from stickslip.signals import changed_signal  # noqa: E402
from stickslip.simulate import convergence_check, simulate  # noqa: E402

CYCLES = 2000
SECOND_MODE = 45.1e3  # [Hz] Fig.6.19


def main() -> None:
    motor = load_preset("US-SPA")
    duration = CYCLES / motor.drive.frequency
    slow = motor.with_drive(changed_signal(motor.drive, frequency=2e3))
    runs = {"22 kHz": (motor, CYCLES), "2 kHz": (slow, round(duration * 2e3))}
    timings = {}
    for label, (candidate, periods) in runs.items():
        result = simulate(candidate, periods=periods)
        step = float(result.dataset.attrs["step"])
        seconds = median_time(lambda: simulate(candidate, periods=periods))
        timings[label] = seconds
        print(f"{label}: {periods} periods ({periods / candidate.drive.frequency * 1e3:.1f} ms), "
              f"{result.dataset.sizes['time'] - 1} steps of {step * 1e9:.0f} ns "
              f"({1 / (SECOND_MODE * step):.1f} per 45.1 kHz period), "
              f"{seconds:.3f} s, {result.metrics()['mean_speed'] * 1e3:.2f} mm/s")
    print(f"22 kHz / 2 kHz wall time: {timings['22 kHz'] / timings['2 kHz']:.2f}")
    check = convergence_check(motor, periods=300, halvings=2)
    changes = ", ".join(f"{c:.2%}" for c in check["relative_changes"])
    print(f"22 kHz, 300 periods, step halved twice from {check['steps'][0] * 1e9:.0f} ns: "
          f"speed changes {changes}")


if __name__ == "__main__":
    main()

"""stickslip: simulate, characterise and design piezoelectric inertia (stick-slip) motors.

    import stickslip
    motor = stickslip.load_preset("SPA35XS")
    result = stickslip.simulate(motor, periods=20)
    print(result.metrics())
    result.plot("spa35xs.png")
"""

__version__ = "0.1.0"

from .config import load_motor, load_preset, preset_names  # noqa: E402
from .identify import identify  # noqa: E402
from .protocols import Protocol, Step, load_protocol, run_protocol  # noqa: E402
from .signals import make_signal  # noqa: E402
from .simulate import Result, simulate  # noqa: E402

__all__ = ["Protocol", "Result", "Step", "identify", "load_motor", "load_preset",
           "load_protocol", "make_signal", "preset_names", "run_protocol", "simulate"]

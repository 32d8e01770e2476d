"""stickslip: simulate, characterise and design piezoelectric inertia (stick-slip) motors.

    import stickslip
    motor = stickslip.load_preset("SPA35XS")
    result = stickslip.simulate(motor, periods=20)
    print(result.metrics())
    result.plot("spa35xs.png")
"""

__version__ = "0.1.0"

# The public names are imported on first use (PEP 562): a command that needs a few modules
# does not pay for the others' imports (identification, protocols) at start-up.
_EXPORTS = {
    "load_motor": "config", "load_preset": "config", "preset_names": "config",
    "identify": "identify",
    "Protocol": "protocols", "Step": "protocols", "load_protocol": "protocols",
    "run_protocol": "protocols",
    "make_signal": "signals",
    "Result": "simulate", "simulate": "simulate",
}

__all__ = ["Protocol", "Result", "Step", "identify", "load_motor", "load_preset",
           "load_protocol", "make_signal", "preset_names", "run_protocol", "simulate"]


def __getattr__(name):
    if name in _EXPORTS:
        import importlib

        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'stickslip' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))

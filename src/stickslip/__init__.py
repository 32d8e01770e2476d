"""stickslip: simulate, characterise and design piezoelectric inertia (stick-slip) motors.

    import stickslip
    motor = stickslip.load_preset("SPA35XS")
    result = stickslip.simulate(motor, periods=20)
    print(result.metrics())
    result.plot("spa35xs.png")
"""

import importlib
import sys
import types

__version__ = "0.1.0"

# The public API, loaded on first use (PEP 562): `import stickslip` (and the command line, which
# imports it first) costs nothing beyond this file; each name imports only its own module.
_LAZY = {
    "Protocol": "protocols", "Result": "simulate", "Step": "protocols", "identify": "identify",
    "load_motor": "config", "load_preset": "config", "load_protocol": "protocols",
    "make_signal": "signals", "preset_names": "config", "run_protocol": "protocols",
    "simulate": "simulate",
}
__all__ = sorted(_LAZY)


def __getattr__(name):
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


class _Package(types.ModuleType):
    """The package module: ``stickslip.simulate`` and ``stickslip.identify`` stay the functions
    after their submodules are imported (importing a submodule sets it as an attribute of its
    package, which would hide the function of the same name)."""

    def __setattr__(self, name, value):
        if (_LAZY.get(name) == name and isinstance(value, types.ModuleType)
                and value.__name__ == f"{__name__}.{name}"):
            return  # the submodule stays reachable through sys.modules and `from ... import`
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package

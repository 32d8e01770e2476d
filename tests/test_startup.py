"""Start-up cost without timing it: what `import stickslip`, the command line and a `simulate
--json` run import (lazy imports, issue 11), the lazy public API, the run's columns against its
Dataset, the numpy-only refinements that replaced scipy.optimize in a run's set-up, and numba's
on-disk cache filled once by `stickslip compile`."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import stickslip

SOURCE = str(Path(stickslip.__file__).resolve().parents[1])
# Libraries no command may load before it needs them (the list, and the big ones
# behind them); numba and scipy too for the parser, which runs nothing.
HEAVY = {"xarray", "pandas", "matplotlib", "dask", "distributed", "fastapi", "plotly"}
NUMERIC = {"numba", "scipy"}


def loaded_after(code: str, *argv: str) -> tuple[list[str], str]:
    """(sorted top-level modules loaded, stdout) of ``code`` in a fresh interpreter; the code
    prints its output to stdout, the module list is read from stderr's last line."""
    env = dict(os.environ, PYTHONPATH=SOURCE + os.pathsep + os.environ.get("PYTHONPATH", ""),
               NUMBA_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    script = (code + "\nimport sys\nprint(sorted({m.split('.')[0] for m in sys.modules}), "
              "file=sys.stderr)\n")
    done = subprocess.run([sys.executable, "-c", script, *argv], env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return eval(done.stderr.strip().splitlines()[-1]), done.stdout  # a list literal


def test_import_stickslip_loads_no_numerical_library():
    modules, _ = loaded_after("import stickslip")
    assert not set(modules) & (HEAVY | NUMERIC | {"numpy"})


def test_the_parser_is_built_without_heavy_or_numerical_libraries():
    modules, _ = loaded_after("import stickslip.cli\nstickslip.cli.build_parser()")
    assert sorted(set(modules) & (HEAVY | NUMERIC | {"tqdm", "pint"})) == []


def test_simulate_json_runs_without_xarray_and_gives_the_dataset_metrics():
    modules, out = loaded_after("import sys\nfrom stickslip.cli import main\n"
                                "main(['simulate', '--periods', '3', '--json'])")
    assert sorted(set(modules) & HEAVY) == []
    payload = json.loads(out)
    from stickslip import load_preset, metrics, simulate

    result = simulate(load_preset("SPA35XS"), periods=3)
    from_dataset = metrics.summary(result.dataset)  # the xarray path
    for key, value in from_dataset.items():
        assert payload[key] == (value if value is None or not isinstance(value, float)
                                else pytest.approx(value, rel=1e-12, abs=0)), key


# -- the lazy public API (PEP 562) ---------------------------------------------------------------
def test_every_public_name_is_its_modules_object():
    import importlib

    for name in stickslip.__all__:
        module = importlib.import_module(f"stickslip.{stickslip._LAZY[name]}")
        assert getattr(stickslip, name) is getattr(module, name)
    assert set(stickslip.__all__) <= set(dir(stickslip))


def test_importing_a_submodule_keeps_the_function_of_the_same_name():
    import stickslip.identify.fit  # noqa: F401
    import stickslip.simulate  # noqa: F401

    assert callable(stickslip.simulate) and stickslip.simulate.__name__ == "simulate"
    assert callable(stickslip.identify) and stickslip.identify.__name__ == "identify"
    assert sys.modules["stickslip.simulate"].simulate is stickslip.simulate


@settings(max_examples=50, deadline=None)
@given(st.text(alphabet=st.characters(whitelist_categories=("Ll", "Lu", "Nd"),
                                      whitelist_characters="_"), min_size=1, max_size=20))
def test_an_unknown_name_is_an_attribute_error(name):
    if name in stickslip._LAZY or name in vars(stickslip) or hasattr(type(stickslip), name):
        return
    if (Path(stickslip.__file__).parent / name).exists() or \
            (Path(stickslip.__file__).parent / f"{name}.py").exists():
        return  # a submodule: importable by name, not part of the lazy API
    with pytest.raises(AttributeError, match=repr(name)):
        getattr(stickslip, name)


# -- a run's columns and its Dataset ------------------------------------------------------------
def test_columns_hold_what_the_dataset_holds():
    from stickslip import load_preset
    from stickslip.simulate import Columns, simulate

    result = simulate(load_preset("SPA35XS"), periods=2)
    columns = result._data
    assert isinstance(columns, Columns)
    early = result.metrics()  # from the columns, before any Dataset
    dataset = result.dataset
    assert result.metrics() == early  # from the Dataset, the same numbers
    assert set(dataset.data_vars) == set(columns.data)
    for name in dataset.data_vars:
        np.testing.assert_array_equal(dataset[name].values, columns[name].values)
        assert dataset[name].attrs == columns[name].attrs
    np.testing.assert_array_equal(dataset["time"].values, columns["time"].values)
    assert dataset.attrs == columns.attrs and "time" in columns and "nothing" not in columns


# -- numpy-only refinements of the run's set-up --------------------------------------------------
def test_largest_magnitude_finds_a_peak_between_samples():
    from stickslip.signals import largest_magnitude

    peak_time = 0.37123456789  # between two of the 11 samples, far from both
    times = np.linspace(0.0, 1.0, 11)
    value = largest_magnitude(lambda t: 2.5 - 4.0 * (t - peak_time) ** 2, times)
    assert value == pytest.approx(2.5, rel=1e-14)
    # |cos| of the sawtooth-like derivative 3·cos(2π·t): peak 3 at t = 0.5 (a sample) and 1.0
    assert largest_magnitude(lambda t: 3.0 * np.cos(2 * np.pi * t),
                             np.linspace(0.1, 0.9, 7)) == pytest.approx(3.0, rel=1e-14)


@settings(max_examples=100, deadline=None)
@given(root=st.floats(1e-6, 1.0 - 1e-6), slope=st.floats(1e-3, 1e6),
       curvature=st.floats(0.0, 10.0))
def test_crossing_meets_the_closed_form_root(root, slope, curvature):
    from stickslip.piezo import _crossing

    def gap(t):  # decreasing through its one root at `root`
        return slope * (root - t) - curvature * (t - root) ** 3

    found = _crossing(gap, 0.0, 1.0)
    assert gap(np.array([found]))[0] > 0 or found == 0.0  # never past the root
    # 4 ulp of bracket, and where rounding of the gap (≈ ulp of slope·t) leaves its sign open
    assert abs(found - root) <= 8 * np.finfo(float).eps * root + 4 * np.finfo(float).eps


def test_slew_window_ends_meet_the_ramp():
    """A current-limited amplifier ramps V = level + sign·(I_lim/C)·(t - start); the window ends
    where that ramp meets the command again (the gap there is rounding)."""
    from stickslip import load_preset
    from stickslip.piezo import slew_windows

    motor = load_preset("SPA35XS")
    windows = slew_windows(motor.drive, motor.amplifier, motor.actuator.capacitance)
    assert windows
    for window in windows:
        rate = motor.amplifier.slew_rate(motor.actuator.capacitance, window.sign)
        ramp = window.level + window.sign * rate * (window.end - window.start)
        command = float(motor.drive.voltage(window.end))
        assert math.isclose(command, ramp, rel_tol=0, abs_tol=1e-9 * motor.drive.amplitude)


# -- numba's cache, filled once -----------------------------------------------------------------
def test_compile_fills_the_cache_that_a_fresh_process_loads():
    from stickslip.kernel.cache import warm_up

    kernels, _ = warm_up()
    steppers = {k.name for k in kernels if k.name.startswith("stickslip.kernel.integrator.")}
    assert len(steppers) >= 2 and len(kernels) >= 3  # fixed step, error-controlled, batch
    assert all(kernel.signatures >= 1 for kernel in kernels)
    _, out = loaded_after("from stickslip.cli import main\nmain(['compile', '--json'])")
    fresh = json.loads(out)
    assert fresh["kernels"] and all(Path(p).is_dir() for p in fresh["cache_paths"])
    for kernel in fresh["kernels"]:  # everything loaded, nothing compiled again
        assert kernel["compiled"] == 0 and kernel["loaded"] == kernel["signatures"] >= 1, kernel

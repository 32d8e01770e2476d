"""Motor -> Result: compile, integrate with the kernel, wrap the arrays in an xarray Dataset."""

from __future__ import annotations

import concurrent.futures
from types import SimpleNamespace
from typing import TYPE_CHECKING

import numpy as np

from . import metrics
from .compile import CompiledMotor, RunState, checked_periods, compile_motor, free_oscillation
from .errors import ConfigError, SimulationError
from .kernel.integrator import CONTACT_DIVERGED, NON_FINITE, integrate, integrate_levels
from .motor import Motor
from .threads import one_blas_thread

if TYPE_CHECKING:
    import xarray as xr

DEFAULT_PERIODS = 20


class Result:
    """A simulated run: ``result.dataset`` (xarray), ``result.metrics()``, ``result.plot()``.

    ``result.final_state`` is where it ended: ``simulate(motor, start=result.final_state)``
    continues it. The dataset's time starts at 0 at the start of this run (attribute
    ``start_time``: when it started, counted from the first run it continues).
    """

    def __init__(self, dataset: xr.Dataset | Columns, motor: Motor,
                 final_state: RunState | None = None):
        self._data = dataset  # Columns until the Dataset is asked for (xarray loads then)
        self.motor = motor
        self.final_state = final_state

    @property
    def dataset(self) -> xr.Dataset:
        """The run as an xarray Dataset (variables over ``time``, units, the run's attributes)."""
        if isinstance(self._data, Columns):
            self._data = self._data.to_xarray()
        return self._data

    def metrics(self) -> dict:
        """Headline metrics of the run (:func:`stickslip.metrics.summary`, SI units), with the
        mechanism's own coordinate when the motor has one (``angular_speed``,
        ``tangential_speed``, ``angular_step``; ``output_speed``, ``output_step``:
        :func:`stickslip.mechanisms.mechanism_speeds`)."""
        from .mechanisms import mechanism_speeds
        from .mechanisms.transmission import end_stop_keys

        summary = metrics.summary(self._data)
        return {**summary, **mechanism_speeds(self.motor, summary["mean_speed"],
                                              summary["step_size"]),
                **end_stop_keys(self.motor, self._data)}

    def plot(self, path=None, **kwargs):
        """Displacement plot (:func:`stickslip.plotting.plot_displacements`)."""
        from .plotting import plot_displacements

        return plot_displacements(self.dataset, path=path, **kwargs)

    def to_netcdf(self, path) -> None:
        """Write the dataset to netCDF-4 with CF attributes (:mod:`stickslip.cf`)."""
        from .cf import to_netcdf

        to_netcdf(self.dataset, path, title=f"stickslip simulation of {self.motor.name}",
                  metrics=self.metrics())

    def __repr__(self) -> str:
        m = self.metrics()
        return (f"<Result {self._data.attrs['motor']} {self._data.attrs['signal']}: "
                f"mean speed {m['mean_speed'] * 1e3:.3g} mm/s, step {m['step_size'] * 1e6:.3g} µm>")


def simulate(motor: Motor, periods: int = DEFAULT_PERIODS, step: float | None = None,
             output_every: int = 1, progress=None, start: RunState | None = None,
             record="all", tolerance: float | None = None) -> Result:
    """Simulate ``periods`` drive periods from rest, or from ``start`` (the ``final_state`` of
    an earlier result: the run continues it exactly).

    By default the step is the fixed automatic step (compile.automatic_step), the Dataset
    uniform per segment. ``tolerance`` (e.g. :data:`stickslip.compile.DEFAULT_TOLERANCE`):
    the error-controlled kernel, which bounds each step's local error of the moving mass
    relative to the actuator's stroke; the Dataset then holds every step taken (non-uniform
    times: long steps while the moving mass sticks, short ones around slip). ``step`` [s]: that
    fixed step, halved only where the contact solve does not converge (then no tolerance).
    ``output_every``: every n-th step (and, error-controlled, each period's end) is stored.

    ``progress``: called as ``progress(steps_done, steps)`` while the stepper runs (a progress
    bar; the stepper then runs in a thread of its own). ``record``: which patterns keep their
    full-rate samples, ``"all"`` (default), ``"none"``, ``"every:N"`` or
    ``"window:START:STOP"``; anything but ``"all"`` streams the run in constant memory with
    its metrics per pattern (:mod:`stickslip.streaming`)."""
    from .streaming import parse_record, stream

    record = parse_record(record)
    if record.kind != "all":
        if output_every != 1:
            raise ConfigError(f"output_every={output_every}: a streamed run (record={record}) "
                              "keeps the recorded patterns at full rate")
        if tolerance is not None:
            raise ConfigError(f"tolerance: a streamed run (record={record}) takes the fixed "
                              "automatic step or --step")
        return stream(motor, checked_periods(periods), record, step, start, progress)
    compiled = compile_motor(motor, periods, step, start, tolerance)
    x, force, z, contacts = run_compiled(compiled, output_every, progress, final_state=True)
    offset = 0.0 if start is None else start.time
    forces, stuck, x_end = contacts
    final = RunState(offset + float(compiled.grid.time[-1]), x_end, (forces, stuck),
                     float(compiled.voltage[-1]), tuple(compiled.part.state_names))
    with one_blas_thread():  # small products over many samples: threads only cost
        dataset = dataset_columns(compiled, x, force, z, output_every)
    dataset.attrs["start_time"] = offset
    return Result(dataset, motor, final)


def convergence_check(motor: Motor, periods: int = DEFAULT_PERIODS, step: float | None = None,
                      halvings: int = 2) -> dict:
    """Mean speed at the step h and at h/2, h/4, ...: the relative change and observed order.

    ``step`` None starts from the automatic step. The last relative change estimates the error
    of the finest run; a change below 0.5 % from h to h/2 means h is fine for speeds.
    """
    compiled = compile_motor(motor, periods, step)
    h = float(compiled.grid.h_values.max())
    steps = [h / 2**k for k in range(halvings + 1)]
    speeds = [metrics.mean_speed(simulate(motor, periods, s).dataset) for s in steps]
    changes = [abs(b - a) / max(abs(b), 1e-300) for a, b in zip(speeds[:-1], speeds[1:])]
    orders = [float(np.log2(a / b)) if a > 0 and b > 0 else float("nan")
              for a, b in zip(changes[:-1], changes[1:])]
    return {"steps": steps, "mean_speeds": speeds, "relative_changes": changes,
            "observed_orders": orders}


PROGRESS_POLL = 0.1  # [s] between two reports of the steps done


def run_compiled(compiled: CompiledMotor, output_every: int = 1, progress=None,
                 final_state: bool = False, done: np.ndarray | None = None):
    """Run the kernel on a compiled motor: (x, force, z), and if asked the final state
    (contact forces and states, stuck flags, x); ``progress`` as for :func:`simulate`.
    ``done``: the int64 array the kernel counts its (base) steps in; with a second element the
    error-controlled kernel adds the substeps it rejected there.

    The error-controlled kernel (a compiled motor with ``levels``) stores the times of its
    records in ``compiled.record_time`` (what :func:`to_dataset` puts on the time axis)."""
    part, grid = compiled.part, compiled.grid
    try:
        done = np.zeros(1, dtype=np.int64) if done is None else done
        contacts = None if compiled.start is None else compiled.start.contacts
        if compiled.levels is None:
            function = integrate
            arguments = (grid.step_set, grid.h_values, *compiled.matrices, part.C_relative,
                         part.C_relative_position, compiled.inputs, part.initial_state,
                         part.law_ids, part.law_params, part.normal_force, part.normal_source,
                         output_every, done, contacts)
        else:
            function = integrate_levels
            arguments = (grid.step_set, grid.h_values, grid.time, compiled.levels,
                         compiled.inputs_midpoints, part.initial_state, part.C_relative,
                         part.C_relative_position, part.law_ids, part.law_params,
                         part.normal_force, part.normal_source, compiled.error_weights,
                         compiled.tolerance, output_every, np.isfinite(compiled.tolerance),
                         grid.steps_per_period, done, contacts, compiled.kinks,
                         compiled.predictions)
        if progress is None:
            outcome = function(*arguments)
        else:  # the stepper releases the GIL: this thread reads `done` while it runs
            with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
                future = pool.submit(function, *arguments)
                while not future.done():
                    progress(int(done[0]), grid.step_set.size)
                    concurrent.futures.wait([future], timeout=PROGRESS_POLL)
                outcome = future.result()
            progress(int(done[0]), grid.step_set.size)
    except ZeroDivisionError:  # the compiled kernel met a degenerate contact (zero gain, ...)
        raise SimulationError(f"{compiled.motor.name}: the contact solve divided by zero; the "
                              "contact parameters are degenerate for this step") from None
    if compiled.levels is None:
        x, force, z, status, failed, final = outcome
        compiled.record_time = None
    else:
        compiled.record_time, x, force, z, status, failed, final = outcome
    raise_for_status(status, failed, compiled)
    return (x, force, z, final) if final_state else (x, force, z)


def raise_for_status(status: int, failed_step: int, compiled: CompiledMotor) -> None:
    """Turn a kernel status into a one-line SimulationError naming the time and the likely cause."""
    if status == NON_FINITE:
        t = compiled.grid.time[failed_step]
        raise SimulationError(
            f"{compiled.motor.name}: the state became non-finite at t = {t:.6g} s; the "
            f"parameters are probably unstable (negative or zero damping with a negative "
            f"stiffness, or a step of {compiled.grid.h_values.max():.3g} s far too large)")
    if status == CONTACT_DIVERGED:
        t = compiled.grid.time[failed_step]
        raise SimulationError(
            f"{compiled.motor.name}: the friction force did not converge at t = {t:.6g} s; "
            f"check the friction parameters (σ1, Stribeck velocity) or give a smaller step")


def structure_outputs(part, x, piezo, friction) -> np.ndarray:
    """The structure's outputs (contact-point displacement and velocity, force into the
    housing) at the states ``x`` (rows) with the piezo and friction forces there."""
    piezo, friction = np.asarray(piezo)[:, None], np.asarray(friction)[:, None]
    return x @ part.C_out.T + piezo * part.D_piezo + friction * part.D_contact


class Columns:
    """A run's variables over time as plain arrays, what :func:`to_dataset` wraps in xarray:
    ``columns["name"].values`` and ``.attrs``, ``"name" in columns``, ``columns.attrs``, as a
    Dataset has them, enough for :mod:`stickslip.metrics` without importing xarray."""

    def __init__(self, data: dict, time: np.ndarray, attrs: dict):
        self.data = data  # name -> ("time", values, attributes)
        self.time = time
        self.attrs = attrs

    def __contains__(self, name) -> bool:
        return name in self.data or name == "time"

    def __getitem__(self, name):
        if name == "time":
            return SimpleNamespace(values=self.time, attrs={"units": "s"})
        _, values, attributes = self.data[name]
        return SimpleNamespace(values=values, attrs=attributes)

    def to_xarray(self) -> xr.Dataset:
        """The xarray Dataset of these columns (importing xarray)."""
        import xarray as xr

        return xr.Dataset(self.data, coords={"time": ("time", self.time, {"units": "s"})},
                          attrs=self.attrs)


def to_dataset(compiled: CompiledMotor, x, force, z, output_every: int = 1) -> xr.Dataset:
    """The kernel's arrays as an xarray Dataset over time, with units and the run's attributes."""
    return dataset_columns(compiled, x, force, z, output_every).to_xarray()


def dataset_columns(compiled: CompiledMotor, x, force, z, output_every: int = 1) -> Columns:
    """The variables and attributes of :func:`to_dataset`, as :class:`Columns`."""
    part, motor = compiled.part, compiled.motor
    index = slice(None, None, output_every)
    record_time = compiled.record_time
    if record_time is None:
        time = compiled.grid.time[index]
        voltage = compiled.voltage[index]
        piezo = compiled.piezo_force[index]
        command = compiled.command[index]
    else:
        time = record_time
        voltage, piezo, command = _between_steps(compiled, time)
    friction = force[:, 0]
    structure_out = structure_outputs(part, x, piezo, friction)
    current = motor.actuator.capacitance * (
        np.gradient(compiled.voltage, compiled.grid.time)[index] if record_time is None
        else np.gradient(voltage, time))
    names = dict(zip(part.state_names, x.T))
    variables = {
        "command_voltage": (command, "V", "commanded voltage"),
        "voltage": (voltage, "V", "voltage at the piezo terminals"),
        "current": (current, "A", "current into the piezo capacitance, C dV/dt"),
        "piezo_force": (piezo, "N", "actuator force source k·δ_free(V)"),
        "oscillating_displacement": (structure_out[:, 0], "m", "oscillating mass (contact point)"),
        "oscillating_velocity": (structure_out[:, 1], "m/s", "oscillating mass velocity"),
        "moving_displacement": (names["moving_displacement"], "m", "moving mass"),
        "moving_velocity": (names["moving_velocity"], "m/s", "moving mass velocity"),
        "friction_force": (friction, "N", "friction force against the relative velocity"),
        "housing_force": (structure_out[:, 2], "N", "force transmitted into the housing"),
        "bristle_deflection": (z[:, 0], "m", "friction state z"),
    }
    if "casing_displacement" in names:
        variables["casing_displacement"] = (names["casing_displacement"], "m", "casing")
    from .mechanisms import coordinate_attributes
    from .mechanisms.transmission import dataset_variables, normal_contact_index

    variables.update(dataset_variables(motor, part, x, force))  # backlash, end stops
    if motor.contact.active_separation is not None:
        normal = force[:, normal_contact_index(part)].copy()  # the normal contact
        if compiled.start is None:  # at rest, before the first step (a continued run has it)
            normal[0] = motor.contact.normal_force
        variables["normal_force"] = (normal, "N", "normal contact force (0: separated)")
    data = {
        key: ("time", values, {"units": unit, "long_name": long_name})
        for key, (values, unit, long_name) in variables.items()
    }
    drive = motor.drive
    attrs = {
        "motor": motor.name,
        "signal": drive.name,
        "frequency": drive.frequency,
        "amplitude": drive.amplitude,
        "dead_time": drive.dead_time,
        "direction": drive.direction,
        "period": drive.period,
        "periods": int(round((compiled.grid.time[-1]) / drive.period)),
        "step": float(compiled.grid.h_values.max()),  # the longest step
        "tolerance": compiled.tolerance if np.isfinite(compiled.tolerance) else 0.0,
        "friction_law": motor.contact.friction.name,
        "normal_force": motor.contact.normal_force,
        "free_oscillation_frequency": free_oscillation(motor, part),
        **coordinate_attributes(motor),
    }
    return Columns(data, time, attrs)


def _between_steps(compiled: CompiledMotor, time: np.ndarray):
    """(applied voltage, piezo force, commanded voltage) at record times inside the base steps:
    quadratic through each step's samples at its start, middle and end, as the kernel held them
    (the piezo force is the kernel's input; the command is evaluated)."""
    grid = compiled.grid
    k = np.clip(np.searchsorted(grid.time, time, side="right") - 1, 0, grid.step_set.size - 1)
    tau = (time - grid.time[k]) / grid.h_values[grid.step_set[k]]
    on_grid = np.isclose(tau, 0.0, atol=1e-9) | np.isclose(tau, 1.0, atol=1e-9)

    def quadratic(samples):  # samples at 0, 1/2, 1 of each base step: rows 2k, 2k+1, 2k+2
        u0, um, u1 = samples[2 * k], samples[2 * k + 1], samples[2 * k + 2]
        return u0 + tau * ((-3 * u0 + 4 * um - u1) + tau * (2 * u0 - 4 * um + 2 * u1))

    voltage_samples = np.empty(2 * grid.time.size - 1)
    voltage_samples[0::2] = compiled.voltage
    voltage_samples[1::2] = compiled.voltage_midpoints
    voltage = quadratic(voltage_samples)
    piezo = quadratic(compiled.inputs_midpoints[:, 0])
    per = grid.steps_per_period
    offset = grid.time[k % per] + tau * grid.h_values[grid.step_set[k]]
    command = compiled.motor.drive.voltage(offset)
    # On a grid time the command is the grid's own sample (a breakpoint's side).
    exact = np.clip(np.searchsorted(grid.time, time), 0, grid.time.size - 1)
    same = on_grid & np.isclose(grid.time[exact], time, rtol=0, atol=1e-12 * grid.time[-1])
    command[same] = compiled.command[exact[same]]
    voltage[same] = compiled.voltage[exact[same]]
    piezo[same] = compiled.piezo_force[exact[same]]
    return voltage, piezo, command

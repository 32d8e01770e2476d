"""Motor -> Result: compile, integrate with the kernel, wrap the arrays in an xarray Dataset."""

from __future__ import annotations

import concurrent.futures

import numpy as np
import xarray as xr

from . import metrics
from .compile import CompiledMotor, RunState, compile_motor, free_oscillation
from .errors import SimulationError
from .kernel.integrator import CONTACT_DIVERGED, NON_FINITE, integrate
from .motor import Motor

DEFAULT_PERIODS = 20


class Result:
    """A simulated run: ``result.dataset`` (xarray), ``result.metrics()``, ``result.plot()``.

    ``result.final_state`` is where it ended: ``simulate(motor, start=result.final_state)``
    continues it. The dataset's time starts at 0 at the start of this run (attribute
    ``start_time``: when it started, counted from the first run it continues).
    """

    def __init__(self, dataset: xr.Dataset, motor: Motor, final_state: RunState | None = None):
        self.dataset = dataset
        self.motor = motor
        self.final_state = final_state

    def metrics(self) -> dict:
        """Headline metrics of the run (:func:`stickslip.metrics.summary`, SI units), with the
        mechanism's own coordinate when the motor has one (``angular_speed``,
        ``tangential_speed``, ``angular_step``; ``output_speed``, ``output_step``:
        :func:`stickslip.mechanisms.mechanism_speeds`)."""
        from .mechanisms import mechanism_speeds

        summary = metrics.summary(self.dataset)
        return {**summary, **mechanism_speeds(self.motor, summary["mean_speed"],
                                              summary["step_size"])}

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
        return (f"<Result {self.dataset.attrs['motor']} {self.dataset.attrs['signal']}: "
                f"mean speed {m['mean_speed'] * 1e3:.3g} mm/s, step {m['step_size'] * 1e6:.3g} µm>")


def simulate(motor: Motor, periods: int = DEFAULT_PERIODS, step: float | None = None,
             output_every: int = 1, progress=None, start: RunState | None = None) -> Result:
    """Simulate ``periods`` drive periods from rest, or from ``start`` (the ``final_state`` of
    an earlier result: the run continues it exactly); ``step`` [s] None = automatic.

    ``progress``: called as ``progress(steps_done, steps)`` while the stepper runs (a progress
    bar; the stepper then runs in a thread of its own)."""
    compiled = compile_motor(motor, periods, step, start)
    x, force, z, contacts = run_compiled(compiled, output_every, progress, final_state=True)
    offset = 0.0 if start is None else start.time
    forces, stuck, x_end = contacts
    final = RunState(offset + float(compiled.grid.time[-1]), x_end, (forces, stuck),
                     float(compiled.voltage[-1]), tuple(compiled.part.state_names))
    dataset = to_dataset(compiled, x, force, z, output_every)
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
                 final_state: bool = False):
    """Run the kernel on a compiled motor: (x, force, z), and if asked the final state
    (contact forces and states, stuck flags, x); ``progress`` as for :func:`simulate`."""
    part, grid = compiled.part, compiled.grid
    try:
        done = np.zeros(1, dtype=np.int64)
        contacts = None if compiled.start is None else compiled.start.contacts
        arguments = (grid.step_set, grid.h_values, *compiled.matrices, part.C_relative,
                     part.C_relative_position, compiled.inputs, part.initial_state,
                     part.law_ids, part.law_params, part.normal_force, part.normal_source,
                     output_every, done, contacts)
        if progress is None:
            x, force, z, status, failed, final = integrate(*arguments)
        else:  # the stepper releases the GIL: this thread reads `done` while it runs
            with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
                future = pool.submit(integrate, *arguments)
                while not future.done():
                    progress(int(done[0]), grid.step_set.size)
                    concurrent.futures.wait([future], timeout=PROGRESS_POLL)
                x, force, z, status, failed, final = future.result()
            progress(int(done[0]), grid.step_set.size)
    except ZeroDivisionError:  # the compiled kernel met a degenerate contact (zero gain, ...)
        raise SimulationError(f"{compiled.motor.name}: the contact solve divided by zero; the "
                              "contact parameters are degenerate for this step") from None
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


def to_dataset(compiled: CompiledMotor, x, force, z, output_every: int = 1) -> xr.Dataset:
    """The kernel's arrays as an xarray Dataset over time, with units and the run's attributes."""
    part, motor = compiled.part, compiled.motor
    index = slice(None, None, output_every)
    time = compiled.grid.time[index]
    voltage = compiled.voltage[index]
    piezo = compiled.piezo_force[index]
    friction = force[:, 0]
    structure_out = x @ part.C_out.T + np.outer(piezo, part.D_piezo) + np.outer(friction,
                                                                                part.D_contact)
    current = motor.actuator.capacitance * np.gradient(compiled.voltage, compiled.grid.time)[index]
    names = dict(zip(part.state_names, x.T))
    variables = {
        "command_voltage": (compiled.command[index], "V", "commanded voltage"),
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
    if motor.contact.active_separation is not None:
        normal = force[:, -1].copy()  # the normal contact is the last contact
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
        "step": float(compiled.grid.h_values.max()),
        "friction_law": motor.contact.friction.name,
        "normal_force": motor.contact.normal_force,
        "free_oscillation_frequency": free_oscillation(motor, part),
        **_coordinate_attributes(motor),
    }
    return xr.Dataset(data, coords={"time": ("time", time, {"units": "s"})}, attrs=attrs)


def _coordinate_attributes(motor: Motor) -> dict:
    """The mechanism's coordinate q = scale·u as attributes (plots label it)."""
    from .mechanisms import coordinate_of

    coordinate = coordinate_of(motor)
    if getattr(motor, "mechanism", None) is None:
        return {}
    return {"coordinate": coordinate.name, "coordinate_unit": coordinate.unit,
            "coordinate_scale": coordinate.scale, "coordinate_display_unit":
            coordinate.display_unit, "coordinate_display_factor": coordinate.display_factor}

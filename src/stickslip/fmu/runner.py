"""The motor as a co-simulation slave: advance to any communication point on the kernel's steps.

:class:`CoSimulation` is what the FMU runs (it knows nothing of FMI, so it is tested and timed
on its own). Its kernel steps are those of ``stickslip simulate``: each drive period is compiled
once (``compile_motor`` over two periods, the first from the state the period starts in, the
second the periodic one) and every :meth:`CoSimulation.advance` runs a slice of that grid with
``run_compiled``, continuing from the :class:`~stickslip.compile.RunState` where the last slice
ended (as :mod:`stickslip.protocols` continues its steps: no restart transient).

* The importer's communication step never changes the kernel's step. A communication point
  that falls inside a kernel step is reached by running that step to its end; the outputs are
  interpolated linearly in time inside it (the kernel's own view of a step: first-order hold
  of the inputs). The kernel is then at most one step (a few µs) ahead of the importer.
* ``command`` (+1 the motor's own drive, -1 the drive reversed, 0 the applied voltage held) is
  read at the start of every drive period: a change acts at the next period boundary, so a
  pattern is never cut (latency at most one period).
* ``external_force`` [N] on the slider is held from the kernel step at which it was set (added
  to the motor's own constant, weight or external load).
* While the inputs hold, one kernel call runs to the end of the drive period and the next
  communication points read from it (``run_ahead``); a changed force re-runs the same steps
  from that call's start, so the trajectory does not depend on it.

Running the same command sequence through ``run_protocol`` (drive/reverse periods, a one-period
hold for each held period) gives the same kernel steps and the same trajectory to rounding.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..compile import CompiledMotor, RunState, TimeGrid, compile_motor
from ..errors import ConfigError
from ..limits import PHYSICAL_RANGES
from ..motor import Load, Motor
from ..signals import TabulatedSignal
from ..simulate import run_compiled, structure_outputs
from ..units import real

COMMANDS = {1: "forward", -1: "backward", 0: "hold"}
# Outputs of the slave: name -> (unit, description).
OUTPUTS = {
    "slider_position": ("m", "moving mass (slider) position"),
    "slider_velocity": ("m/s", "moving mass (slider) velocity"),
    "oscillating_mass_position": ("m", "oscillating mass (contact point) position"),
    "oscillating_mass_velocity": ("m/s", "oscillating mass (contact point) velocity"),
    "friction_force": ("N", "friction force of the drive contact"),
    "housing_force": ("N", "force transmitted into the housing"),
    "voltage": ("V", "voltage at the piezo terminals"),
    "current": ("A", "current into the piezo capacitance, C dV/dt over the kernel step"),
}
# A communication point within this fraction of the shortest kernel step of a grid point is on it.
_ON_POINT = 1e-6


def with_force_input(motor: Motor) -> Motor:
    """``motor`` with its slider load as a time-varying external force, the kernel's input
    column the FMU's ``external_force`` is added to (a constant force or a weight becomes that
    constant history; a spring load is part of the linear dynamics and cannot be combined)."""
    load = motor.slider.load
    if load.kind == "external":
        return motor
    if load.kind == "spring":
        raise ConfigError(
            "slider.load: a spring load cannot be combined with the FMU's external_force input; "
            "remove it from the motor and close the spring through external_force in the "
            "importing model")
    constant = motor.slider.constant_force()  # the constant force or the weight, 0 for none
    history = Load("external", history=lambda t: np.full(np.shape(t), constant))
    return motor.replace(slider=dataclasses.replace(motor.slider, load=history))


@dataclasses.dataclass
class _Period:
    """One drive period on the grid of a compiled master: steps ``first``..``first + steps``."""

    master: CompiledMotor
    first: int
    steps: int
    offset: float  # absolute time of the master's time 0 for this period


@dataclasses.dataclass
class _Run:
    """One kernel run over master steps ``start``..``stop``: the states (rows of ``x``) and
    friction forces at its points, the state at its end, the external force it held."""

    chunk: CompiledMotor
    start: int
    stop: int
    x: np.ndarray
    friction: np.ndarray
    final: RunState | None
    force: float


class CoSimulation:
    """The motor from rest, advanced by :meth:`advance` to increasing communication points.

    ``step`` [s] fixes the kernel step (None: the automatic step of ``stickslip simulate``);
    ``command`` is the drive command of the first period (:meth:`set_command`). After
    :meth:`advance` the outputs (:data:`OUTPUTS`) are in :attr:`outputs`.

    ``run_ahead``: while the external force holds from one communication point to the next,
    the kernel runs on to the end of the drive period in one call and the next points read
    their outputs from that run; a force that changes re-runs the kernel from that run's start
    to where the importer is (the same steps, the same trajectory) and goes on from there.
    False runs the kernel only to each point (a kernel call per point).
    """

    def __init__(self, motor: Motor, step: float | None = None, command: int = 1,
                 run_ahead: bool = True):
        self.motor = motor
        self.step = step
        self.run_ahead = bool(run_ahead)
        self._driven = {1: with_force_input(motor)}
        # the motor's own external load: a history to evaluate, or a constant (fast path)
        self._own_history = motor.slider.load.kind == "external"
        self._own_constant = motor.slider.constant_force()
        self._driven[-1] = self._driven[1].with_drive(self._driven[1].drive.reversed())
        self.command = 1
        self.set_command(command)
        self.external_force = 0.0
        self.time = 0.0  # where the kernel is [s], >= the last communication point
        self.state: RunState | None = None  # None: at rest
        self._period: _Period | None = None
        self._done = 0  # steps of the current period done
        self._mode: int | None = None  # the command the master was compiled for
        self._master: CompiledMotor | None = None
        first = self._begin(self.command)  # compiled now: a motor it cannot run fails at once
        rest = first.master.part.initial_state[None, :]
        master = first.master
        at_rest = CompiledMotor(master.motor, master.part,
                                TimeGrid(master.grid.time[:1], master.grid.step_set[:0],
                                         master.grid.h_values, 1),
                                master.command[:1], master.voltage[:1], master.piezo_force[:1],
                                master.matrices)
        self._slider = master.part.state_names.index("moving_displacement")
        # the kernel run the outputs come from, and the index of the current point in it
        self._rows = (_Run(at_rest, 0, 0, rest, np.zeros(1), None, 0.0), 0)
        self._ahead: _Run | None = None  # a run past the current point, inputs held
        self._steady = False  # the external force is the one of the last communication point
        self._force_before = self.external_force
        self._time_before = 0.0  # the grid point before the kernel's current one
        self._last_target = 0.0
        self._last = self._interpolate(0.0)

    # -- commands ---------------------------------------------------------------------------
    def set_command(self, command) -> None:
        """+1 the motor's drive, -1 the drive reversed, 0 hold the applied voltage; from the
        next drive period on."""
        if isinstance(command, bool) or command not in COMMANDS:
            raise ConfigError(f"drive_command: must be 1 (forward), -1 (backward) or 0 (hold), "
                              f"got {command!r}")
        self.command = int(command)

    def set_external_force(self, force) -> None:
        """The external force on the slider [N], from the kernel's current step on; finite and
        within the range a motor file's load force takes."""
        value = real(force, "external_force")
        limit = PHYSICAL_RANGES["force"][1]
        if not abs(value) <= limit:
            raise ConfigError(f"external_force: must be finite and within ±{limit:g} N, "
                              f"got {value!r}")
        self.external_force = value

    # -- stepping ---------------------------------------------------------------------------
    def advance(self, target: float) -> dict:
        """Run the kernel to the first grid point at or after ``target`` [s] (from the start)
        and return the outputs at ``target``."""
        if not np.isfinite(target) or target < self._last_target - self._tolerance():
            raise ConfigError(f"communication point {target!r} s is before the last one "
                              f"({self._last_target:.9g} s)")
        self._last_target = float(target)
        self._steady = self.run_ahead and self.external_force == self._force_before
        self._force_before = self.external_force
        while self.time < target - self._tolerance():
            if self._done == self._period.steps:
                self._begin(self.command)
            self._run_to(target)
        return self._interpolate(target)

    @property
    def outputs(self) -> dict:
        """The outputs at the last communication point (after :meth:`advance`)."""
        return self._last

    def _tolerance(self) -> float:
        return self._on_point

    def _begin(self, command: int) -> _Period:
        """Start the next drive period under ``command``: the master's periodic second period
        when the command is unchanged, else a master compiled from the current state."""
        if self._mode == command:
            master, per = self._master, self._master.grid.steps_per_period
            self._period = _Period(master, per, per, self.time - float(master.grid.time[per]))
        else:
            # Two periods: the first from where this one starts (the amplifier slewing from
            # the last voltage), the second periodic, as simulate and run_protocol compile them.
            master = compile_motor(self._driven_motor(command), 2, self.step, self.state)
            # the chunks' linear part: the master's, with the state each chunk starts from
            master.part = dataclasses.replace(master.part)
            self._master, self._mode = master, command
            self._on_point = _ON_POINT * float(master.grid.h_values.min())
            self._period = _Period(master, 0, master.grid.steps_per_period, self.time)
        self._done = 0
        return self._period

    def _driven_motor(self, command: int) -> Motor:
        if command in self._driven:
            return self._driven[command]
        level = 0.0 if self.state is None else self.state.voltage
        period = self.motor.drive.period
        held = TabulatedSignal(times=(0.0, period), voltages=(level, level))
        return self._driven[1].with_drive(held)

    def _run_to(self, target: float) -> None:
        """Move to the first grid point at or after ``target`` within the current period."""
        period = self._period
        grid = period.master.grid
        start = period.first + self._done
        end = period.first + period.steps
        stop = int(np.searchsorted(grid.time, target - period.offset - self._tolerance(),
                                   side="left"))
        stop = min(max(stop, start + 1), end)
        ahead = self._ahead
        if ahead is not None and ahead.force != self.external_force:
            # the force changed: the state where the importer is, from the run it left
            self.state = self._kernel(ahead.start, start, ahead.force).final
            ahead = self._ahead = None
        if ahead is None:
            # inputs held since the last point: run on to the period's end (the kernel is
            # called once per period), else only to this point
            ahead = self._kernel(start, end if self._steady else stop, self.external_force)
        self._done = stop - period.first
        self.time = float(grid.time[stop] + period.offset)
        self._time_before = float(grid.time[stop - 1] + period.offset)
        self._rows = (ahead, stop - ahead.start)
        if stop == ahead.stop:  # its end reached: the state there is the kernel's final state
            self.state, self._ahead = ahead.final, None
        else:
            self._ahead = ahead

    def _kernel(self, start: int, stop: int, force: float) -> "_Run":
        """Run the kernel over the current period's master steps ``start``..``stop`` from
        :attr:`state` (the state at ``start``) with the external ``force`` [N]."""
        period = self._period
        master, grid = period.master, period.master.grid
        part = master.part
        if self.state is not None:
            part.initial_state = self.state.state
        chunk_times = grid.time[start:stop + 1]
        if self._own_history:
            external = (self.motor.slider.load.external_force(chunk_times + period.offset)
                        + force)
        else:
            external = np.full(chunk_times.size, self._own_constant + force)
        chunk = CompiledMotor(
            master.motor, part,
            TimeGrid(chunk_times, grid.step_set[start:stop], grid.h_values,
                     grid.steps_per_period),
            master.command[start:stop + 1], master.voltage[start:stop + 1],
            master.piezo_force[start:stop + 1], master.matrices, external, self.state)
        x, friction, _, (forces, stuck, x_end) = run_compiled(chunk, final_state=True)
        final = RunState(float(grid.time[stop] + period.offset), x_end, (forces, stuck),
                         float(chunk.voltage[-1]), tuple(part.state_names))
        return _Run(chunk, start, stop, x, friction[:, 0], final, force)

    def _output_rows(self) -> np.ndarray:
        """The outputs (:data:`OUTPUTS`, in order) at the kernel's grid point and the one
        before it (only the first at rest): one row each."""
        run, index = self._rows
        points = slice(max(index - 1, 0), index + 1)
        x, friction = run.x[points], run.friction[points]
        voltage, times = run.chunk.voltage, run.chunk.grid.time
        structure = structure_outputs(run.chunk.part, x, run.chunk.piezo_force[points],
                                      friction)
        rows = np.empty((x.shape[0], len(OUTPUTS)))
        rows[:, 0:2] = x[:, self._slider:self._slider + 2]
        rows[:, 2:4] = structure[:, 0:2]
        rows[:, 4] = friction
        rows[:, 5] = structure[:, 2]
        rows[:, 6] = voltage[points]
        # the current of the step ending at the point, C dV/dt (0 at rest)
        rows[:, 7] = (self.motor.actuator.capacitance * (voltage[index] - voltage[index - 1])
                      / (times[index] - times[index - 1]) if index > 0 else 0.0)
        return rows

    def _interpolate(self, target: float) -> dict:
        """Outputs at ``target``, linear between the last two grid points (exact on them);
        the current is the one of the kernel step ``target`` falls in."""
        rows = self._output_rows()
        t0, t1 = self._time_before, self.time
        if rows.shape[0] == 1 or t1 <= t0 or abs(target - t1) <= self._tolerance():
            values = rows[-1]
        else:
            weight = min(max((target - t0) / (t1 - t0), 0.0), 1.0)
            values = rows[0] + weight * (rows[1] - rows[0])
        self._last = dict(zip(OUTPUTS, values.tolist()))
        return self._last

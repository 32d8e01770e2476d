"""Noise of a simulated motor: force into the housing -> housing model -> sound level (§6.1-6.2).

The estimate follows the thesis' measurement (§6.1.1: sound level meter 30 cm from the motor,
dBA) with the simulator in place of the motor:

1. **Steady-state record.** The motor runs from rest for its settling periods (five decay times
   of the slowest stuck mode, as for every steady-state speed in stickslip); they are dropped and
   an integer number of drive periods is kept, so the spectrum is a line spectrum and its lines
   fall on multiples of 1/(record length): a periodic regime only has lines at k/period, a
   subharmonic regime shows between them.
2. **Sources.** The force into the housing is the solid path, the main contributor (§6.1.2,
   Fig.6.5: 92 dBA fixed-actuator against 82 dBA through the friction interface). With
   ``include_friction`` the friction force is added as the secondary path: it reaches the same
   housing through the slider's guidance, so both forces are summed in time (coherently) before
   filtering; the level of each path alone is reported too.
3. **Housing model**, the transfer ``H(f)`` from that force to the sound pressure at the reference
   distance, up to the one constant a calibration fixes:

   - :class:`RigidHousing` (default): a housing small against the wavelength (35 mm against
     0.34 m at 1 kHz) moves as one rigid body and radiates as a compact dipole, whose far-field
     pressure is proportional to the time derivative of the force it exerts (Curle's compact
     dipole; a rigid sphere of radius a moving at velocity U gives p = ρ0·c·k²a³·U/(2r), i.e.
     ∝ ω·acceleration ∝ ω·F/M). So ``|H| = f/1 kHz``: +6 dB per octave, 1 at 1 kHz. A flat
     "pressure ∝ force" model would weigh the low drive harmonics as much as the ringing of the
     stick-slip transitions (the "hammer blows" of Fig.6.8), which a small radiator does not.
   - :class:`ModalHousing`: the housing's own modes (the "modal landscape" a shock hammer shows
     in Fig.6.10), each radiating as a baffled plate, pressure ∝ its surface acceleration:
     ``H(f) = Σ gain_i·f²/(f_i² − f² + j·f·f_i/Q_i)``, the accelerance of mode i (∝ f² below
     it, gain·Q at it, → −gain above it).
   - :class:`MeasuredHousing`: a measured FRF, pressure per force (hammer + microphone), read from
     a CSV file by :func:`read_housing_frf`.
   - :class:`stickslip.housing.RadiatingHousing`: a rigid body plus modes (modal mass, frequency,
     Q), each radiating with the efficiency of a compact body of the housing's radius, which
     falls as (ka)^(2n+2) below ka ≈ 1 (docs/noise.md); SPA-noise's housing is identified on
     Fig.6.5 and Fig.6.10 (``data/housing-SPA-noise.toml``), the Fig.6.12 bench it was heard on
     in Fig.6.13 on Fig.6.13's levels (``data/housing-SPA-noise-bench.toml``).

   Levels depend on |H| only: every force passes through the same H and is summed first.
4. **Level.** The one-sided RMS line spectrum of the filtered force is weighted line by line
   (:func:`stickslip.acoustics.weighted_level`), in the third-octave bands 10 Hz–20 kHz; lines
   outside the bands' outer edges (8.9 Hz, 22.4 kHz) are inaudible and left out. The distance law
   is Eq.6.3 (pressure ∝ 1/r: doubling the distance −6.02 dB).

Absolute levels need one measured level (:class:`Calibration`, e.g. ``"80dBA:x2@1kHz"``: 80 dBA at
30 cm with x² at 1 kHz): the model's prediction for that signal is shifted onto the measurement and
every other prediction by the same number of dB. Without it the scale is arbitrary — 1 N of
filtered force reads as 1 Pa at 30 cm — and the estimate says so (``calibrated: false``, levels in
"dB re arbitrary"): only differences between estimates mean something.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from . import acoustics
from .errors import ConfigError, FileFormatError, unknown_name
from .tabular import header_cell, read_rows
from .experiments.batch import settling_periods
from .compile import checked_periods
from .motor import Motor
from .signals import SIGNALS, Signal, make_signal
from .simulate import simulate
from .units import bounded, expect, positive, quantity

REFERENCE_DISTANCE = 0.3  # [m] source-microphone distance of every measurement (§6.1.1, Eq.6.3)
# assumption: the free-field 1/r law (Eq.6.3) of a small source is not meant closer than 1 mm
# nor beyond 10 km; outside, levels overflow or mean nothing.
DISTANCE_RANGE = (1e-3, 1e4)  # [m]
# assumption: a housing transfer (pressure per force) beyond 1e30 is no housing; it would
# overflow the squared spectra (dBA = inf, written as null).
MAX_HOUSING_MAGNITUDE = 1e30
RECORD_PERIODS = 8  # drive periods analysed after settling
# A line is significant (counts for the acoustic fundamental) within this many dB of the loudest
# one: the dynamic range of a spectrum analyser's display, far above the numerical floor of a
# periodic record (lines off the multiples of 1/period are > 100 dB down). x² + delay at 800 Hz
# has its 400 Hz line 42 dB below its loudest (the 2.4 kHz ringing).
SIGNIFICANT_LINE = 60.0  # [dB]
RIGID_REFERENCE_FREQUENCY = 1000.0  # [Hz] where the rigid housing's |H| is 1
_LOWEST_AUDIBLE = acoustics.third_octave_bands()[0].lower  # 8.9 Hz
_HIGHEST_AUDIBLE = acoustics.third_octave_bands()[-1].upper  # 22.4 kHz
HEARING_LIMIT = 20e3  # [Hz] §6.1.1: above 20 kHz sound is ultrasonic, no longer heard (§6.2.4)
WEIGHTINGS = {"dBA": "A", "dB": "Z"}  # unit of a measured level -> its frequency weighting


# -- housing models ----------------------------------------------------------------------------
@dataclass(frozen=True)
class RigidHousing:
    """Compact rigid radiator: pressure ∝ dF/dt, ``|H| = f/1 kHz`` (module docstring, item 3)."""

    name = "rigid"

    def gain(self, frequency) -> np.ndarray:
        """Housing gain |H(f)| at ``frequency`` [Hz]."""
        return np.asarray(frequency, dtype=float) / RIGID_REFERENCE_FREQUENCY


@dataclass(frozen=True)
class HousingMode:
    """One housing mode: natural ``frequency`` [Hz], quality factor, radiation ``gain``."""

    frequency: float
    quality: float
    gain: float = 1.0

    def __post_init__(self):
        positive(self.frequency, "housing mode frequency")
        positive(self.quality, "housing mode quality")
        if not math.isfinite(self.gain) or self.gain == 0:
            raise ConfigError(f"housing mode gain: must be finite and non-zero, got {self.gain:g}")


@dataclass(frozen=True)
class ModalHousing:
    """Housing modes radiating as baffled plates: ``H = Σ g·f²/(f_i² − f² + j f f_i/Q)``."""

    modes: tuple[HousingMode, ...]
    name = "modes"

    def __post_init__(self):
        if not self.modes:
            raise ConfigError("housing: a modal housing needs at least one mode")

    def gain(self, frequency) -> np.ndarray:
        """Housing gain |H(f)| at ``frequency`` [Hz]."""
        f = np.asarray(frequency, dtype=float)
        response = np.zeros(f.shape, dtype=complex)
        for mode in self.modes:
            fi = mode.frequency
            response += mode.gain * f**2 / (fi**2 - f**2 + 1j * f * fi / mode.quality)
        return np.abs(response)


@dataclass(frozen=True)
class MeasuredHousing:
    """A measured FRF magnitude |p/F| on increasing ``frequency`` [Hz] (linear, not dB).

    Between measured points |H| is interpolated linearly in dB over log frequency (straight on a
    Bode plot); outside the measured range it is held at the nearest measured value.
    """

    frequency: np.ndarray = field(repr=False)
    magnitude: np.ndarray = field(repr=False)
    source: str = "measured FRF"
    name = "measured"

    def gain(self, frequency) -> np.ndarray:
        """Housing gain |H(f)| at ``frequency`` [Hz]."""
        with np.errstate(divide="ignore"):
            decibels = 20 * np.log10(self.magnitude)
        interpolated = np.interp(np.log(np.asarray(frequency, dtype=float)),
                                 np.log(self.frequency), decibels)
        return 10 ** (interpolated / 20)


def read_housing_frf(path) -> MeasuredHousing:
    """A measured housing FRF from a CSV file with a header line.

    Columns: ``frequency`` [Hz] (a unit in brackets is converted: ``frequency[kHz]``), strictly
    increasing and > 0; ``magnitude``, linear (pressure per force, >= 0), or ``magnitude[dB]``
    (20·log10 of it); an optional ``phase`` column is accepted and not used (levels depend on |H|
    only). Lines starting with ``#`` are comments. Errors name the file, the line and the column.
    """
    source, rows = read_rows(path, "a header 'frequency,magnitude'")
    header_line, header = rows[0]
    columns = {}  # name -> (index, unit)
    for index, cell in enumerate(header):
        parsed = header_cell(cell)
        if parsed and parsed[0].lower() in ("frequency", "magnitude", "phase"):
            columns[parsed[0].lower()] = (index, parsed[1])
    for required in ("frequency", "magnitude"):
        if required not in columns:
            found = ", ".join(cell.strip() for cell in header)
            raise FileFormatError(
                f"{source}:{header_line}: missing column {required!r} (header: {found})")
    frequency_index, frequency_unit = columns["frequency"]
    scale = quantity(f"1 {frequency_unit}", "Hz", f"{source}:{header_line}: column frequency") \
        if frequency_unit else 1.0
    magnitude_index, magnitude_unit = columns["magnitude"]
    in_db = magnitude_unit.lower() == "db"
    frequencies, magnitudes = [], []
    for number, row in rows[1:]:
        frequency = _cell(row, frequency_index, source, number, "frequency") * scale
        magnitude = _cell(row, magnitude_index, source, number, "magnitude")
        if not frequency > 0:
            raise FileFormatError(f"{source}:{number}: frequency must be > 0 Hz, got {frequency:g}")
        if frequencies and not frequency > frequencies[-1]:
            raise FileFormatError(
                f"{source}:{number}: frequency {frequency:g} Hz is not above the previous "
                f"{frequencies[-1]:g} Hz; frequencies must increase")
        if not in_db and magnitude < 0:
            raise FileFormatError(
                f"{source}:{number}: magnitude must be >= 0 (linear), got {magnitude:g}; "
                f"write the header magnitude[dB] for levels")
        linear = 10 ** (min(magnitude, 1e4) / 20) if in_db else magnitude
        if not linear <= MAX_HOUSING_MAGNITUDE:
            raise FileFormatError(
                f"{source}:{number}: magnitude {magnitude:g}{' dB' if in_db else ''} is beyond "
                f"{MAX_HOUSING_MAGNITUDE:g} (linear), not a housing transfer")
        frequencies.append(frequency)
        magnitudes.append(linear)
    if len(frequencies) < 2:
        raise FileFormatError(f"{source}: needs at least two data lines, got {len(frequencies)}")
    return MeasuredHousing(np.array(frequencies), np.array(magnitudes), source=str(source))


def _cell(row, index, source, number, column) -> float:
    cell = row[index].strip() if index < len(row) else ""
    if not cell:
        raise FileFormatError(f"{source}:{number}: missing value in column {column!r}")
    try:
        value = float(cell)
    except ValueError:
        raise FileFormatError(f"{source}:{number}: column {column!r}: {cell!r} is not a number") \
            from None
    if not math.isfinite(value):
        raise FileFormatError(f"{source}:{number}: column {column!r} must be finite, got {cell!r}")
    return value


def read_housing_modes(path):
    """Housing modes from a TOML file: ``[[mode]]`` tables with ``frequency`` (unit allowed),
    ``quality`` and an optional ``gain`` (default 1): a :class:`ModalHousing`.

    With top-level ``mass`` and ``radius`` the file is a radiating housing
    (:class:`stickslip.housing.RadiatingHousing`: rigid body plus modes, each with ``frequency``,
    ``quality`` and ``modal_mass``, and the radiation efficiency of a compact body); an optional
    top-level ``source`` says where its values come from.
    """
    from .config import read_toml

    content = read_toml(path)
    if "mass" in content or "radius" in content:
        return _read_radiating_housing(path, content)
    unknown = set(content) - {"mode", "source"}
    if unknown:
        raise FileFormatError(f"{path}: unknown key {sorted(unknown)[0]!r} (a modal housing has "
                              f"[[mode]] tables; a radiating one mass and radius)")
    parsed = [HousingMode(
        frequency=quantity(mode["frequency"], "Hz", f"{path}: mode {number} frequency"),
        quality=quantity(mode["quality"], "", f"{path}: mode {number} quality"),
        gain=quantity(mode.get("gain", 1.0), "", f"{path}: mode {number} gain"))
        for number, mode in _mode_tables(path, content, {"gain"}, required=True)]
    return ModalHousing(tuple(parsed))


def _mode_tables(path, content, optional: set, *, required: bool):
    """(number, table) of the ``[[mode]]`` tables, each with frequency and quality."""
    modes = content.get("mode", [] if not required else None)
    if not isinstance(modes, list) or (required and not modes):
        raise FileFormatError(f"{path}: expected [[mode]] tables with frequency and quality")
    keys = {"frequency", "quality"} | optional
    for number, mode in enumerate(modes, start=1):
        if not isinstance(mode, dict):
            raise FileFormatError(f"{path}: mode {number} must be a [[mode]] table")
        missing = [key for key in sorted(keys - {"gain", "order"}) if key not in mode]
        if missing:
            raise FileFormatError(f"{path}: mode {number} has no {missing[0]!r}")
        unknown = set(mode) - keys
        if unknown:
            raise FileFormatError(f"{path}: mode {number}: unknown key {sorted(unknown)[0]!r}")
    return list(enumerate(modes, start=1))


def _order(path, number, order) -> int:
    if isinstance(order, bool) or order not in (0, 1, 2):
        raise FileFormatError(f"{path}: mode {number} order must be 0 (monopole), 1 (dipole) or "
                              f"2 (quadrupole), got {order!r}")
    return int(order)


def _read_radiating_housing(path, content):
    from .housing import RadiatingHousing, RadiatingMode

    unknown = set(content) - {"mass", "radius", "mode", "source"}
    if unknown:
        raise FileFormatError(f"{path}: unknown key {sorted(unknown)[0]!r} (a radiating housing "
                              f"has mass, radius, source and [[mode]] tables)")
    for key in ("mass", "radius"):
        if key not in content:
            raise FileFormatError(f"{path}: a radiating housing needs {key!r} with "
                                  f"{'mass' if key == 'radius' else 'radius'}")
    modes = tuple(RadiatingMode(
        frequency=quantity(mode["frequency"], "Hz", f"{path}: mode {number} frequency"),
        quality=quantity(mode["quality"], "", f"{path}: mode {number} quality"),
        modal_mass=quantity(mode["modal_mass"], "kg", f"{path}: mode {number} modal_mass"),
        order=_order(path, number, mode.get("order", 0)))
        for number, mode in _mode_tables(path, content, {"modal_mass", "order"}, required=False))
    return RadiatingHousing(mass=quantity(content["mass"], "kg", f"{path}: mass"),
                            radius=quantity(content["radius"], "m", f"{path}: radius"),
                            modes=modes, source=str(content.get("source", "")))


def load_housing(path):
    """A housing model from a file: a measured FRF (.csv) or a list of modes (.toml; with
    ``mass`` and ``radius`` a radiating housing); or the name of a shipped housing
    (:func:`stickslip.housing.preset_housing`, e.g. ``SPA-noise-bench``)."""
    from .housing import preset_housing_names, shipped_housing_file

    if isinstance(path, str) and path in preset_housing_names():  # listed once: read it here
        return read_housing_modes(shipped_housing_file(path))
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        return read_housing_frf(path)
    if suffix == ".toml":
        return read_housing_modes(path)
    raise FileFormatError(f"{path}: a housing is a .csv FRF, a .toml list of modes or a shipped "
                          f"housing ({', '.join(preset_housing_names())}), got "
                          f"{suffix or 'no suffix'!r}")


# -- calibration -------------------------------------------------------------------------------
_CALIBRATION = re.compile(
    r"^\s*(?P<level>[-+]?\d+(?:\.\d*)?|[-+]?\.\d+)\s*(?P<unit>dBA|dB)\s*"
    r"(?:@\s*(?P<distance>[^:]+?))?\s*:\s*(?P<signal>[A-Za-z0-9_-]+)\s*@\s*(?P<frequency>.+?)\s*$")


@dataclass(frozen=True)
class Calibration:
    """One measured level that puts every prediction on an absolute scale.

    ``level`` [dB] measured with ``weighting`` ("A" for dBA, "Z" for unweighted dB) at
    ``distance`` [m] while the motor ran ``signal`` (a registered name, with its default dead
    time) at ``frequency`` [Hz] and at the voltage of the runs it calibrates.
    """

    level: float
    signal: str
    frequency: float
    weighting: str = "A"
    distance: float = REFERENCE_DISTANCE

    def __post_init__(self):
        if self.signal not in SIGNALS:
            raise unknown_name("calibration signal", self.signal, SIGNALS)
        if self.weighting not in WEIGHTINGS.values():
            raise unknown_name("calibration weighting", self.weighting, WEIGHTINGS.values())
        positive(self.frequency, "calibration frequency")
        bounded(self.distance, "calibration distance", *DISTANCE_RANGE, "m")
        if not math.isfinite(self.level):
            raise ConfigError(f"calibration level: must be finite, got {self.level!r}")

    @classmethod
    def parse(cls, text: str) -> "Calibration":
        """``"LEVEL{dBA|dB}[@DISTANCE]:SIGNAL@FREQUENCY"``, e.g. ``"80dBA:x2@1kHz"``,
        ``"77 dB @ 50cm : x2-delay @ 800 Hz"``; the distance defaults to 30 cm."""
        match = _CALIBRATION.match(str(text))
        if not match:
            raise ConfigError(
                f"calibration: cannot read {text!r}; expected LEVEL[dBA|dB][@DISTANCE]:"
                f"SIGNAL@FREQUENCY, e.g. 80dBA:x2@1kHz")
        distance = match.group("distance")
        return cls(level=float(match.group("level")), signal=match.group("signal"),
                   frequency=quantity(match.group("frequency"), "Hz", "calibration frequency"),
                   weighting=WEIGHTINGS[match.group("unit")],
                   distance=REFERENCE_DISTANCE if distance is None
                   else quantity(distance, "m", "calibration distance"))

    def __str__(self) -> str:
        unit = "dBA" if self.weighting == "A" else "dB"
        return (f"{self.level:g}{unit}@{self.distance:g}m:{self.signal}@"
                f"{self.frequency:g}Hz")

    def drive(self, motor: Motor) -> Signal:
        """The calibration signal at ``motor``'s drive amplitude, forward."""
        return make_signal(self.signal, frequency=self.frequency,
                           amplitude=motor.drive.amplitude)

    def offset(self, reference: "NoiseEstimate") -> float:
        """Shift [dB] that puts ``reference``, the relative estimate of the calibration signal,
        on the measured level; it applies to every estimate of the same model."""
        if reference.calibrated or not self.matches(reference.signal):
            raise ConfigError(f"calibration: the reference must be the relative estimate of "
                              f"{self.signal}@{self.frequency:g}Hz")
        return self.level - reference.at_distance(self.distance).level(self.weighting)

    def matches(self, signal: dict) -> bool:
        """Whether a run's signal (``Signal.to_dict()``) is the calibration signal."""
        return (signal["type"] == self.signal
                and math.isclose(signal["frequency"], self.frequency, rel_tol=1e-9)
                and math.isclose(signal["dead_time"], make_signal(
                    self.signal, frequency=self.frequency, amplitude=1.0).dead_time,
                    rel_tol=1e-9, abs_tol=1e-15))


# -- the estimate ------------------------------------------------------------------------------
@dataclass(frozen=True)
class NoiseEstimate:
    """Predicted sound of one steady-state run at ``distance`` [m].

    ``pressure`` is the RMS pressure per line [Pa] at ``frequencies`` [Hz] when ``calibrated``,
    else the same on an arbitrary scale (see the module docstring). ``path_pressure`` holds the
    spectrum of each force path alone ("solid", and "friction" when included).
    """

    motor: str
    signal: dict
    period: float  # [s] drive period a + b
    record_periods: int
    distance: float  # [m]
    calibrated: bool
    housing: str
    frequencies: np.ndarray = field(repr=False)
    pressure: np.ndarray = field(repr=False)
    path_pressure: dict = field(repr=False)
    mean_speed: float  # [m/s] over the record, signed
    # Lines at or above HEARING_LIMIT (up to the record's Nyquist frequency), their RMS pressure
    # on the scale of ``pressure`` (§6.2.4: an ultrasonic drive radiates only there).
    ultrasonic_frequencies: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    ultrasonic_pressure: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)

    @property
    def unit(self) -> str:
        """Unit of the levels: dBA, or dBA re an arbitrary reference when uncalibrated."""
        return "dBA" if self.calibrated else "dBA re arbitrary"

    def level(self, weighting: str = "A") -> float:
        """Overall weighted level [dB] (re 20 µPa when calibrated)."""
        return acoustics.weighted_level(self.frequencies, self.pressure, weighting)

    @property
    def dba(self) -> float:
        """A-weighted overall level."""
        return self.level("A")

    def path_levels(self, weighting: str = "A") -> dict[str, float]:
        """Level of each force path alone [dB]."""
        return {path: acoustics.weighted_level(self.frequencies, pressure, weighting)
                for path, pressure in self.path_pressure.items()}

    def band_levels(self, weighting: str = "A") -> np.ndarray:
        """Weighted third-octave band levels [dB], one per band of ``third_octave_bands()``."""
        return acoustics.band_levels(self.frequencies, self.pressure, weighting=weighting)

    def dominant_bands(self, count: int = 3):
        """The loudest A-weighted third-octave bands as (band, level [dB]), loudest first."""
        return acoustics.dominant_bands(self.frequencies, self.pressure, count=count)

    @property
    def audible_dba(self) -> float:
        """A-weighted level of the lines below HEARING_LIMIT (−inf when there are none)."""
        below = self.frequencies < HEARING_LIMIT
        if not np.any(self.pressure[below] > 0):
            return -math.inf
        return acoustics.weighted_level(self.frequencies[below], self.pressure[below], "A")

    @property
    def ultrasonic_dba(self) -> float:
        """A-weighted level of the lines at or above HEARING_LIMIT (−inf when none): what the
        motor radiates where it is not heard (§6.2.4, the A-weighting's formula extended)."""
        if not np.any(self.ultrasonic_pressure > 0):
            return -math.inf
        return acoustics.weighted_level(self.ultrasonic_frequencies, self.ultrasonic_pressure,
                                        "A")

    @property
    def inaudible(self) -> bool:
        """Whether the sound lies above the hearing limit: the lines below it are more than
        SIGNIFICANT_LINE dB under those above it (or absent)."""
        return self.ultrasonic_dba > -math.inf and (
            self.audible_dba < self.ultrasonic_dba - SIGNIFICANT_LINE)

    def significant_lines(self) -> np.ndarray:
        """Mask of the lines within SIGNIFICANT_LINE dB of the loudest one."""
        return self.pressure >= self.pressure.max() * 10 ** (-SIGNIFICANT_LINE / 20)

    @property
    def acoustic_fundamental(self) -> float:
        """Lowest significant line [Hz] (:meth:`significant_lines`), NaN for silence.

        For a periodic regime it is 1/period: a dead time lowers it (§6.2.3, x² at 800 Hz:
        800 Hz, 400 Hz with one pattern of delay).
        """
        if not self.pressure.max() > 0:
            return math.nan
        return float(self.frequencies[np.argmax(self.significant_lines())])

    def scaled(self, decibels: float, *, calibrated: bool | None = None,
               distance: float | None = None) -> "NoiseEstimate":
        """The estimate with every pressure multiplied by 10^(decibels/20)."""
        factor = 10 ** (decibels / 20)
        return replace(
            self, pressure=self.pressure * factor,
            ultrasonic_pressure=self.ultrasonic_pressure * factor,
            path_pressure={path: p * factor for path, p in self.path_pressure.items()},
            calibrated=self.calibrated if calibrated is None else calibrated,
            distance=self.distance if distance is None else distance)

    def at_distance(self, distance: float) -> "NoiseEstimate":
        """The same source heard at ``distance`` [m] (Eq.6.3, free far field)."""
        shift = acoustics.level_at_distance(0.0, self.distance, distance)
        return self.scaled(shift, distance=distance)

    def to_dict(self) -> dict:
        """Plain JSON content of the estimate: levels and third-octave bands."""
        bands = self.band_levels()
        nominal = [band.nominal for band in acoustics.third_octave_bands()]
        return {
            "motor": self.motor,
            "signal": self.signal,
            "calibrated": self.calibrated,
            "unit": self.unit,
            "distance": self.distance,
            "housing": self.housing,
            "dba": self.dba,
            "db": self.level("Z"),
            # A range without any line has no level (−∞ dB): its key is left out.
            **{key: level for key, level in (("audible_dba", self.audible_dba),
                                             ("ultrasonic_dba", self.ultrasonic_dba))
               if math.isfinite(level)},
            "inaudible": self.inaudible,
            "path_dba": self.path_levels(),
            "acoustic_fundamental": self.acoustic_fundamental,
            "period": self.period,
            "record_periods": self.record_periods,
            "mean_speed": self.mean_speed,
            "dominant_bands": [{"band": band.nominal, "level": level}
                               for band, level in self.dominant_bands()],
            "band_levels": [{"band": f, "level": float(level)}
                            for f, level in zip(nominal, bands) if np.isfinite(level)],
        }


PATHS = {"solid": "housing_force", "friction": "friction_force"}


@dataclass(frozen=True)
class SteadyRecord:
    """The steady record a noise estimate analyses: the run (``dataset``) settled for its
    settling periods and then ``periods`` more, resampled at ``times`` [s], uniform at ``rate``
    [Hz] (the simulator's own step, an integer number of samples per period)."""

    dataset: object
    times: np.ndarray
    rate: float
    periods: int

    def samples(self, variable: str) -> np.ndarray:
        """``variable`` of the run at :attr:`times`."""
        return np.interp(self.times, self.dataset["time"].values, self.dataset[variable].values)


def steady_record(motor: Motor, periods: int | None = None) -> SteadyRecord:
    """Run ``motor`` to its steady state and keep ``periods`` (default RECORD_PERIODS) of it."""
    record = RECORD_PERIODS if periods is None else checked_periods(periods)
    if record < 1:
        raise ConfigError(f"periods: must be >= 1, got {periods}")
    settle = settling_periods(motor)
    dataset = simulate(motor, periods=settle + record).dataset
    period = float(dataset.attrs["period"])
    per_period = math.ceil(period / float(dataset.attrs["step"]))
    times = settle * period + np.arange(record * per_period) * (period / per_period)
    return SteadyRecord(dataset, times, per_period / period, record)


def audible(frequencies: np.ndarray) -> np.ndarray:
    """Mask of the lines within the third-octave bands of hearing (8.9 Hz to 22.4 kHz)."""
    return (frequencies >= _LOWEST_AUDIBLE) & (frequencies < _HIGHEST_AUDIBLE)


def relative_estimate(motor: Motor, *, housing=None, include_friction: bool = False,
                      periods: int | None = None) -> NoiseEstimate:
    """Uncalibrated estimate at the reference distance (see :func:`estimate_noise`)."""
    housing = RigidHousing() if housing is None else housing
    steady = steady_record(motor, periods)
    record, rate, dataset = steady.periods, steady.rate, steady.dataset
    period = float(dataset.attrs["period"])
    paths = ("solid", "friction") if include_friction else ("solid",)
    forces = {path: steady.samples(PATHS[path]) for path in paths}
    frequencies, _ = acoustics.spectrum(forces["solid"], rate)
    audible_lines = audible(frequencies)
    gain = housing.gain(frequencies[audible_lines])

    def filtered(force):
        return acoustics.spectrum(force, rate)[1][audible_lines] * gain

    path_pressure = {path: filtered(force) for path, force in forces.items()}
    total = filtered(sum(forces.values())) if include_friction else path_pressure["solid"]
    above = frequencies >= HEARING_LIMIT
    ultrasonic = acoustics.spectrum(sum(forces.values()), rate)[1][above] * housing.gain(
        frequencies[above])
    start = steady.times[0]
    moving = np.interp([start, start + record * period], dataset["time"].values,
                       dataset["moving_displacement"].values)
    return NoiseEstimate(
        motor=motor.name, signal=motor.drive.to_dict(), period=period, record_periods=record,
        distance=REFERENCE_DISTANCE, calibrated=False, housing=housing.name,
        frequencies=frequencies[audible_lines], pressure=total, path_pressure=path_pressure,
        mean_speed=float(np.diff(moving)[0] / (record * period)),
        ultrasonic_frequencies=frequencies[above], ultrasonic_pressure=ultrasonic)


def calibration_reference(signals: list[dict], calibration: Calibration) -> int:
    """Index of the calibration signal among ``signals`` (``Signal.to_dict()``); a one-line
    error when it is not there."""
    for index, signal in enumerate(signals):
        if calibration.matches(signal):
            return index
    run = ", ".join(f"{s['type']}@{s['frequency']:g}Hz" for s in signals)
    raise ConfigError(
        f"calibration: signal {calibration.signal}@{calibration.frequency:g}Hz is not among the "
        f"signals run ({run}); add it or calibrate with one of them")


def calibrate(estimates: list[NoiseEstimate], calibration: Calibration) -> list[NoiseEstimate]:
    """Put relative estimates on the absolute scale of ``calibration``.

    The calibration signal must be among ``estimates``: its predicted level at the calibration
    distance is shifted onto the measured one, every estimate by the same dB.
    """
    if any(e.calibrated for e in estimates):
        raise ConfigError("calibration: the estimates are already calibrated")
    reference = estimates[calibration_reference([e.signal for e in estimates], calibration)]
    offset = calibration.offset(reference)
    return [e.scaled(offset, calibrated=True) for e in estimates]


def estimate_noise(motor: Motor, *, housing=None, distance: float = REFERENCE_DISTANCE,
                   calibration: Calibration | None = None, include_friction: bool = False,
                   periods: int | None = None) -> NoiseEstimate:
    """Sound of ``motor`` running its drive, at ``distance`` [m] (module docstring).

    ``housing``: None (rigid compact radiator), a :class:`ModalHousing`, a
    :class:`MeasuredHousing` or a :class:`stickslip.housing.RadiatingHousing`;
    ``calibration``: a :class:`Calibration` (or its text), else the levels are relative;
    ``periods``: drive periods analysed after settling (default 8).
    """
    return noise_estimates([motor], housing=housing, distance=distance, calibration=calibration,
                           include_friction=include_friction, periods=periods)[0]


def noise_estimates(motors: list[Motor], *, housing=None, distance: float = REFERENCE_DISTANCE,
                    calibration: Calibration | None = None, include_friction: bool = False,
                    periods: int | None = None, progress=None) -> list[NoiseEstimate]:
    """:func:`estimate_noise` of several motors (or drives) on one scale.

    When the calibration signal is not among them it is run on the first motor and left out of
    the result. ``progress``: a wrapper of the list of motors as they run (a tqdm bar).
    """
    bounded(distance, "distance", *DISTANCE_RANGE, "m")
    motors = list(expect(motors, (list, tuple), "motors"))
    if not motors:
        raise ConfigError("motors: give at least one motor")
    for motor in motors:
        expect(motor, Motor, "motors[...]")
    if isinstance(calibration, str):
        calibration = Calibration.parse(calibration)
    options = dict(housing=housing, include_friction=include_friction, periods=periods)
    estimates = [relative_estimate(motor, **options)
                 for motor in (motors if progress is None else progress(motors))]
    if calibration is not None:
        if any(calibration.matches(e.signal) for e in estimates):
            estimates = calibrate(estimates, calibration)
        else:
            reference = relative_estimate(motors[0].with_drive(calibration.drive(motors[0])),
                                          **options)
            estimates = calibrate(estimates + [reference], calibration)[:-1]
    return [e.at_distance(distance) for e in estimates]


def plot_noise(estimates: list[NoiseEstimate], path) -> None:
    """A-weighted third-octave band levels and the line spectrum of each estimate."""
    from .plotting import _pyplot, finish

    plt = _pyplot()
    bands = acoustics.third_octave_bands()
    centres = np.array([band.centre for band in bands])
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(9, 7))
    width = 0.8 / len(estimates)
    for index, estimate in enumerate(estimates):
        label = f"{estimate.signal['type']} {estimate.signal['frequency']:g} Hz: " \
                f"{estimate.dba:.1f} {estimate.unit}"
        levels = estimate.band_levels()
        shown = np.isfinite(levels)
        top.bar(np.flatnonzero(shown) + (index - (len(estimates) - 1) / 2) * width,
                levels[shown], width=width, label=label)
        shown = estimate.significant_lines()
        weighted = estimate.pressure[shown] * 10 ** (
            acoustics.a_weighting(estimate.frequencies[shown]) / 20)
        bottom.semilogx(estimate.frequencies[shown], acoustics.sound_pressure_level(weighted),
                        "o", ms=3, label=label)
    top.set_xticks(range(len(bands))[::3], [f"{band.nominal:g}" for band in bands][::3])
    top.set_xlabel("third-octave band [Hz]")
    top.set_ylabel(f"band level [{estimates[0].unit}]")
    top.set_ylim(bottom=max(0.0, top.get_ylim()[0]))
    top.legend(fontsize=8)
    top.set_title(f"{estimates[0].motor}, {estimates[0].distance * 100:g} cm, "
                  f"{estimates[0].housing} housing")
    bottom.set_xlim(centres[0], centres[-1])
    bottom.set_xlabel("frequency [Hz]")
    bottom.set_ylabel(f"A-weighted line level [{estimates[0].unit}]")
    bottom.grid(alpha=0.3, which="both")
    finish(figure, path)

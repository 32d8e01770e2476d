"""Abaqus/Standard ``.dat`` results of a ``*FREQUENCY`` step.

Reads the three tables Abaqus prints for every eigenfrequency step (Abaqus Theory Guide §2.5.2,
"Variables associated with the natural modes of a model"):

* ``E I G E N V A L U E    O U T P U T``: mode, eigenvalue, frequency (rad/time), frequency
  (cycles/time), generalised mass φᵀMφ (1 when the eigenvectors are mass-normalised, otherwise
  the largest entry is 1) and composite modal damping;
* ``P A R T I C I P A T I O N   F A C T O R S``: Γ = φᵀMT / φᵀMφ along x, y, z and for rotations
  about the origin;
* ``E F F E C T I V E   M A S S``: φᵀMφ·Γ², with a ``TOTAL`` row - the sum over the extracted modes,
  not the model's mass, so it is not taken as ``total_mass``.

Mode shapes live in the binary ``.odb``/``.fil``; a model read from the ``.dat`` alone serves the
CEMPF, not the state-space. Rows marked ``*`` (rigid-body modes) and ``***NOTE`` lines are read.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..inputs import read_text
from ..errors import FileFormatError
from .calculix import table_rows
from .modeset import ModeSet
from .solver import frequencies_from_eigenvalues


def _spaced(title: str) -> re.Pattern:
    """``EIGENVALUE OUTPUT`` -> the letter-spaced heading, whatever the spacing."""
    words = [r"\s".join(re.escape(letter) for letter in word) for word in title.split()]
    return re.compile(r"\s{2,}".join(words))


def is_abaqus_dat(text: str) -> bool:
    """True when ``text`` is an Abaqus frequency-analysis .dat (eigenvalue output with generalized
    masses)."""
    return bool(_spaced("EIGENVALUE OUTPUT").search(text)) and "GENERALIZED MASS" in text


def _table(lines: list[str], title: str, columns: int, path: Path) -> dict:
    pattern = _spaced(title)
    found = [i for i, line in enumerate(lines) if pattern.search(line)]
    if len(found) > 1:
        raise FileFormatError(f"{path}: {len(found)} eigenfrequency steps; one is supported")
    if not found:
        raise FileFormatError(f"{path}: no {title} table (not an Abaqus eigenfrequency .dat)")
    # Abaqus marks rigid-body eigenvalues with '*'; the number is what matters.
    rows = table_rows([line.replace("*", " ") for line in lines], found[0], columns)
    if not rows:
        raise FileFormatError(f"{path}: the table at line {found[0] + 1} has no rows")
    return rows


def read_dat(path) -> ModeSet:
    """Frequencies, generalised masses, participation factors and effective masses."""
    path = Path(path)
    text = read_text(path, "a text Abaqus .dat")
    lines = text.splitlines()
    eigen = _table(lines, "EIGENVALUE OUTPUT", 5, path)
    numbers = sorted(eigen)
    participation = _table(lines, "PARTICIPATION FACTORS", 6, path)
    effective = _table(lines, "EFFECTIVE MASS", 6, path)
    for name, rows in (("participation factor", participation), ("effective mass", effective)):
        if sorted(rows) != numbers:
            raise FileFormatError(f"{path}: the {name} table does not list the modes of the "
                                  "eigenvalue table")
    eigenvalues = np.array([eigen[n][0] for n in numbers])
    return ModeSet(
        frequencies=frequencies_from_eigenvalues(eigenvalues, path),
        participation=np.array([participation[n] for n in numbers]),
        effective_mass=np.array([effective[n] for n in numbers]),
        modal_masses=np.array([eigen[n][3] for n in numbers]),
        reference_point=np.zeros(3),
        source=str(path),
    )

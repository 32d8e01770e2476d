"""Read the modes of a frequency analysis from whatever file a solver left: one entry point.

======================  ==============================================================
file                    read as
======================  ==============================================================
``job.dat`` (CalculiX)  tables; shapes from ``--frd`` or ``job.frd`` beside it if present
``job.frd``             shapes, with the tables of ``job.dat`` beside it
``job.sti|mas|dof``     ``*FREQUENCY, SOLVER=MATRIXSTORAGE`` matrices, solved here
``job.dat`` (Abaqus)    tables only (recognised by its GENERALIZED MASS column)
======================  ==============================================================
"""

from __future__ import annotations

from pathlib import Path

from ..inputs import read_text
from ..errors import FileFormatError
from . import abaqus, calculix
from .modeset import ModeSet

MATRIX_SUFFIXES = (".sti", ".mas", ".dof")


def read_modes(path, *, frd=None, n_modes: int | None = None,
               reference_point=(0.0, 0.0, 0.0)) -> ModeSet:
    """The modes in ``path`` (see the table above), rotations about ``reference_point``."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in MATRIX_SUFFIXES:
        if frd is not None:
            raise FileFormatError(f"{frd}: shapes come from the matrices; no .frd is needed")
        return calculix.read_matrices(path, n_modes or 10, reference_point)
    if suffix == ".frd":
        frd, path = path, path.with_suffix(".dat")
        if not path.exists():
            raise FileFormatError(f"{frd}: a .frd holds shapes only; the tables of {path.name} "
                                  "(same run) are needed")
    elif suffix != ".dat":
        raise FileFormatError(f"{path}: unknown modal results file type {suffix or '(none)'} "
                              "(expected .dat, .frd, .sti, .mas or .dof)")
    text = read_text(path, "a text .dat file")
    if abaqus.is_abaqus_dat(text):
        if frd is not None:
            raise FileFormatError(f"{path}: an Abaqus .dat; a CalculiX .frd cannot go with it")
        modes = abaqus.read_dat(path)
    else:
        sibling = path.with_suffix(".frd")
        if frd is None and sibling.exists():
            frd = sibling
        modes = calculix.read_dat(path) if frd is None else calculix.read_dat_frd(path, frd)
    return modes.about(reference_point)

"""Checks of what the shared command-line options compute by default (cli/options.py).

The ``frf`` command's default grid is logarithmic (10 Hz-20 kHz, 2000 points, 0.4 % between
neighbours): it must still resolve the SPA35XS resonance of Fig.5.7.
"""

from __future__ import annotations

from . import check


def _frf_default_peaks():
    """Resonance peaks [Hz] of the default motor on ``stickslip frf``'s default grid."""
    from ..cli.frf import DEFAULT_FREQUENCIES
    from ..cli.options import read_grid
    from ..config import load_preset
    from ..experiments.frf import frf

    grid = read_grid(DEFAULT_FREQUENCIES, "frequency", "--frequencies")
    return frf(load_preset("SPA35XS"), grid).attrs["resonances"]


@check("cli-frf-default-grid-first-resonance", quantity="SPA35XS first resonance peak of "
       "`stickslip frf` on its default logarithmic grid", source="thesis Fig.5.7",
       reference=2400.0, unit="Hz", rel_tol=0.05)
def _():
    return float(_frf_default_peaks()[0])

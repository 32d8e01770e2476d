"""Quantities read without pint (units._plain_quantity) are pint's, to the bit."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from stickslip import units
from stickslip.errors import UnitError

PAIRS = [(unit, text) for unit, table in units._PLAIN_UNITS.items() for text in table]


def _with_pint(text, unit):
    original = units._plain_quantity
    units._plain_quantity = lambda *_: None
    try:
        return units.quantity(text, unit)
    finally:
        units._plain_quantity = original


@given(st.sampled_from(PAIRS), st.floats(0, 1e6, allow_nan=False, allow_infinity=False),
       st.sampled_from(["", " ", "  "]), st.booleans())
@settings(max_examples=300, deadline=None)
def test_a_plain_quantity_is_what_pint_reads(pair, number, space, negative):
    unit, text = pair
    value = f"{'-' if negative else ''}{number!r}{space}{text}"
    assert units._plain_quantity(value, unit) is not None
    assert units.quantity(value, unit) == _with_pint(value, unit)


@pytest.mark.parametrize("text, unit", [("3 min", "s"), ("1 ms", "m"), ("2 kg", "N"),
                                        ("1e3 mm/h", "m/s"), ("5 MPa", "N/m")])
def test_anything_else_goes_to_pint(text, unit):
    assert units._plain_quantity(text, unit) is None
    try:
        expected = _with_pint(text, unit)
    except UnitError:
        with pytest.raises(UnitError):
            units.quantity(text, unit)
    else:
        assert units.quantity(text, unit) == expected


def test_presets_read_the_same_with_and_without_the_plain_path():
    from stickslip.config import load_preset, preset_names

    for name in preset_names():
        fast = load_preset(name)
        original = units._plain_quantity
        units._plain_quantity = lambda *_: None
        try:
            slow = load_preset(name)
        finally:
            units._plain_quantity = original
        assert repr(fast) == repr(slow)
    assert np.isfinite(units.quantity("0.3 uF", "F"))

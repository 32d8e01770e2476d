"""CSV tables users bring (measured FRFs, lifetime-test logs): reading and headers.

A header cell is a column name with an optional unit in brackets, ``speed_forward[mm/s]``.
Lines starting with ``#`` are comments. Errors are one line naming the file.
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

from .inputs import read_text
from .errors import FileFormatError

_HEADER = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[([^\]]*)\])?\s*$")


def read_rows(path, expected: str) -> tuple[Path, list[tuple[int, list[str]]]]:
    """(path, [(line number, cells), ...]) of the non-empty, non-comment lines of a CSV file.

    ``expected`` says what the header should hold, for the error on an empty file.
    """
    source = Path(path)
    text = read_text(source, f"a CSV file with {expected}")
    rows = []
    reader = csv.reader(text.splitlines())
    try:
        for number, row in enumerate(reader, start=1):
            if row and not row[0].lstrip().startswith("#"):
                rows.append((number, row))
    except csv.Error as error:
        raise FileFormatError(f"{source}:{reader.line_num}: not a CSV table ({error})") from None
    if not rows:
        raise FileFormatError(f"{source}: empty, expected {expected}")
    return source, rows


def header_cell(cell: str) -> tuple[str, str] | None:
    """(name, unit) of a header cell, the unit '' when none; None if it is not a column name."""
    match = _HEADER.match(cell)
    return (match.group(1), (match.group(2) or "").strip()) if match else None

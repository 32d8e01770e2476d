"""Reading the files users give: one place where a path becomes text, or a precise error.

Every failure that comes from the input — missing, a folder, no permission, a device or FIFO
(``/dev/zero`` never ends), larger than :data:`stickslip.limits.FILE_BYTES`, binary, not UTF-8 —
is a one-line :class:`~stickslip.errors.FileFormatError` naming the path and ``what`` was expected.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from .errors import FileFormatError
from .limits import FILE_BYTES, guard


def checked_file(path, what: str = "file") -> Path:
    """``path`` as a Path to an existing, readable regular file of acceptable size."""
    if not isinstance(path, (str, os.PathLike)):
        raise FileFormatError(f"{what}: expected a file path, got {type(path).__name__}")
    source = Path(path)
    try:
        info = source.stat()
    except FileNotFoundError:
        raise FileFormatError(f"{source}: no such file, cannot read {what}") from None
    except (OSError, ValueError) as error:  # ValueError: a NUL byte in the name
        raise FileFormatError(f"{source}: cannot read ({_reason(error)})") from None
    if stat.S_ISDIR(info.st_mode):
        raise FileFormatError(f"{source}: is a folder, expected {what}")
    if not stat.S_ISREG(info.st_mode):
        raise FileFormatError(f"{source}: not a regular file (a device, pipe or socket), "
                              f"expected {what}")
    guard(FILE_BYTES, info.st_size, f"{source}")
    return source


def read_bytes(path, what: str = "file") -> bytes:
    """The content of a user file (see the module docstring for what is refused)."""
    source = checked_file(path, what)
    try:
        with source.open("rb") as handle:
            data = handle.read(int(FILE_BYTES.value) + 1)
    except OSError as error:
        raise FileFormatError(f"{source}: cannot read ({_reason(error)})") from None
    guard(FILE_BYTES, len(data), f"{source}")  # it grew after stat
    return data


def read_text(path, what: str = "text file") -> str:
    """A user text file decoded as UTF-8 (a BOM is dropped); binary content is refused."""
    data = read_bytes(path, what)
    source = Path(path)
    if b"\x00" in data:
        raise FileFormatError(f"{source}: binary content (NUL bytes), expected {what}")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = data[:error.start].count(b"\n") + 1
        raise FileFormatError(f"{source}: line {line}: not UTF-8 text, expected {what}") from None
    return text


def _reason(error: BaseException) -> str:
    return getattr(error, "strerror", None) or str(error)


def read_json(path, what: str = "JSON file"):
    """A user JSON file; a duplicate key in an object is refused (NaN/Infinity are read: the
    fields that hold them are checked for finiteness where they are converted)."""
    import json

    source = Path(path)
    text = read_text(source, what)

    def unique(pairs):
        keys = [key for key, _ in pairs]
        repeated = sorted({key for key in keys if keys.count(key) > 1})
        if repeated:
            raise FileFormatError(f"{source}: key {repeated[0]!r} appears twice in one object")
        return dict(pairs)

    try:
        return json.loads(text, object_pairs_hook=unique)
    except json.JSONDecodeError as error:
        raise FileFormatError(f"{source}: line {error.lineno}: not {what} (invalid JSON: "
                              f"{error.msg})") from None
    except RecursionError:
        raise FileFormatError(f"{source}: nested too deeply, expected {what}") from None

"""Writing outputs safely: every file stickslip writes goes through here.

* **Atomic**: the content is written to a hidden temporary file (or folder, for zarr) in the
  target's folder and renamed over the target with ``os.replace``; an interrupted write leaves
  only that temporary, never a truncated file that blocks the rerun.
* **Locked**: a writer holds ``.NAME.lock`` beside the target (an OS lock, released when the
  process dies), so two processes on one output or store are refused with a clear message
  instead of racing.
* **Named errors**: a full disk, a read-only folder or a missing permission is a one-line
  :class:`~stickslip.errors.FileFormatError` naming the target, raised where it is written.
"""

from __future__ import annotations

import contextlib
import math
import os
import shutil
import uuid
from pathlib import Path

import numpy as np

from .errors import FileFormatError, OutputBusyError, OutputExistsError

_HELD: dict[str, object] = {}  # locks this process holds, by absolute lock path (re-entrant)


def lock_path(target) -> Path:
    """The hidden lock file beside ``target`` (``.NAME.lock``)."""
    target = Path(target)
    return target.with_name(f".{target.name}.lock")


@contextlib.contextmanager
def output_lock(target):
    """Hold the lock of ``target`` (re-entrant within a process); busy: OutputBusyError."""
    import filelock

    path = lock_path(target)
    key = str(path.absolute())
    if key in _HELD:
        yield
        return
    try:  # filelock reads a lock file it cannot create as "held": name the real cause
        os.close(os.open(path, os.O_RDWR | os.O_CREAT, 0o644))
    except OSError as error:
        raise _write_error(target, error) from None
    lock = filelock.FileLock(str(path), timeout=0)
    try:
        lock.acquire()
    except filelock.Timeout:
        raise OutputBusyError(f"{target}: another stickslip process is writing it (lock {path}); "
                              "wait for it to finish or choose another output") from None
    except OSError as error:
        raise _write_error(target, error) from None
    _HELD[key] = lock
    try:
        yield
    finally:
        del _HELD[key]
        lock.release()  # the lock file stays: removing it would let two processes lock two files


def _write_error(target, error: OSError) -> FileFormatError:
    reason = error.strerror or str(error)
    return FileFormatError(f"{target}: cannot write ({reason})")


def _remove(path: Path) -> None:
    with contextlib.suppress(OSError):
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        else:
            path.unlink()


@contextlib.contextmanager
def atomic_path(target, overwrite: bool = True):
    """Yield a temporary path beside ``target`` (same suffix) to write to; on success it replaces
    ``target`` (a folder too: zarr). ``overwrite=False`` refuses a target that appeared
    meanwhile. The temporary is removed on any failure."""
    target = Path(target)
    if target.is_dir() and not target.suffix == ".zarr":
        raise FileFormatError(f"{target}: is a folder, expected a file to write")
    temporary = target.with_name(f".{target.stem}.{uuid.uuid4().hex[:8]}.tmp{target.suffix}")
    with output_lock(target):
        try:
            yield temporary
            if not overwrite and os.path.lexists(target):
                raise OutputExistsError(f"{target} exists; pass --overwrite to replace it")
            if temporary.is_dir():
                _replace_folder(temporary, target)
            else:
                os.replace(temporary, target)
        except OSError as error:
            raise _write_error(target, error) from None
        finally:
            if os.path.lexists(temporary):
                _remove(temporary)


def _replace_folder(temporary: Path, target: Path) -> None:
    """Rename the finished folder over ``target``: the old one is moved aside first and removed
    after, so at every instant ``target`` is either the old or the new complete store."""
    if not os.path.lexists(target):
        os.replace(temporary, target)
        return
    old = target.with_name(f".{target.name}.{uuid.uuid4().hex[:8]}.old")
    os.replace(target, old)
    try:
        os.replace(temporary, target)
    except OSError:
        os.replace(old, target)
        raise
    _remove(old)


def write_text(target, text: str, overwrite: bool = True) -> Path:
    """Write ``text`` (UTF-8) to ``target`` atomically."""
    with atomic_path(target, overwrite) as temporary:
        temporary.write_text(text, encoding="utf-8")
    return Path(target)


def write_dataset(dataset, target, overwrite: bool = True) -> Path:
    """An xarray Dataset to ``.zarr`` (a folder) or netCDF (h5netcdf), atomically."""
    target = Path(target)
    with atomic_path(target, overwrite) as temporary:
        if target.suffix == ".zarr":
            # format 2 with consolidated metadata: every reader opens it without a warning
            dataset.to_zarr(temporary, mode="w", consolidated=True, zarr_format=2)
        else:
            dataset.to_netcdf(temporary, engine="h5netcdf")
    return target


def save_figure(figure, target, **options) -> Path:
    """``figure.savefig`` atomically (the format follows the target's suffix)."""
    target = Path(target)
    fmt = options.pop("format", None) or (target.suffix[1:].lower() or None)
    with atomic_path(target) as temporary:
        figure.savefig(temporary, format=fmt, **options)
    return target


def writable_path(path, overwrite: bool) -> Path:
    """Return ``path`` as a Path; refuse an existing file unless ``overwrite`` (never lose user data)."""
    target = Path(path)
    if target.exists() and not overwrite:
        raise OutputExistsError(f"{target} exists; pass --overwrite to replace it")
    if not target.parent.exists():
        raise OutputExistsError(f"folder {target.parent} does not exist")
    return target


def to_jsonable(value):
    """Numpy scalars/arrays and nested containers to plain JSON types (NaN -> null)."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return [to_jsonable(v) for v in value.tolist()]
    if isinstance(value, (np.floating, float)):
        number = float(value)
        return number if math.isfinite(number) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value

"""Atomic file writes: a temporary file in the target's folder, flushed and fsynced, then ``os.replace``.

A crash, a kill or a full disk mid-write leaves the previous file (or none) under the final name, never a
truncated one, since ``os.replace`` within one folder is atomic on POSIX and Windows.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any


class AtomicWriteError(OSError):
    """A write that failed; the file at ``path`` is what it was before the write."""


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on a clean exit it replaces ``path``, on an error it is removed.

    For writers that take a file name (``torch.save``, ``matplotlib.savefig``, ``onnx.save``, rerun's recording).
    ``suffix`` defaults to ``path``'s own, for writers that pick the format from the extension.
    """
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise AtomicWriteError(f"cannot write {str(target)!r}: folder {str(folder)!r} does not exist")
    handle, temporary = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix or target.suffix, dir=folder)
    os.close(handle)
    temporary_path = Path(temporary)
    try:
        yield temporary_path
        _fsync(temporary_path)
        os.replace(temporary_path, target)
    except BaseException as error:
        temporary_path.unlink(missing_ok=True)
        if isinstance(error, OSError) and not isinstance(error, AtomicWriteError):
            message = f"writing {str(target)!r} failed ({error}); the previous file is unchanged"
            raise AtomicWriteError(message) from error
        raise


def atomic_write(path: str | os.PathLike[str], write: Callable[[IO[bytes]], Any]) -> Path:
    """Call ``write(binary_file)`` on a temporary file and move it onto ``path``; returns ``path``."""
    with atomic_path(path) as temporary, open(temporary, "wb") as file:
        write(file)
    return Path(path)


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write(path, lambda file: file.write(text.encode("utf-8")))


def atomic_torch_save(obj: Any, path: str | os.PathLike[str]) -> Path:
    """``torch.save(obj, path)`` that never leaves a partial checkpoint under ``path``."""
    import torch

    return atomic_write(path, lambda file: torch.save(obj, file))


def check_writable_output(key: str, path: str | os.PathLike[str] | None) -> Path | None:
    """Fail fast (before any simulation is built) when an output path cannot be written.

    ``key`` is the config key the user set (e.g. ``eval.out``), named in the error. An existing file is fine: it is
    replaced only when the new content is complete.
    """
    if path is None or str(path) == "":
        return None
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    if target.is_dir():
        raise ValueError(f"{key}={str(path)!r} is a folder; give a file path")
    if not folder.is_dir():
        raise ValueError(f"{key}={str(path)!r}: folder {str(folder)!r} does not exist; create it first")
    if not os.access(folder, os.W_OK):
        raise ValueError(f"{key}={str(path)!r}: folder {str(folder)!r} is not writable")
    return target


def _fsync(path: Path) -> None:
    with open(path, "rb") as file:
        os.fsync(file.fileno())

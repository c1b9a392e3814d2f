"""Atomic file writes: a file dharm writes is either whole under its final name or absent.

Every write goes to a temporary name in the target's own folder (same file system, so
the rename is atomic), is flushed to disk, and only then renamed over the final name
with `os.replace`. An exception, Ctrl-C or a full disk on the way removes the temporary
file and leaves whatever was under the final name before untouched. A process killed
outright (SIGKILL, power loss) can leave a hidden ``.NAME.*.part`` file behind, never
a truncated file under the final name.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path

from dharm.errors import DharmError, OutputError

__all__ = ["atomic_path", "check_folder", "ensure_folder", "write_bytes", "write_text"]


def check_folder(folder, *, error: type[DharmError] = OutputError) -> Path:
    """Check that `folder` exists as a writable folder or could be created; create nothing.

    For a command that works a long time before it writes: a bad `--out` fails at once.
    Raises `error` (default `OutputError`) naming the folder and the reason.
    """
    p = Path(folder)
    probe = p
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        where = "is" if probe == p else f"is below {probe}, which is"
        raise error(f"{p}: expected a folder to write into, but it {where} an existing file")
    if probe.exists() and not os.access(probe, os.W_OK | os.X_OK):
        raise error(f"{p}: cannot write into {probe} (permission denied or read-only)")
    return p


def ensure_folder(folder, *, error: type[DharmError] = OutputError) -> Path:
    """Create `folder` (and its parents) if needed and check it can be written; return it.

    Raises `error` (default `OutputError`) when a parent is a regular file, the folder
    is read-only, or it cannot be created, before anything is written.
    """
    p = Path(folder)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise error(f"{p}: expected a folder to write into, got an existing file") from None
    except NotADirectoryError:
        raise error(f"{p}: cannot create the folder: a parent of it is a file") from None
    except OSError as exc:
        raise error(f"{p}: cannot create the folder ({exc.strerror or exc})") from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise error(f"{p}: cannot write into the folder (permission denied or read-only)")
    return p


@contextlib.contextmanager
def atomic_path(path, *, error: type[DharmError] = OutputError) -> Iterator[Path]:
    """Yield a temporary path beside `path`; on a clean exit move it onto `path`.

    The temporary name keeps `path`'s suffix, so writers that pick a format from it
    (matplotlib's ``savefig``) work unchanged::

        with atomic_path("plot.png") as tmp:
            fig.savefig(tmp)

    Raises `error` (default `OutputError`) naming `path` when the folder or the disk
    refuses the write; on any exception the temporary file is removed.
    """
    final = Path(path)
    tmp = final.with_name(f".{final.stem}.{secrets.token_hex(4)}.part{final.suffix}")
    try:
        yield tmp
        _fsync(tmp)
        os.replace(tmp, final)
    except OSError as exc:
        _remove(tmp)
        raise error(f"{final}: cannot write the file ({exc.strerror or exc})") from None
    except BaseException:
        _remove(tmp)
        raise
    _fsync_folder(final.parent)


def write_bytes(path, data: bytes, *, error: type[DharmError] = OutputError) -> Path:
    """Write `data` to `path` atomically; return the path."""
    final = Path(path)
    with atomic_path(final, error=error) as tmp, open(tmp, "wb") as f:
        f.write(data)
    return final


def write_text(path, text: str, *, error: type[DharmError] = OutputError) -> Path:
    """Write `text` as UTF-8 to `path` atomically; return the path."""
    return write_bytes(path, text.encode("utf-8"), error=error)


def _fsync(p: Path) -> None:
    fd = os.open(p, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_folder(folder: Path) -> None:
    # Makes the rename itself durable; not every platform can open a folder.
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _remove(p: Path) -> None:
    with contextlib.suppress(OSError):
        p.unlink()

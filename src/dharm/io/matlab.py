"""MATLAB ``.mat`` files (scipy.io), for users coming from MATLAB toolboxes.

Written atomically (`dharm.io.atomic`). Text lists (joint names) become cell arrays of
char; 1-D arrays become row vectors, as MATLAB keeps them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dharm.errors import InputError


def write_mat(path, variables: dict, *, error=None) -> Path:
    """Write `variables` (name → array, number, text or list of text) to the .mat file `path`."""
    from scipy.io import savemat

    from dharm.io.atomic import atomic_path

    out = {}
    for name, value in variables.items():
        if isinstance(value, (list, tuple)) and all(isinstance(v, str) for v in value):
            cell = np.empty((1, len(value)), dtype=object)
            cell[0, :] = list(value)
            out[name] = cell
        else:
            out[name] = value
    p = Path(path)
    kw = {} if error is None else {"error": error}
    with atomic_path(p, **kw) as tmp, open(tmp, "wb") as f:
        savemat(f, out, do_compression=True, oned_as="row")
    return p


def read_mat(path) -> dict:
    """Return the variables of a .mat file as arrays (cells of text as lists of str).

    Raises InputError when the file is not a readable .mat file.
    """
    from scipy.io import loadmat
    from scipy.io.matlab import MatReadError

    try:
        raw = loadmat(str(path), squeeze_me=False)
    except (OSError, ValueError, TypeError, NotImplementedError, MatReadError) as exc:
        if isinstance(exc, FileNotFoundError):
            raise
        raise InputError(f"{path}: expected a MATLAB .mat file ({exc})") from None
    out = {}
    for name, value in raw.items():
        if name.startswith("__"):
            continue
        if value.dtype == object:
            out[name] = [
                str(np.asarray(v).ravel()[0]) if np.asarray(v).size else "" for v in value.ravel()
            ]
        elif value.dtype.kind == "U":
            out[name] = str(value.ravel()[0]) if value.size else ""
        else:
            out[name] = value
    return out

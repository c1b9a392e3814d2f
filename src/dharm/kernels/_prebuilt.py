"""The prebuilt tier: compiled kernels shipped with dharm, read when the user's cache misses.

``dharm/kernels/prebuilt/`` holds numba's own index and data files (``.nbi``/``.nbc``,
as `numba.core.caching.IndexDataCacheFile` writes them), built by ``tools/build-prebuilt``,
and ``MANIFEST.json``: the content digest of the kernel sources they were built from,
the Python, numba and llvmlite versions and the codegen magic tuple (target triple, CPU
name and features) of the build machine, and the sha256 of every file.

Every entry is stamped with `digest` (sha256 over the relative path and bytes of every
``.py`` file of `dharm.kernels`), not with file times, so a fresh clone hits; once any
kernel file changes, the whole tier is stale and ignored (a compiled kernel contains
the kernels it calls, so per-file stamps would be unsafe). The key of an entry is
numba's own (signature, this process's magic tuple, bytecode hash): another CPU kind,
numba or Python simply misses and compiles, as without the tier.

The tier is only read, never written, except in build mode (``DHARM_PREBUILT_BUILD=1``,
set by the build tool), where kernels are read from and saved to it only. An
unreadable file is ignored with one line on stderr per process. ``DHARM_PREBUILT=0``
turns the tier off; ``DHARM_PREBUILT_DIR`` (for tests and the build tool) points it at
another folder.
"""

from __future__ import annotations

import glob
import hashlib
import json
import os
import sys

from numba.core.caching import IndexDataCacheFile

__all__ = [
    "FOLDER",
    "MANIFEST",
    "REQUIRED",
    "building",
    "digest",
    "enabled",
    "folder",
    "load",
    "mismatch",
    "shipped_file",
    "versions",
]

KERNELS = os.path.dirname(os.path.abspath(__file__))
#: Where the shipped files live.
FOLDER = os.path.join(KERNELS, "prebuilt")
MANIFEST = "MANIFEST.json"
_OFF = ("0", "false", "no", "off")
_digest: list = []
# Once per process: the manifest's verdict (None: not read yet) and whether a line was said.
_state: dict = {"manifest": None, "said": False}


def digest() -> str:
    """Return the sha256 over the relative path and bytes of every kernel source file."""
    if not _digest:
        h = hashlib.sha256()
        files = glob.glob(os.path.join(KERNELS, "**", "*.py"), recursive=True)
        for rel in sorted(os.path.relpath(p, KERNELS).replace(os.sep, "/") for p in files):
            with open(os.path.join(KERNELS, rel), "rb") as f:
                data = f.read()
            h.update(f"{rel}\0{len(data)}\0".encode())
            h.update(data)
        _digest.append(h.hexdigest())
    return _digest[0]


def versions() -> dict:
    """Return what an entry's validity depends on besides the sources and the CPU."""
    import llvmlite
    import numba

    return {
        "python": sys.version.split()[0],
        "cache_tag": sys.implementation.cache_tag,
        "numba": numba.__version__,
        "llvmlite": llvmlite.__version__,
    }


#: The versions an entry depends on: Python's micro version changes neither its bytecode
#: nor its C API (and an entry's key holds the hash of its bytecode in any case).
REQUIRED = ("cache_tag", "numba", "llvmlite")


def mismatch(manifest: dict, magic_tuple) -> str:
    """Return why the tier built as `manifest` says cannot serve here ('' if it can)."""
    if manifest["digest"] != digest():
        return "stale: the kernel sources changed since it was built"
    here = versions()
    for key in REQUIRED:
        if manifest["versions"].get(key) != here[key]:
            return f"built with {key} {manifest['versions'].get(key)}, this is {here[key]}"
    if tuple(manifest["magic"]) != tuple(magic_tuple):
        return f"built for CPU {manifest['magic'][1]}, this is {magic_tuple[1]}"
    return ""


def enabled() -> bool:
    return os.environ.get("DHARM_PREBUILT", "1").strip().lower() not in _OFF


def building() -> bool:
    """Return True in build mode: kernels are read from and saved to the tier only."""
    return os.environ.get("DHARM_PREBUILT_BUILD", "0").strip().lower() not in (*_OFF, "")


def folder() -> str:
    return os.environ.get("DHARM_PREBUILT_DIR") or FOLDER


def _say_once(message: str) -> None:
    if _state["said"]:
        return
    _state["said"] = True
    try:
        sys.stderr.write(f"dharm: {message}\n")
        sys.stderr.flush()
    except (OSError, ValueError):
        pass


class _ShippedFile(IndexDataCacheFile):
    """A read-only `IndexDataCacheFile` whose files must match the manifest's sha256."""

    def __init__(self, cache_path, filename_base, source_stamp, rel_dir):
        super().__init__(cache_path, filename_base, source_stamp)
        self._rel_dir = rel_dir

    def _check(self, name: str) -> None:
        manifest = _state["manifest"] or {}
        rel = f"{self._rel_dir}/{name}" if self._rel_dir else name
        want = manifest.get("files", {}).get(rel)
        if want is None:
            raise FileNotFoundError(rel)
        with open(os.path.join(self._cache_path, name), "rb") as f:
            got = hashlib.sha256(f.read()).hexdigest()
        if got != want:
            raise ValueError(f"{rel}: its sha256 differs from MANIFEST.json's")

    def _load_index(self):
        if building():
            return super()._load_index()
        try:
            self._check(self._index_name)
        except FileNotFoundError:
            return {}  # no entry shipped for this kernel
        return super()._load_index()

    def _load_data(self, name):
        if not building():
            self._check(name)
        return super()._load_data(name)

    def _save_index(self, overloads):
        os.makedirs(self._cache_path, exist_ok=True)
        super()._save_index(overloads)


def shipped_file(py_func, filename_base: str):
    """Return the tier's cache file for a kernel of `dharm.kernels` (None for any other)."""
    source = os.path.abspath(getattr(py_func.__code__, "co_filename", ""))
    rel_dir = os.path.relpath(os.path.dirname(source), KERNELS).replace(os.sep, "/")
    if rel_dir.startswith(".."):
        return None
    rel_dir = "" if rel_dir == "." else rel_dir
    path = os.path.join(folder(), *rel_dir.split("/")) if rel_dir else folder()
    return _ShippedFile(path, filename_base, ("dharm-prebuilt", digest()), rel_dir)


def _active(codegen) -> bool:
    # Once per process: is there a manifest for these sources, versions and this CPU?
    if _state["manifest"] is None:
        _state["manifest"] = {}
        path = os.path.join(folder(), MANIFEST)
        try:
            with open(path, encoding="utf-8") as f:
                m = json.load(f)
            ok = not mismatch(m, codegen.magic_tuple())
        except FileNotFoundError:
            ok = False
        except Exception as exc:  # noqa: BLE001 - a damaged manifest only costs compiling
            _say_once(f"the prebuilt kernels' {MANIFEST} could not be read ({type(exc).__name__})")
            ok = False
        if ok:
            _state["manifest"] = m
    return bool(_state["manifest"])


def load(cache, sig, target_context):
    """Return the shipped compile result of `cache`'s kernel for `sig`, or None."""
    shipped = cache._shipped
    if shipped is None or not enabled() or building():
        return None
    try:
        codegen = target_context.codegen()
        if not _active(codegen):
            return None
        data = shipped.load(cache._index_key(sig, codegen))
        if data is None:
            return None
        return cache._impl.rebuild(target_context, data)
    except Exception as exc:  # noqa: BLE001 - an unreadable shipped file: compile instead
        name = cache._py_func.__qualname__
        _say_once(
            f"a prebuilt kernel file of {name} could not be read ({type(exc).__name__}); "
            "compiling instead"
        )
        return None

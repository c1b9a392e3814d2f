"""The one decorator of dharm's kernels: numba's ``njit`` with a sturdier cache.

Every kernel module imports ``njit`` from here instead of from numba; it takes the same
options and adds four things.

- **One compiled copy per kernel.** numba compiles a function once per distinct tuple
  of argument types. Callers that pass the same data with an incidental difference (a
  literal ``0`` against an ``int64`` variable, a read-only array against a writeable
  one) made it compile the same kernel two to four times. Here a call from compiled
  code types literal arguments by their base type, and the arguments named in
  ``reads=`` as read-only arrays, so every caller shares one compiled copy; a call from
  Python whose arrays differ from a compiled copy only by being writeable reuses it.
- **A cache that cannot lock dharm out.** A cache file that cannot be read back (a
  truncated or otherwise corrupted ``.nbi``/``.nbc``, say from a full disk or a killed
  process) is deleted and the kernel compiled afresh, with one line on stderr; a cache
  that cannot be written leaves the kernel uncached. numba alone raises a raw
  ``UnpicklingError`` on every run until the file is removed by hand.
- **Stale code is never loaded.** numba checks an entry against its own source file
  only, but a compiled kernel contains the kernels it calls; here an entry is stale once
  any file of `dharm.kernels` changed.
- **No string formatting compiled into kernels.** numba's error for an array assignment
  of the wrong shape formats both shapes with f-strings, which compiles its unicode
  machinery into every kernel that assigns an array to a slice; in dharm's kernels that
  error carries the shapes as exception arguments instead (see `_Dispatcher.compile`).
- **Kernels ship compiled.** When the user's cache misses, the kernel is read from the
  prebuilt tier shipped with dharm (`dharm.kernels._prebuilt`: built on one CPU kind,
  Python and numba, keyed by a digest of all kernel sources) before it is compiled.
- **Twins get their own files.** ``njit(...)(other.py_func)`` (the thread-free twin of a
  parallel kernel) writes to its own cache entry: numba keys entries by source and
  signature only, so a twin could load the parallel build from the cache.

The compile notice (`dharm.kernels.notice`) is installed on import.
"""

from __future__ import annotations

import glob
import inspect
import os
import sys

import numba.np.arrayobj as _arrayobj
from numba.core import types
from numba.core.caching import FunctionCache, IndexDataCacheFile
from numba.core.compiler_lock import global_compiler_lock
from numba.core.registry import CPUDispatcher
from numba.extending import overload

from dharm.kernels import _prebuilt
from dharm.kernels import notice as _notice

__all__ = ["njit"]

# py_func → number of dispatchers made from it so far (twins get a file suffix).
_made: dict = {}


def _say(message: str) -> None:
    try:
        sys.stderr.write(f"dharm: {message}\n")
        sys.stderr.flush()
    except (OSError, ValueError):  # a closed or broken stderr must not stop a kernel
        pass


_STAMP: list = []


def _kernels_stamp() -> tuple:
    # (name, mtime, size) of every kernel source: a compiled kernel holds the code of the
    # kernels it calls, possibly from other files, and numba checks only its own file.
    if not _STAMP:
        here = os.path.dirname(os.path.abspath(__file__))
        stamp = []
        for path in sorted(glob.glob(os.path.join(here, "**", "*.py"), recursive=True)):
            st = os.stat(path)
            stamp.append((os.path.relpath(path, here), st.st_mtime_ns, st.st_size))
        _STAMP.append(tuple(stamp))
    return _STAMP[0]


class _Cache(FunctionCache):
    """numba's per-function disk cache; an unreadable entry is removed and rebuilt.

    An entry is also stale once any kernel source changed (not only its own file).
    """

    def __init__(self, py_func, suffix: str = ""):
        super().__init__(py_func)
        f = self._cache_file
        base = self._impl.filename_base + suffix
        self._cache_file = IndexDataCacheFile(
            cache_path=self._cache_path,
            filename_base=base,
            source_stamp=(f._source_stamp, _kernels_stamp()),
        )
        # The prebuilt tier (`_prebuilt`): read after the user's cache misses; in build
        # mode the only cache, read and written.
        self._shipped = _prebuilt.shipped_file(py_func, base)
        if self._shipped is not None and _prebuilt.building():
            self._cache_file = self._shipped

    def _files(self) -> list[str]:
        index = self._cache_file._index_path
        return [index, *glob.glob(glob.escape(index[: -len(".nbi")]) + ".*.nbc")]

    def _remove(self) -> list[str]:
        # Delete this kernel's index and data files; return those that stayed.
        stuck = []
        for path in self._files():
            try:
                os.unlink(path)
            except FileNotFoundError:
                pass
            except OSError:
                stuck.append(path)
        return stuck

    def _discard(self, exc: BaseException) -> None:
        stuck = self._remove()
        what = f"the compiled-kernel cache of {self._py_func.__qualname__} could not be read ({type(exc).__name__})"
        if stuck:
            _say(f"{what}; compiling it again; delete {' '.join(stuck)} to stop this")
        else:
            _say(f"{what}; removed it and compiling it again")

    def load_overload(self, sig, target_context):
        if self._cache_file is self._shipped:  # build mode: errors must show
            return super().load_overload(sig, target_context)
        try:
            cres = super().load_overload(sig, target_context)
        except Exception as exc:  # noqa: BLE001 - any unreadable entry is rebuilt
            self._discard(exc)
            cres = None
        if cres is None:
            cres = _prebuilt.load(self, sig, target_context)
        return cres

    def save_overload(self, sig, data):
        if self._cache_file is self._shipped:  # build mode: a failed save must show
            return super().save_overload(sig, data)
        try:
            super().save_overload(sig, data)
        except Exception:  # noqa: BLE001 - e.g. an index corrupted by another process
            self._remove()
            try:
                super().save_overload(sig, data)
            except Exception:  # noqa: BLE001 - unwritable cache: run uncached
                pass


def _base(t, readonly: bool):
    # The type every caller shares: literals by their base type; read-only when asked.
    t = types.unliteral(t)
    if readonly and isinstance(t, types.Array) and t.mutable:
        t = t.copy(readonly=True)
    return t


def _shape_mismatch(src_shapes, index_shape):
    # Stands in for numba's `raise_with_shape_context` while a dharm kernel compiles.
    raise NotImplementedError


@overload(_shape_mismatch, target="generic")
def _shape_mismatch_impl(src_shapes, index_shape):
    def impl(src_shapes, index_shape):
        raise ValueError("cannot assign slice: input and target shapes", src_shapes, index_shape)

    return impl


class _Dispatcher(CPUDispatcher):
    """CPUDispatcher that compiles one shared signature per kernel (see the module doc)."""

    _reads: frozenset = frozenset()

    def compile(self, sig):
        # Every array assignment from an array (`row[:n] = q`, `W[:, :] = J`) lowers a
        # shape check whose error numba formats with f-strings: it compiles numba's
        # unicode machinery (str, join, repr) into the kernel, 3-5 s of CPU per tuple
        # length and megabytes of IR linked into every caller (`dharm check` paid 6.6 s
        # of 76). While a dharm kernel compiles, the error carries the shapes as
        # exception arguments instead (0.1 s). numba's own stays for everyone else.
        with global_compiler_lock:
            saved = _arrayobj.raise_with_shape_context
            _arrayobj.raise_with_shape_context = _shape_mismatch
            try:
                return super().compile(sig)
            finally:
                _arrayobj.raise_with_shape_context = saved

    def _shared(self, args) -> tuple:
        return tuple(_base(a, i in self._reads) for i, a in enumerate(args))

    def get_call_template(self, args, kws):
        # Called while typing a compiled caller: compile the shared signature, then let
        # numba's overload resolution convert the caller's types to it.
        if self._can_compile:
            _pysig, folded = self.fold_argument_types(args, kws)
            shared = self._shared(folded)
            if shared != tuple(folded):
                self.compile(shared)
                self._can_compile = False
                try:
                    return super().get_call_template(args, kws)
                finally:
                    self._can_compile = True
        return super().get_call_template(args, kws)

    def _compile_for_args(self, *args, **kws):
        # A call from Python with no exact match: compile the shared signature (or take
        # an existing copy) whose arrays differ from these arguments only by being
        # read-only; such a copy unboxes these arguments identically, so it is also
        # registered for their exact types and the next call goes straight to it.
        self._compilation_chain_init_hook()
        if not kws:
            try:
                actual = tuple(self.typeof_pyval(a) for a in args)
            except Exception:  # noqa: BLE001 - leave unusual arguments to numba
                actual = None
            if actual is not None:
                shared = self._shared(actual)
                for sig in (shared, *self.overloads):
                    if sig != actual and _only_readonly_differs(actual, sig):
                        entry = self.compile(sig)
                        if self.overloads[tuple(sig)].objectmode:
                            break
                        self._insert([a._code for a in actual], entry, False)
                        return entry
        return super()._compile_for_args(*args, **kws)


def _only_readonly_differs(actual, sig) -> bool:
    if len(actual) != len(sig):
        return False
    for a, s in zip(actual, sig, strict=True):
        if a == s:
            continue
        if not (
            isinstance(a, types.Array)
            and isinstance(s, types.Array)
            and a.mutable
            and not s.mutable
            and a.copy(readonly=True) == s
        ):
            return False
    return True


def njit(*args, reads=(), **options):
    """numba's ``njit`` for dharm's kernels (same options), cached on disk.

    `reads`: names of array arguments the kernel only reads; they are compiled as
    read-only arrays so that read-only and writeable callers share one copy. Eager
    signatures are not supported: kernels compile on first use.
    """
    if args and callable(args[0]):
        return njit(reads=reads, **options)(args[0])
    if args:
        raise TypeError("dharm.kernels._jit.njit: signatures are not supported (lazy kernels)")
    options.pop("cache", None)  # always cached

    def wrap(py_func):
        names = list(inspect.signature(py_func).parameters)
        unknown = set(reads) - set(names)
        if unknown:
            raise TypeError(f"{py_func.__qualname__}: no argument named {sorted(unknown)}")
        disp = _Dispatcher(py_func=py_func, locals={}, targetoptions=options)
        disp._reads = frozenset(names.index(r) for r in reads)
        count = _made.get(py_func, 0)
        _made[py_func] = count + 1
        disp._cache = _Cache(py_func, suffix=f"-twin{count}" if count else "")
        return disp

    return wrap


_notice.install()

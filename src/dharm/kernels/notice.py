"""One line on stderr while dharm's kernels compile for their first use.

numba compiles a kernel the first time it runs and caches the machine code on disk, so
only a fresh install (or a changed kernel) pays for it. Once compiling has taken more
than `AFTER` seconds, one line says what is going on and how long it usually takes;
it is printed once per process, never when every kernel comes from the cache, and
always on stderr (``--json`` output on stdout stays clean). ``DHARM_COMPILE_NOTICE=0``
silences it.

This module does not import numba; `install` (called by `dharm.kernels._jit`) does.
"""

from __future__ import annotations

import os
import sys
import threading
import time

__all__ = ["AFTER", "TYPICAL", "expect", "expect_command", "install", "shown"]

#: Seconds spent compiling before the notice appears [s].
AFTER = 0.5
#: How long a `dharm` command's first run usually compiles when the shipped kernels
#: (`dharm.kernels._prebuilt`) cannot serve it: CPU seconds on 2 cores, measured on a
#: quiet machine by `benchmarks/bench_startup.py` (its DHARM_PREBUILT=0 column: check
#: 55, ik 27, info 11, measures 7, a Python load + fk + jacobian + ik 20); other
#: commands and Python use the default.
TYPICAL = {
    "check": "usually 45-60 s",
    "ik": "usually 20-30 s",
    "info": "usually 8-12 s",
    "measures": "usually 5-8 s",
}

_hint = "usually 5-20 s"
_lock = threading.Lock()
_state = {"installed": False, "shown": False, "depth": 0, "spent": 0.0, "t0": 0.0}
_timer: list = [None]


def expect(hint: str) -> None:
    """Set how long first-use compiling usually takes, in words (``"about 10 s"``)."""
    global _hint
    _hint = hint


def expect_command(args) -> None:
    """Set the hint for the `dharm` command named by the first word of `args`."""
    name = next((a for a in args if not a.startswith("-")), "")
    if name in TYPICAL:
        expect(TYPICAL[name])


def shown() -> bool:
    """Return True once the notice has been printed in this process."""
    return _state["shown"]


def _show() -> None:
    with _lock:
        if _state["shown"]:
            return
        _state["shown"] = True
    try:
        sys.stderr.write(
            f"dharm: compiling numerical kernels for their first use ({_hint}); "
            "later runs load them from the cache\n"
        )
        sys.stderr.flush()
    except (OSError, ValueError):
        pass


def _start() -> None:
    # A top-level compile of a dharm kernel begins: arm the timer for what is left.
    with _lock:
        if _state["shown"]:
            return
        _state["t0"] = time.perf_counter()
        left = max(0.0, AFTER - _state["spent"])
        t = threading.Timer(left, _show)
        t.daemon = True
        _timer[0] = t
    t.start()


def _stop() -> None:
    with _lock:
        _state["spent"] += time.perf_counter() - _state["t0"]
        t, _timer[0] = _timer[0], None
    if t is not None:
        t.cancel()


def install() -> None:
    """Listen to numba's compile events (once per process)."""
    if _state["installed"]:
        return
    _state["installed"] = True
    if os.environ.get("DHARM_COMPILE_NOTICE", "1").strip() in ("0", "false", "no", "off"):
        return
    from numba.core import event

    class _Listener(event.Listener):
        def on_start(self, ev):
            _state["depth"] += 1
            if _state["depth"] == 1 and not _state["shown"]:
                module = getattr(getattr(ev.data["dispatcher"], "py_func", None), "__module__", "")
                _state["dharm"] = (module or "").startswith("dharm.")
                if _state["dharm"]:
                    _start()

        def on_end(self, ev):
            _state["depth"] -= 1
            if _state["depth"] == 0 and _state.get("dharm"):
                _state["dharm"] = False
                _stop()

    event.register("numba:compile", _Listener())

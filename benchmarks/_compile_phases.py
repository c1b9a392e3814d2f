"""Run one command in this process and write where its numba compiling went (JSON).

    python benchmarks/_compile_phases.py OUT.json -m dharm check
    python benchmarks/_compile_phases.py OUT.json -c "import dharm; ..."

Used by ``bench_startup.py --phases`` on a cold cache. CPU seconds of this process
(``time.process_time``), split three ways:

- per compiled function (numba's ``numba:compile`` events): inclusive (with the
  functions it compiled while being typed) and exclusive;
- per numba pass (``numba:run_pass`` events, exclusive of nested compiles and of LLVM):
  bytecode to typed IR (``nopython_type_inference``, ``inline_inlinables``, …) and
  ``native_lowering`` (numba's Python code that emits LLVM IR);
- LLVM, by wrapping numba's code library: parsing the emitted IR (``llvm_parse``),
  per-function passes (``llvm_function_passes``), the whole-module passes run after
  the callees' modules are linked in (``llvm_module_passes``; a callee's code is
  optimised again in every caller), machine code (``llvm_machine_code``), and the
  kernel cache's write (``cache_write``) and read (``cache_read``).
"""

from __future__ import annotations

import collections
import json
import runpy
import sys
import time


def main(argv: list[str]) -> None:
    out, mode, rest = argv[0], argv[1], argv[2:]
    from numba.core import codegen, event

    clock = time.process_time
    stack: list = []  # [kind, name, t0, child seconds]
    incl: dict = collections.defaultdict(float)
    excl: dict = collections.defaultdict(float)
    count: collections.Counter = collections.Counter()
    phase: dict = collections.defaultdict(float)

    def charge(dt: float) -> None:
        if stack:
            stack[-1][3] += dt

    class Listener(event.Listener):
        def __init__(self, kind):
            self.kind = kind

        def on_start(self, ev):
            if self.kind == "compile":
                f = ev.data["dispatcher"].py_func
                name = f"{f.__module__}.{f.__qualname__}"
                count[name] += 1
            else:
                name = ev.data["name"].split(" [")[0]
            stack.append([self.kind, name, clock(), 0.0])

        def on_end(self, ev):
            kind, name, t0, child = stack.pop()
            dt = clock() - t0
            if kind == "compile":
                incl[name] += dt
                excl[name] += dt - child
            else:
                phase[name] += dt - child
                owner = next((f for f in reversed(stack) if f[0] == "compile"), None)
                if owner is not None:
                    excl[owner[1]] += dt - child
            charge(dt)

    event.register("numba:compile", Listener("compile"))
    event.register("numba:run_pass", Listener("pass"))

    depth = [0]
    active: collections.Counter = collections.Counter()

    def wrap(cls, meth, key, nested_in=None):
        orig = getattr(cls, meth)

        def timed(*a, **k):
            t = clock()
            depth[0] += 1
            active[key] += 1
            try:
                return orig(*a, **k)
            finally:
                depth[0] -= 1
                active[key] -= 1
                dt = clock() - t
                phase[key] += dt
                if nested_in and active[nested_in]:
                    phase[nested_in] -= dt
                if depth[0] == 0:  # the pass around it must not count it again
                    charge(dt)
                    owner = next((f for f in reversed(stack) if f[0] == "compile"), None)
                    if owner is not None:
                        excl[owner[1]] += dt

        setattr(cls, meth, timed)

    lib = codegen.CPUCodeLibrary
    wrap(lib, "add_ir_module", "llvm_parse")
    wrap(lib, "_optimize_functions", "llvm_function_passes", nested_in="llvm_parse")
    wrap(lib, "finalize", "llvm_link")
    wrap(lib, "_optimize_final_module", "llvm_module_passes", nested_in="llvm_link")
    wrap(codegen.JITCodeLibrary, "_finalize_specific", "llvm_machine_code", "llvm_link")
    from dharm.kernels import _jit

    wrap(_jit._Cache, "save_overload", "cache_write")
    wrap(_jit._Cache, "load_overload", "cache_read")

    t0 = clock()
    try:
        if mode == "-m":
            sys.argv = [rest[0], *rest[1:]]
            runpy.run_module(rest[0], run_name="__main__", alter_sys=True)
        else:
            sys.argv = ["-c", *rest[1:]]
            exec(compile(rest[0], "<string>", "exec"), {"__name__": "__main__"})
    except SystemExit:
        pass
    finally:
        total = clock() - t0
        with open(out, "w") as fh:
            json.dump(
                {
                    "total_cpu_s": total,
                    "compiled": sum(count.values()),
                    "phases": dict(phase),
                    "inclusive": dict(incl),
                    "exclusive": dict(excl),
                    "count": dict(count),
                },
                fh,
            )


if __name__ == "__main__":
    main(sys.argv[1:])

"""Start-up cost of dharm's commands: cold (nothing in the user's cache) and warm.

Protocol (BENCHMARK.md, "Start-up"): each command runs in a fresh process. Cold: numba's
kernel cache (``NUMBA_CACHE_DIR``) is a new empty folder for every run. Two cold figures:
with the prebuilt tier (the kernels shipped in ``dharm/kernels/prebuilt``: a user's first
run on a machine like the build machine) and with ``DHARM_PREBUILT=0``, where every
kernel the command needs is compiled (a user on another CPU kind, Python or numba, or
after a kernel changed). Warm: the same commands again on the cache the compiling run
filled. Figures: CPU seconds of the child (user + system, from ``getrusage``) — other
processes on a shared machine inflate wall time, much less CPU time — and wall seconds.
dharm's Python bytecode is compiled before timing (a cold row measures compiling
kernels, not Python's .pyc files). The copy of dharm measured
is the one this interpreter imports. A compiling run should print the compile notice on
stderr; a warm run and a cold one served by the prebuilt tier must not: the `notice`
column says what was seen.

    python benchmarks/bench_startup.py [--quick] [--cold N] [--warm N] [--commands check,ik,...]
    python benchmarks/bench_startup.py --phases [--commands ...]   # where cold compiling goes

``--phases`` adds one compiling run (``DHARM_PREBUILT=0``) per command inside ``_compile_phases.py``: CPU seconds per
numba phase (typing, lowering, LLVM's passes, machine code, cache write) and the kernels
that cost most (exclusive of the kernels they compile).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _common as C  # noqa: E402

FIRST_CALL = (
    "import dharm, numpy as np; r = dharm.load('panda'); q = np.linspace(-1, 1, 7); "
    "T = r.fk(q); r.jacobian(q); assert r.ik(T).success"
)

#: name → (arguments after the interpreter, CPU-seconds target on a cold cache).
COMMANDS = {
    "check": (["-m", "dharm", "check"], 15.0),
    "ik": (["-m", "dharm", "ik", "ur5", "0.4", "0.1", "0.3", "180", "0", "0", "--deg"], 6.0),
    "info": (["-m", "dharm", "info", "ur5"], 6.0),
    "measures": (
        ["-m", "dharm", "measures", "ur5", "0", "-90", "0", "-90", "0", "0", "--deg"],
        6.0,
    ),
    "python": (["-c", FIRST_CALL], 6.0),
}
NOTICE = "dharm: compiling numerical kernels"


def run(argv, env) -> tuple[float, float, bool]:
    """Run argv; return (CPU s of the child, wall s, notice seen on stderr)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(argv, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode not in (0, 1):  # 1: `dharm check` found the plan not safe
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or ["(no output)"]
        raise RuntimeError(f"{' '.join(argv)} exited {proc.returncode}: {tail[0]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, wall, NOTICE in proc.stderr


def _prebuilt_state() -> str:
    """Say whether the shipped kernels can serve these sources on this machine."""
    import json

    from numba.core.registry import cpu_target

    from dharm.kernels import _prebuilt

    path = Path(_prebuilt.FOLDER) / _prebuilt.MANIFEST
    if not path.exists():
        return "none shipped (every cold run compiles)"
    m = json.loads(path.read_text(encoding="utf-8"))
    why = _prebuilt.mismatch(m, cpu_target.target_context.codegen().magic_tuple())
    if why:
        return f"not used ({why}): the cold runs compile"
    return f"usable ({m['entries']} entries, {m['bytes'] / 1e6:.1f} MB, CPU {m['magic'][1]})"


def bench(rep: C.Report, names, cold_runs: int, warm_runs: int) -> None:
    import dharm

    python = sys.executable
    src = Path(dharm.__file__).resolve().parent.parent
    tmp = Path(tempfile.mkdtemp(prefix="dharm-startup-"))
    try:
        env = C.clean_env(PYTHONPATH=src)
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        for k in ("DHARM_COMPILE_NOTICE", "DHARM_PREBUILT", "DHARM_PREBUILT_DIR"):
            env.pop(k, None)
        prebuilt = _prebuilt_state()
        rep.note(f"prebuilt tier: {prebuilt}")
        # Python's own bytecode stays where Python keeps it (the installed packages' is
        # there already); dharm's is compiled once here, so a cold row measures numba.
        subprocess.run([python, "-m", "compileall", "-q", str(src / "dharm")], env=env)
        for name in names:
            argv, limit = COMMANDS[name]
            argv = [python, *argv]
            cold, comp, warm = [], [], []
            for i in range(cold_runs):
                e = dict(env, NUMBA_CACHE_DIR=str(tmp / f"prebuilt-{name}-{i}"))
                rep.status(f"{name}: cold run {i + 1}/{cold_runs} (load {os.getloadavg()[0]:.1f})")
                cold.append(run(argv, e))
                cache = tmp / f"cache-{name}-{i}"
                e = dict(env, NUMBA_CACHE_DIR=str(cache), DHARM_PREBUILT="0")
                rep.status(
                    f"{name}: compiling run {i + 1}/{cold_runs} (load {os.getloadavg()[0]:.1f})"
                )
                comp.append(run(argv, e))
            e = dict(env, NUMBA_CACHE_DIR=str(tmp / f"cache-{name}-0"))
            for i in range(warm_runs):
                rep.status(f"{name}: warm run {i + 1}/{warm_runs}")
                warm.append(run(argv, e))
            cpu = statistics.median(c for c, _, _ in cold)
            rep.add(
                "startup",
                impl="dharm",
                mode="subprocess",
                metric="cpu_s",
                case=name,
                command=" ".join(["python", *argv[1:]])
                if name != "python"
                else "python -c load('panda') + fk + jacobian + ik",
                value=cpu,
                min=min(c for c, _, _ in cold),
                max=max(c for c, _, _ in cold),
                repeats=cold_runs,
                per_repeat=1,
                cold_cpu_s=cpu,
                cold_wall_s=statistics.median(w for _, w, _ in cold),
                compile_cpu_s=statistics.median(c for c, _, _ in comp),
                compile_wall_s=statistics.median(w for _, w, _ in comp),
                notice_compile=all(n for _, _, n in comp),
                prebuilt=prebuilt,
                warm_cpu_s=statistics.median(c for c, _, _ in warm) if warm else None,
                warm_wall_s=statistics.median(w for _, w, _ in warm) if warm else None,
                notice_cold=all(n for _, _, n in cold),
                notice_warm=any(n for _, _, n in warm),
                load_start=os.getloadavg()[0],
                target=C.target(
                    cpu,
                    "<=",
                    limit,
                    text=f"cold ≤ {limit:g} s CPU",
                    metric="cpu_s",
                ),
            )
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


#: Phase columns of the --phases table: (title, keys of _compile_phases' "phases").
PHASES = (
    ("typing", ("nopython_type_inference", "partial_type_inference")),
    ("inline", ("inline_inlinables", "inline_closure_likes", "inline_overloads")),
    ("lower", ("native_lowering",)),
    ("llvm parse", ("llvm_parse",)),
    ("llvm fn", ("llvm_function_passes",)),
    ("llvm module", ("llvm_module_passes",)),
    ("machine code", ("llvm_machine_code",)),
    ("cache write", ("cache_write",)),
)


def phases(rep: C.Report, names) -> None:
    """One cold run per command under _compile_phases.py: where the compiling goes."""
    import json

    import dharm

    python = sys.executable
    src = Path(dharm.__file__).resolve().parent.parent
    here = Path(__file__).resolve().parent
    tmp = Path(tempfile.mkdtemp(prefix="dharm-phases-"))
    try:
        env = C.clean_env(PYTHONPATH=src)
        env.pop("DHARM_COMPILE_NOTICE", None)
        for name in names:
            argv, _ = COMMANDS[name]
            out = tmp / f"{name}.json"
            e = dict(env, NUMBA_CACHE_DIR=str(tmp / f"cache-{name}"), DHARM_PREBUILT="0")
            rep.status(f"{name}: cold run with compile phases (load {os.getloadavg()[0]:.1f})")
            subprocess.run(
                [python, str(here / "_compile_phases.py"), str(out), *argv],
                env=e,
                capture_output=True,
            )
            d = json.loads(out.read_text())
            ph = d["phases"]
            split = {title: sum(ph.get(k, 0.0) for k in keys) for title, keys in PHASES}
            known = {k for _, keys in PHASES for k in keys} | {"cache_read", "llvm_link"}
            split["other passes"] = sum(v for k, v in ph.items() if k not in known)
            top = sorted(d["exclusive"].items(), key=lambda kv: -kv[1])[:8]
            rep.add(
                "startup_phases",
                impl="dharm",
                mode="subprocess",
                metric="cpu_s",
                case=name,
                value=d["total_cpu_s"],
                min=d["total_cpu_s"],
                max=d["total_cpu_s"],
                repeats=1,
                per_repeat=1,
                compiled=d["compiled"],
                phases=split,
                top_exclusive={k: round(v, 3) for k, v in top},
                load_start=os.getloadavg()[0],
            )
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def print_phases(rep: C.Report) -> None:
    rows = [r for r in rep.rows if r["bench"] == "startup_phases"]
    if not rows:
        return
    cols = [
        ("command", lambda r: r["case"], "left"),
        ("CPU", lambda r: f"{r['value']:.1f}", "right"),
    ]
    for title in [t for t, _ in PHASES] + ["other passes"]:
        cols.append((title, lambda r, t=title: f"{r['phases'][t]:.1f}", "right"))
    cols.append(("compiled", lambda r: str(r["compiled"]), "right"))
    rep.table("Cold compile phases [CPU s] (one run per command)", rows, cols)
    for r in rows:
        top = ", ".join(f"{k.split('.', 2)[-1]} {v:.1f}" for k, v in r["top_exclusive"].items())
        rep.note(f"{r['case']}: costliest compiles (exclusive CPU s): {top}")


def print_table(rep: C.Report) -> None:
    def f(x):
        return "—" if x is None else f"{x:.2f}"

    def said(x: bool) -> str:
        return "yes" if x else "no"

    rep.table(
        "Start-up [s] — cold: empty user cache, with the prebuilt tier and with "
        "DHARM_PREBUILT=0 (compiling); warm: the cache the compiling run filled",
        [r for r in rep.rows if r["bench"] == "startup"],
        [
            ("command", lambda r: r["case"], "left"),
            ("cold CPU", lambda r: f(r["cold_cpu_s"]), "right"),
            ("cold wall", lambda r: f(r["cold_wall_s"]), "right"),
            ("compiling CPU", lambda r: f(r["compile_cpu_s"]), "right"),
            ("compiling wall", lambda r: f(r["compile_wall_s"]), "right"),
            ("warm CPU", lambda r: f(r.get("warm_cpu_s")), "right"),
            ("warm wall", lambda r: f(r.get("warm_wall_s")), "right"),
            ("runs", lambda r: str(r["repeats"]), "right"),
            (
                "notice cold/compiling/warm",
                lambda r: "/".join(
                    said(r[k]) for k in ("notice_cold", "notice_compile", "notice_warm")
                ),
                "left",
            ),
            ("target", lambda r: f"{r['target']['text']} {C.pass_mark(r['target'])}", "left"),
        ],
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="one cold and one warm run per command")
    ap.add_argument("--cold", type=int, default=None, help="cold runs per command (default 2)")
    ap.add_argument("--warm", type=int, default=None, help="warm runs per command (default 3)")
    ap.add_argument(
        "--commands", default=",".join(COMMANDS), help="subset of " + ",".join(COMMANDS)
    )
    ap.add_argument("--json-only", action="store_true", help="print only the JSON lines")
    ap.add_argument(
        "--phases", action="store_true", help="also one cold run per command split by phase"
    )
    args = ap.parse_args(argv)
    names = args.commands.split(",")
    for name in names:
        if name not in COMMANDS:
            ap.error(f"--commands: expected names from {list(COMMANDS)}, got {name!r}")
    cold = args.cold if args.cold is not None else (1 if args.quick else 2)
    warm = args.warm if args.warm is not None else (1 if args.quick else 3)
    rep = C.Report("startup", json_only=args.json_only)
    rep.add_env(cold_runs=cold, warm_runs=warm)
    bench(rep, names, cold, warm)
    if args.phases:
        phases(rep, names)
    load = os.getloadavg()[0]
    if load > 0.5 * (os.cpu_count() or 1):
        rep.note(
            f"machine busy: 1-min load average {load:.1f} on {os.cpu_count()} CPUs at the end; "
            "CPU seconds are less affected than wall seconds, but still pessimistic"
        )
    print_table(rep)
    print_phases(rep)
    rep.print_notes()
    rep.print_json()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

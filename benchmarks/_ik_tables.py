"""The IK benchmark's tables (see `bench_ik.py`)."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _common as C  # noqa: E402
from _ik_queries import RTB_LOOSE  # noqa: E402


# --------------------------------------------------------------------------- output
def _pct(x):
    return "—" if x is None else f"{100 * x:.2f}%"


def _ratio(row, peer="rtb", key="ratio_vs"):
    r = (row.get(key) or {}).get(peer)
    return "" if r is None else f"{r:.3f}×"


def _impl(row):
    if row["impl"] == "rtb":
        return "rtb ik_LM tol=1e-6 (loose)" if row.get("tol") == RTB_LOOSE else "rtb ik_LM"
    return row["impl"]


def _solver_mix(row):
    # dharm's solvers by share of the queries: "closed_form", "numerical 97% + closed_form 3%".
    mix = row.get("solver")
    if not mix:
        return ""
    total = sum(mix.values())
    parts = sorted(mix.items(), key=lambda kv: -kv[1])
    if len(parts) == 1:
        return parts[0][0]
    return " + ".join(f"{k} {100 * v / total:.0f}%" for k, v in parts)


def _marks(row):
    return " ".join(C.pass_mark(t) for t in C.row_targets(row))


def print_tables(rep: C.Report, cfg) -> None:
    rows = rep.rows
    note = (
        f"value = median over {cfg.blocks} blocks of the mean time per query (failures "
        "included); ratio = dharm / rtb, median of per-block ratios of wall time (CPU ÷ rtb: of "
        "process CPU time); success re-checked: |e| ≤ 1e-6 m / rad and inside the limits"
    )
    cols = [
        ("robot", lambda r: r["robot"], "left"),
        ("seeds", lambda r: r.get("seeds", ""), "left"),
        ("calling", lambda r: r.get("calling", ""), "left"),
        ("impl", _impl, "left"),
        ("solver", _solver_mix, "left"),
        ("model", lambda r: r["model"], "left"),
        ("N", lambda r: f"{r['queries']:,}", "right"),
        ("solved", lambda r: _pct(r["solve_rate"]), "right"),
        ("own flag", lambda r: _pct(r["flag_rate"]), "right"),
        ("µs/query", lambda r: C.fmt_num(r["value"]), "right"),
        ("mean µs (all)", lambda r: C.fmt_num(r["mean_us"]), "right"),
        ("median query µs", lambda r: C.fmt_num(r["median_query_us"]), "right"),
        ("CPU µs/query", lambda r: C.fmt_num(r.get("cpu_us_per_query")), "right"),
        ("iters", lambda r: f"{r['mean_iterations']:.1f}", "right"),
        ("÷ rtb", _ratio, "right"),
        ("CPU ÷ rtb", lambda r: _ratio(r, "rtb", "cpu_ratio_vs"), "right"),
        ("targets", _marks, "left"),
    ]
    rep.table(
        f"IK protocol, {cfg.targets:,} targets per robot — {note}",
        [r for r in rows if r["bench"] == "ik_single"],
        cols,
    )
    ns_cols = [
        ("robot", lambda r: r["robot"], "left"),
        ("pinned", lambda r: f"{r['pinned']['joint']} ±{r['pinned']['within']:g}", "left"),
        ("impl", _impl, "left"),
        ("solver", _solver_mix, "left"),
        ("solved", lambda r: _pct(r["solve_rate"]), "right"),
        ("|e|≤1e-6", lambda r: _pct(r.get("strict_rate", r["solve_rate"])), "right"),
        ("own flag", lambda r: _pct(r["flag_rate"]), "right"),
        ("µs/query", lambda r: C.fmt_num(r["value"]), "right"),
        ("mean µs (all)", lambda r: C.fmt_num(r["mean_us"]), "right"),
        ("CPU µs/query", lambda r: C.fmt_num(r.get("cpu_us_per_query")), "right"),
        ("÷ rtb", _ratio, "right"),
        ("÷ rtb loose", lambda r: _ratio(r, "rtb_loose"), "right"),
        ("targets", _marks, "left"),
    ]
    rep.table(
        "Near-singular targets (q* joint pinned near its singular value, clipped into the "
        "limits; random seeds) — 'solved' for the loose row = its own flag + limits",
        [r for r in rows if r["bench"] == "ik_near_singular"],
        ns_cols,
    )
    rep.table(
        "Batch IK: robot.ik(T_stack, Q0_stack) [solves per second] — "
        "median of the timed repeats; CPU = process CPU time per solve, all threads; method "
        'numerical: the same call with method="numerical" (no closed form), a diagnostic',
        [r for r in rows if r["bench"] == "ik_batch"],
        [
            ("robot", lambda r: r["robot"], "left"),
            ("model", lambda r: r["model"], "left"),
            ("method", lambda r: r.get("method", ""), "left"),
            ("N", lambda r: f"{r['per_repeat']:,}", "right"),
            ("repeats", lambda r: str(r["repeats"]), "right"),
            ("solves/s", lambda r: C.fmt_num(r["value"]), "right"),
            ("min–max", lambda r: f"{C.fmt_num(r['min'])}–{C.fmt_num(r['max'])}", "right"),
            ("CPU µs/solve", lambda r: C.fmt_num((r.get("cpu_ns_per_item") or 0) / 1e3), "right"),
            ("solved", lambda r: _pct(r["solve_rate"]), "right"),
            ("target", _marks, "left"),
        ],
    )
    rep.table(
        "ik_all (every solution, closed form) [µs per call]",
        [r for r in rows if r["bench"] == "ik_all" and "value" in r],
        [
            ("robot", lambda r: r["robot"], "left"),
            ("model", lambda r: r["model"], "left"),
            ("limits span", lambda r: f"{r['qlim_span_deg']:.0f}°", "right"),
            ("µs/call", lambda r: C.fmt_num(r["value"]), "right"),
            ("min–max", lambda r: f"{C.fmt_num(r['min'])}–{C.fmt_num(r['max'])}", "right"),
            ("CPU µs/call", lambda r: C.fmt_num(r.get("cpu_us_per_call")), "right"),
            (
                "solutions mean (min–max)",
                lambda r: f"{r['solutions_mean']:.1f} ({r['solutions_min']}–{r['solutions_max']})",
                "right",
            ),
            ("distinct mod 2π", lambda r: f"{r['distinct_mod_2pi_mean']:.2f}", "right"),
            ("q* found", lambda r: _pct(r["found_q_star"]), "right"),
            ("all verified", lambda r: _pct(r["all_verified"]), "right"),
            ("target", _marks, "left"),
        ],
    )
    summary = [(r, t) for r in rows for t in C.row_targets(r)]
    if summary and not rep.json_only:
        from rich.markup import escape
        from rich.table import Table

        tab = Table(title="Targets", title_justify="left", title_style="bold")
        for h, j in (
            ("target", "left"),
            ("bench", "left"),
            ("robot", "left"),
            ("variant", "left"),
            ("value", "right"),
            ("threshold", "right"),
            ("", "left"),
        ):
            tab.add_column(h, justify=j)
        for r, t in summary:
            variant = r.get("seeds", "")
            if r.get("pinned"):
                variant = f"{r['pinned']['joint']} ±{r['pinned']['within']:g}"
            tab.add_row(
                escape(t["text"]),
                r["bench"],
                f"{r['robot']} ({r['model']})",
                variant,
                C.fmt_num(t["value"]),
                C.fmt_num(t["threshold"]),
                C.pass_mark(t),
            )
        rep.out.print(tab)
    rep.print_notes()

"""Dask: the speed-up of 2 worker processes over 1 on a large scan, and the cost of a chunk.

    python benchmarks/bench_distributed.py [--quick]

Rows: a 10⁷-point three-joint scan of the LWR4 on a LocalCluster of 1 and of 2 worker
processes (one thread each), the same scan on this process (numba on every core), and
the per-chunk overhead (a map of chunks that do almost nothing). Every remote result is
checked bit for bit against the local one. CPU time of the workers is not in this
process's figure, so the wall time is the one to read; the load average is printed
beside it.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numpy as np

import dharm
from dharm.distributed import map_batches, session
from dharm.singularity import scan


def _median_wall(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def _noop(x):
    return x


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="a 10⁶-point scan, one repeat")
    args = parser.parse_args()
    robot = dharm.load("lwr4")
    grid = (100, 100, 100) if args.quick else (200, 250, 200)
    ranges = {j: (-2.0, 2.0, k) for j, k in zip(("J2", "J4", "J6"), grid, strict=True)}
    q = np.full(7, 0.3)
    points = int(np.prod(grid))
    repeats = 1 if args.quick else 3
    scan(robot, {"J2": (-2, 2, 10), "J4": (-2, 2, 10)}, q)  # compile or load the cache
    reference = scan(robot, ranges, q)
    rows = [
        {
            "bench": "scan",
            "impl": "local (numba threads)",
            "points": points,
            "wall_s": _median_wall(lambda: scan(robot, ranges, q), repeats),
        }
    ]
    for workers in (1, 2):
        with session(f"local:{workers}") as client:
            scan(robot, {"J2": (-2, 2, 10), "J4": (-2, 2, 10)}, q, client=client)  # warm
            smap = scan(robot, ranges, q, client=client)
            same = all(
                np.array_equal(getattr(smap, f), getattr(reference, f))
                for f in ("sigma_min", "condition", "manipulability", "parallel_index")
            )
            wall = _median_wall(lambda c=client: scan(robot, ranges, q, client=c), repeats)
            rows.append(
                {
                    "bench": "scan",
                    "impl": f"dask, {workers} worker process(es)",
                    "points": points,
                    "wall_s": wall,
                    "identical": same,
                }
            )
            if workers == 2:
                chunks = 200
                x = np.zeros(chunks * 8)
                map_batches(_noop, x, client=client, chunk=8)  # warm
                wall = _median_wall(
                    lambda c=client, x=x: map_batches(_noop, x, client=c, chunk=8), repeats
                )
                rows.append(
                    {
                        "bench": "chunk overhead",
                        "impl": "dask, 2 worker processes",
                        "chunks": chunks,
                        "ms_per_chunk": 1e3 * wall / chunks,
                    }
                )
    one = next(r["wall_s"] for r in rows if r["impl"].startswith("dask, 1"))
    two = next(r["wall_s"] for r in rows if r["impl"].startswith("dask, 2"))
    load = os.getloadavg()[0]
    print(f"load average {load:.2f} on {os.cpu_count()} cores")
    for r in rows:
        figure = f"{r['wall_s']:.2f} s" if "wall_s" in r else f"{r['ms_per_chunk']:.2f} ms/chunk"
        print(
            f"{r['bench']:15s} {r['impl']:28s} {figure}"
            + (f"  identical: {r['identical']}" if "identical" in r else "")
        )
    print(f"speed-up of 2 workers over 1: {one / two:.2f}×")
    for r in rows:
        print(json.dumps({"suite": "distributed", "load": load, **r}))


if __name__ == "__main__":
    main()

"""Harness scaling and overhead: one suite run from scratch with 1 and with 2 workers.

    python benchmarks/bench_scaling.py [--suite quick] [--out runs/bench-scaling]

Each run goes into its own fresh results directory through the real command
(``lkbench bench``). Reported: wall time per worker count and the speed-up; the
harness's overhead per cell, i.e. what the single-worker run costs beyond the work
its cells report in their records (train + evaluation), split into the cell
process's start-up (interpreter, imports, env build: measured by starting the
worker on nothing) and the rest (hashing, writing records, polling). Nothing else
should run on the machine meanwhile: it measures wall time.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

from lkbench.bench.cells import expand
from lkbench.bench.suites import load_suite


def run(suite: str, results: Path, workers: int) -> float:
    if results.exists():
        shutil.rmtree(results)
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "lkbench", "bench", "--suite", suite, "--results", str(results),
         "--workers", str(workers)],
        check=True,
        stdout=subprocess.DEVNULL,
    )  # fmt: skip
    return time.perf_counter() - start


def worker_startup_s(repeats: int = 3) -> float:
    """A cell process's fixed cost: the worker's imports (torch, SB3, lkbench)."""
    code = (
        "import lkbench.bench.worker, torch, stable_baselines3, lkbench.run.train, "
        "lkbench.run.evaluation"
    )
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True)
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="quick")
    parser.add_argument("--out", type=Path, default=Path("runs/bench-scaling"))
    args = parser.parse_args()
    cells = expand(load_suite(args.suite))
    walls = {w: run(args.suite, args.out / f"workers-{w}", w) for w in (2, 1)}
    records = [
        json.loads(p.read_text())
        for p in (args.out / "workers-1" / load_suite(args.suite).name).glob("*/record.json")
    ]
    assert len(records) == len(cells), "a cell did not finish"
    work = sum(r["wall_time_s"] for r in records)
    startup = worker_startup_s()
    overhead = (walls[1] - work) / len(cells)
    print(f"suite {args.suite}: {len(cells)} cells")
    print(f"  1 worker   {walls[1] / 60:6.1f} min")
    print(f"  2 workers  {walls[2] / 60:6.1f} min   speed-up {walls[1] / walls[2]:.2f}x")
    print(
        f"  overhead per cell (1 worker, beyond train + evaluation): {overhead:.2f} s, "
        f"of which the cell process's imports {startup:.2f} s and the harness "
        f"{overhead - startup:.2f} s"
    )


if __name__ == "__main__":
    main()

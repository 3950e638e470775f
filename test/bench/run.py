#!/usr/bin/env python3
"""make bench: runs every test/bench/bench_*.py, prints a table, writes it to docs/results/benchmarks/
bench.json and regenerates docs/benchmarks.md's block from it (hybrid_sa.campaigns.pages.benchmarks).

A benchmark module defines benchmarks(), yielding (name, target, fn, repeats): fn() is timed
`repeats` times after one warm-up call; target is the speed goal as text (e.g. "< 16.7 ms, 60 Hz"), or
a function giving that text once every benchmark has run (a ratio to rows measured after it).
repeats 0: fn() is called once and measures itself, returning its samples in seconds (e.g. the
latencies of many ticks of a running graph); the row's statistics are over those samples.
"""

import glob
import importlib.util
import json
import os
import platform
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def load(path):
    spec = importlib.util.spec_from_file_location(os.path.basename(path)[:-3], path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def time_it(fn, repeats):
    """Samples [s]: `repeats` timings of fn() after a warm-up call, or (repeats 0) what fn() returns."""
    if repeats == 0:
        return list(fn())
    fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return times


def p99(samples):
    return statistics.quantiles(samples, n=100, method="inclusive")[98] if len(samples) > 1 else samples[0]


def main(only=()):
    rows = []
    for path in sorted(glob.glob(os.path.join(HERE, "bench_*.py"))):
        for name, target, fn, repeats in load(path).benchmarks():
            if only and not any(o in name for o in only):
                continue
            samples = time_it(fn, repeats)
            stats = (statistics.median(samples), p99(samples), min(samples), max(samples))
            rows.append((name,) + tuple("%.3f" % (v * 1e3) for v in stats) + (str(len(samples)), target))
            print("%-48s median %9s ms, p99 %9s ms" % (name, rows[-1][1], rows[-1][2]), flush=True)
    rows = [r[:-1] + (r[-1]() if callable(r[-1]) else r[-1],) for r in rows]
    header = ("benchmark", "median ms", "p99 ms", "min ms", "max ms", "runs", "target")
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    table = "\n".join(lines)
    print("\n" + table)
    if not only:
        from hybrid_sa.campaigns.publish import write_docs

        path = os.path.join(ROOT, "docs", "results", "benchmarks", "bench.json")
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            json.dump(
                {
                    "machine": platform.machine(),
                    "python": platform.python_version(),
                    "cpus": os.cpu_count(),
                    "date": time.strftime("%Y-%m-%d"),
                    "rows": rows,
                },
                f,
                indent=1,
            )
            f.write("\n")
        write_docs(ROOT, ("docs/benchmarks.md",))  # its block's only source is bench.json


if __name__ == "__main__":
    main(sys.argv[1:])

#!/usr/bin/env python3
"""make bench: runs every test/bench/bench_*.py and prints (and writes docs/benchmarks.md) a table.

A benchmark module defines benchmarks(), yielding (name, target, fn, repeats): fn() is timed
`repeats` times after one warm-up call; target is the speed goal as text (e.g. "< 16.7 ms, 60 Hz").
"""
import glob
import importlib.util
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
    fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times), max(times)


def main(only=()):
    rows = []
    for path in sorted(glob.glob(os.path.join(HERE, "bench_*.py"))):
        for name, target, fn, repeats in load(path).benchmarks():
            if only and not any(o in name for o in only):
                continue
            med, lo, hi = time_it(fn, repeats)
            rows.append((name, "%.3f" % (med * 1e3), "%.3f" % (lo * 1e3), "%.3f" % (hi * 1e3), str(repeats), target))
            print("%-48s median %9s ms" % (name, rows[-1][1]), flush=True)
    header = ("benchmark", "median ms", "min ms", "max ms", "runs", "target")
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    table = "\n".join(lines)
    print("\n" + table)
    if not only:
        with open(os.path.join(ROOT, "docs", "benchmarks.md"), "w") as f:
            f.write("# Benchmarks\n\n`make bench` on %s, Python %s, %d CPUs, %s.\n\n%s\n"
                    % (platform.machine(), platform.python_version(), os.cpu_count(),
                       time.strftime("%Y-%m-%d"), table))


if __name__ == "__main__":
    main(sys.argv[1:])

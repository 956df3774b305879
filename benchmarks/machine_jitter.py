"""How often this machine interrupts a short computation: the latency tail any controller timing sees.

    python benchmarks/machine_jitter.py

Times a fixed pure-Python loop (about 2, 6 and 24 µs) 3000 times each with the clock the control
loop uses (time.perf_counter_ns) and prints p50, p99, max and how many repetitions took more than
50 µs or 3x the median. On an idle dedicated core those counts are near zero; on a shared VM they
are what a controller's p99 is made of (docs/gp-speed.md, docs/loop.md).
"""

from __future__ import annotations

import time

import numpy as np

CLOCK = time.perf_counter_ns


def work(n: int) -> int:
    s = 0
    for i in range(n):
        s += i
    return s


def main() -> None:
    print("| loop of | p50 µs | p99 µs | max µs | > 50 µs | > 3x p50 |")
    print("|---|---|---|---|---|---|")
    for n in (100, 300, 1000):
        ns = np.empty(3000, np.int64)
        for k in range(3000):
            c = CLOCK()
            work(n)
            ns[k] = CLOCK() - c
        us = ns / 1e3
        p50 = np.percentile(us, 50)
        slow, slow3 = int((us > 50).sum()), int((us > 3 * p50).sum())
        print(f"| {n} additions | {p50:.1f} | {np.percentile(us, 99):.1f} | {us.max():.0f} | {slow} / 3000 | {slow3} / 3000 |")


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Python call overhead per query: strata.pdf and strata.sample at N = 1 and
N = 10^5, wall and process CPU time per query, to set against the C++ loop
(build/strata-bench --benchmark_filter='BM_(Pdf|Sample)/rough_plastic').

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py
"""
import pathlib
import time

import numpy as np

import strata

ROOT = pathlib.Path(__file__).resolve().parents[1]


def per_query(fn, n, repeats):
    """Fastest of `repeats` runs: (wall ns, CPU ns) per query."""
    best = (float("inf"), float("inf"))
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        fn()
        w1, c1 = time.perf_counter(), time.process_time()
        best = min(best, ((w1 - w0) * 1e9 / n, (c1 - c0) * 1e9 / n))
    return best


def main():
    m = strata.load_material(ROOT / "examples" / "materials" / "rough-plastic.json")
    rng = np.random.default_rng(1)
    wo1 = strata.direction(40.0, 0.0)
    print(f"{'call':<8}{'N':>8}{'wall ns/query':>16}{'CPU ns/query':>15}")
    for n in (1, 100_000):
        t = np.degrees(np.arccos(rng.uniform(-1, 1, n)))
        wi = strata.direction(t, rng.uniform(0, 360, n))
        wo = np.ascontiguousarray(np.tile(wo1, (n, 1)))
        strata.pdf(m, wo, wi)  # the pdf fit, once
        reps = 2000 if n == 1 else 5
        for name, fn in (("pdf", lambda: strata.pdf(m, wo, wi)), ("sample", lambda: strata.sample(m, wo))):
            wall, cpu = per_query(fn, n, reps)
            print(f"{name:<8}{n:>8}{wall:>16.1f}{cpu:>15.1f}")


if __name__ == "__main__":
    main()

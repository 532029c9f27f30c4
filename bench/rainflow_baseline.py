"""Baseline for `cargo bench --bench fatigue`: the PyPI `rainflow` package (ASTM E1049-85) on
the same record, read from a little-endian f64 file. Prints one JSON line: seconds (median of
runs), samples per second, and the cycle sums that cross-check the counts."""
import json
import sys
import time

import numpy as np
import rainflow

path, runs = sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 3
x = np.fromfile(path, dtype="<f8")
times = []
for _ in range(runs):
    t0 = time.perf_counter()
    cycles = list(rainflow.extract_cycles(x))
    times.append(time.perf_counter() - t0)
times.sort()
t = times[len(times) // 2]
counts = sum(c[2] for c in cycles)
m3 = sum(c[2] * c[0] ** 3 for c in cycles)
print(json.dumps({
    "package": "rainflow " + getattr(rainflow, "__version__", "?"),
    "seconds": t,
    "samples_per_second": len(x) / t,
    "cycles": counts,
    "sum_count_range_cubed": m3,
}))

#!/usr/bin/env python3
"""The peer side of `odori bench dtw`: dtaidistance (its C implementation) on the same
segments odori matched. Reads the segments odori wrote (JSON: a list of [[x, y, z], ...]),
computes the all-pairs DTW matrix with dtaidistance's n-dimensional DTW (squared local cost,
square root at the end) in parallel and single-threaded, and writes the upper triangle and
the timings as JSON. `odori bench dtw` installs dtaidistance into a virtual environment
under target/ when it is missing."""
import json
import sys
import time

import numpy as np
from dtaidistance import dtw, dtw_ndim

if not dtw.try_import_c():
    sys.exit("dtaidistance's C library is not available: the comparison would be unfair")

segments = [np.asarray(s, dtype=np.double) for s in json.load(open(sys.argv[1]))]
out = {"segments": len(segments)}
for name, parallel in (("parallel", True), ("single", False)):
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        m = dtw_ndim.distance_matrix_fast(segments, parallel=parallel)
        best = min(best, time.perf_counter() - t0)
    out[name + "_seconds"] = best
n = len(segments)
out["upper"] = [float(m[i][j]) for i in range(n) for j in range(i + 1, n)]
json.dump(out, open(sys.argv[2], "w"))

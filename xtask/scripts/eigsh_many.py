#!/usr/bin/env python3
"""The peer of `cargo xtask bench-describe`: scipy's eigsh (ARPACK + SuperLU shift-invert) on
several exported problems in turn, as a scipy descriptor pipeline solves its operators.
Usage: eigsh_many.py K DIR... Prints one JSON object: the seconds of each solve."""
import json
import sys
import time

from scipy.sparse.linalg import eigsh

from eigsh_bench import load

k = int(sys.argv[1])
seconds = []
for d in sys.argv[2:]:
    B, M = load(d)
    t = time.perf_counter()
    eigsh(B, k, M=M, sigma=-1e-8, which="LM")
    seconds.append(time.perf_counter() - t)
print(json.dumps({"seconds": seconds}))

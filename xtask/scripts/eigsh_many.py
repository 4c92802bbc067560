#!/usr/bin/env python3
"""The peer of `cargo xtask bench-describe`: scipy's eigsh (ARPACK + SuperLU shift-invert) on
several exported problems in turn, as a scipy descriptor pipeline solves its operators.
Usage: eigsh_many.py K DIR... Prints one JSON object: the seconds of each solve."""
import json
import sys
import time

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import eigsh

k = int(sys.argv[1])
seconds = []
for d in sys.argv[2:]:
    n = json.load(open(f"{d}/meta.json"))["n"]
    indptr = np.fromfile(f"{d}/indptr.bin", dtype="<u8").astype(np.int64)
    indices = np.fromfile(f"{d}/indices.bin", dtype="<u8").astype(np.int64)
    data = np.fromfile(f"{d}/data.bin", dtype="<f8")
    mass = np.fromfile(f"{d}/mass.bin", dtype="<f8")
    B = sp.csc_matrix((data, indices, indptr), shape=(n, n))
    M = sp.diags(mass).tocsc()
    t = time.perf_counter()
    eigsh(B, k, M=M, sigma=-1e-8, which="LM")
    seconds.append(time.perf_counter() - t)
print(json.dumps({"seconds": seconds}))

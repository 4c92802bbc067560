#!/usr/bin/env python3
"""The peer of `cargo xtask bench-eigs`: scipy's eigsh (ARPACK + SuperLU shift-invert) on the
matrices xtask exported. Usage: eigsh_bench.py DIR K. Prints one JSON object."""
import json
import sys
import time

import numpy as np
import scipy
import scipy.sparse as sp
from scipy.sparse.linalg import eigsh


def load(d):
    """(B, M) of a problem exported by xtask into directory d."""
    n = json.load(open(f"{d}/meta.json"))["n"]
    indptr = np.fromfile(f"{d}/indptr.bin", dtype="<u8").astype(np.int64)
    indices = np.fromfile(f"{d}/indices.bin", dtype="<u8").astype(np.int64)
    data = np.fromfile(f"{d}/data.bin", dtype="<f8")
    mass = np.fromfile(f"{d}/mass.bin", dtype="<f8")
    return sp.csc_matrix((data, indices, indptr), shape=(n, n)), sp.diags(mass).tocsc()


def main():
    d, k = sys.argv[1], int(sys.argv[2])
    B, M = load(d)
    t = time.perf_counter()
    vals, vecs = eigsh(B, k, M=M, sigma=-1e-8, which="LM")
    seconds = time.perf_counter() - t
    order = np.argsort(vals)
    vals, vecs = vals[order], vecs[:, order]
    R = B @ vecs - (M @ vecs) * vals
    b_norm = abs(B).sum(axis=0).max()
    rel = np.linalg.norm(R, axis=0) / (b_norm * np.linalg.norm(vecs, axis=0))
    orth = np.abs(vecs.T @ (M @ vecs) - np.eye(k)).max()
    print(json.dumps({
        "seconds": seconds,
        "max_relative_residual": float(rel.max()),
        "orthogonality": float(orth),
        "last_value": float(vals[-1]),
        "scipy": scipy.__version__,
    }))


if __name__ == "__main__":
    main()

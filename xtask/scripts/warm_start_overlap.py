"""How much of one ALBO operator's eigenspace a neighbouring operator's eigenvectors already hold:
the measurement behind the decision not to warm-start the eigensolves across angles (issue 22).

usage:
  for th in 0 0.19634954 0.39269908 1.5707963; do
    asmw spectrum MESH --k 200 --alpha 10 --theta $th --vectors e_$th.npy -q; done
  asmw spectrum MESH --k 200 --alpha 0 --vectors e_iso.npy -q
  python3 warm_start_overlap.py e_0.npy e_0.19634954.npy e_0.39269908.npy e_1.5707963.npy e_iso.npy

For every other operator's eigenvectors: the relative residual of each one's least-squares
projection onto the span of the first file's K eigenvectors (0: already in the span, 1: orthogonal
to it). A warm start from that span saves about log10(1/residual) of the ~14 digits a cold solve
must find.
"""

import sys

import numpy as np


def main():
    base, _ = np.linalg.qr(np.load(sys.argv[1]))
    for path in sys.argv[2:]:
        e = np.load(path)
        res = np.linalg.norm(e - base @ (base.T @ e), axis=0) / np.linalg.norm(e, axis=0)
        print(
            f"{path}: residual median {np.median(res):.2e}, 90th percentile "
            f"{np.quantile(res, 0.9):.2e}, first 50 at most {res[:50].max():.2e}, "
            f"above 0.1 for {(res > 0.1).sum()} of {len(res)}"
        )


if __name__ == "__main__":
    main()

"""The peer side of `cargo xtask bench-maps`: pyFM (pip install pyfmaps) on the same pairs.

usage: python3 pyfm_maps.py JOB.json OUT.json

JOB.json: {"shapes": {name: {"mesh": path}}, "pairs": [{"source", "target", "nn"}]},
"nn" a list, our ASMWD nearest-neighbour map source -> target (mesh numbering).
For every pair, two pipelines as in pyFM's example notebook (../shared/docs/anchors.md):
  wks:   pyFM's WKS (100 energies, every 5th kept), its 30x30 fit (w_descr 1, w_lap 1e-2,
         w_dcomm 0.1, w_orient 0), ZoomOut 30 -> 100 by 5;
  asmwd: pyFM's ZoomOut 20 -> 100 by 5 from our ASMWD nearest-neighbour map.
Eigenbases (200, pyFM's own) and descriptors are computed untimed, as the benchmark gives
both sides their bases and descriptors; "seconds" is fit + ZoomOut + the final pointwise map.
Writes {"pairs": [{"wks": {"map", "seconds"}, "asmwd": {...}}], "version": pyFM's}.
"""

import json
import sys
import time

import numpy as np

try:
    import pyFM
    from pyFM.functional import FunctionalMapping
    from pyFM.mesh import TriMesh
    import pyFM.refine.zoomout as zoomout
    import pyFM.spectral as spectral
except ImportError as e:
    print(f"pyFM is not installed ({e}): pip install pyfmaps", file=sys.stderr)
    sys.exit(3)


def main():
    job = json.load(open(sys.argv[1]))
    meshes = {}

    def mesh(name):
        if name not in meshes:
            m = TriMesh.load(job["shapes"][name]["mesh"], area_normalize=True, center=False)
            m.process(k=200, intrinsic=False, verbose=False)
            meshes[name] = m
        return meshes[name]

    out = []
    for i, pair in enumerate(job["pairs"]):
        # pyFM's maps run mesh2 -> mesh1: mesh1 is our target, mesh2 our source.
        m1, m2 = mesh(pair["target"]), mesh(pair["source"])
        model = FunctionalMapping(m1, m2)
        model.preprocess(subsample_step=5, descr_type="WKS", n_descr=100, k_process=200)
        t = time.perf_counter()
        model.fit(K=(30, 30), w_descr=1e0, w_lap=1e-2, w_dcomm=1e-1, w_orient=0)
        fm = model.zoomout_refine(nit=14, step=5)
        wks = model.get_p2p(FM=fm, n_jobs=1)
        t_wks = time.perf_counter() - t

        nn = np.asarray(pair["nn"], dtype=np.int64)
        t = time.perf_counter()
        fm = spectral.mesh_p2p_to_FM(nn, m1, m2, dims=20)
        fm = zoomout.mesh_zoomout_refine(fm, m1, m2, nit=16, step=5, verbose=False)
        asmwd = spectral.mesh_FM_to_p2p(fm, m1, m2, n_jobs=1)
        t_asmwd = time.perf_counter() - t

        out.append(
            {
                "wks": {"map": [int(x) for x in wks], "seconds": t_wks},
                "asmwd": {"map": [int(x) for x in asmwd], "seconds": t_asmwd},
            }
        )
        print(
            f"pyFM [{i + 1}/{len(job['pairs'])}] {pair['source']} -> {pair['target']}: "
            f"wks {t_wks:.1f} s, asmwd {t_asmwd:.1f} s",
            file=sys.stderr,
            flush=True,
        )
    json.dump({"pairs": out, "version": getattr(pyFM, "__version__", "?")}, open(sys.argv[2], "w"))


if __name__ == "__main__":
    main()

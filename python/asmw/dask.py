"""Describe a folder of meshes on a Dask cluster: one task per mesh, one ``.npy`` per mesh.

>>> from distributed import Client                                   # doctest: +SKIP
>>> client = Client("tcp://scheduler:8786")                          # doctest: +SKIP
>>> asmw.dask.describe_files(client, glob.glob("scans/*.ply"), "out", k=200)  # doctest: +SKIP
{'scans/a.ply': 'done', 'scans/b.ply': 'skipped', 'scans/c.ply': 'MeshError: ...'}

Meshes whose ``out_dir/NAME.npy`` exists are skipped (so a rerun continues a broken one), each
result is written to a temporary name and renamed (a killed worker leaves no half file), and a
mesh that fails fails alone: its entry says why. Every keyword goes to ``asmw.describe``; give
``threads=1`` when the cluster already runs one task per core.
"""

from __future__ import annotations

import os


def _describe_one(path, out_path, options):
    import numpy as np

    import asmw

    try:
        V, F = asmw.read_mesh(path)
        D = asmw.describe(V, F, **options)
        tmp = out_path + ".part.npy"
        np.save(tmp, D)
        os.replace(tmp, out_path)
        return "done"
    except Exception as e:  # one mesh fails alone, with its reason
        return f"{type(e).__name__}: {e}"


def output_path(path, out_dir):
    """Where ``describe_files`` writes the descriptor of ``path``: ``out_dir/STEM.npy``."""
    stem = os.path.splitext(os.path.basename(path))[0]
    return os.path.join(out_dir, stem + ".npy")


def describe_files(client, paths, out_dir, **options):
    """Describes every mesh of ``paths`` on the cluster of ``client`` (a
    ``distributed.Client``) into ``out_dir``; returns ``{path: "done" | "skipped" | error}``
    once all tasks have finished."""
    os.makedirs(out_dir, exist_ok=True)
    status = {}
    futures = {}
    for p in paths:
        p = str(p)
        out = output_path(p, out_dir)
        if os.path.exists(out):
            status[p] = "skipped"
            continue
        futures[p] = client.submit(_describe_one, p, out, dict(options), pure=False,
                                   key=f"asmw-describe-{os.path.basename(p)}-{len(futures)}")
    for p, f in futures.items():
        status[p] = f.result()
    return status

"""asmw: anisotropic spectral shape analysis on numpy arrays.

Meshes are plain arrays: ``V`` (n × 3, float64 or float32) and ``F`` (m × 3 integers), any
memory layout. Every mesh is checked and repaired as the ``asmw`` command repairs it; results
come back in your vertex numbering (NaN rows, or -1 in maps, for vertices that repair removed).
Long calls release the GIL and can be interrupted with Ctrl-C. An argument out of range raises
``ValueError`` before any work; a mesh, descriptor or map that cannot be made raises
``MeshError``, ``DescriptorError`` or ``MatchError`` (each an ``AsmwError``).

>>> import numpy as np, asmw
>>> V, F = asmw.read_mesh("fixtures/bunny_small.off")          # doctest: +SKIP
>>> D = asmw.describe(V, F)                                      # (n, 48) ASMWD  # doctest: +SKIP
>>> m = asmw.match(D, asmw.describe(V2, F2))                     # doctest: +SKIP
"""

from __future__ import annotations

import numpy as np

from . import _asmw
from ._asmw import AsmwError, DescriptorError, MatchError, MeshError, __version__

__all__ = [
    "AsmwError", "MeshError", "DescriptorError", "MatchError", "DESCRIPTORS", "REFINEMENTS",
    "BASELINE_KEYWORDS",
    "read_mesh", "write_mesh", "describe", "describe_all", "spectrum", "match", "dense_map",
    "mirror_columns",
    "functional_map", "zoomout", "refine", "geodesics", "geodesic_errors", "evaluate", "area",
    "synthetic_bodies",
    "__version__",
]

#: The descriptors ``describe`` computes.
DESCRIPTORS = ("asmwd", "hks", "wks", "sgws", "ahks", "wft", "awft", "dep")
#: The dense-map pipelines of ``dense_map``.
REFINEMENTS = ("none", "fmap", "zoomout", "fmap-zoomout", "discrete", "best", "oriented",
               "both-ways", "bcicp")


def _vertices(V, name="V"):
    V = np.asarray(V)
    if V.ndim != 2 or V.shape[1] != 3:
        raise ValueError(f"{name} must be an n × 3 array of vertex positions, got shape {V.shape}")
    return _matrix(V, name)


def _faces(F, name="F"):
    F = np.asarray(F)
    if F.ndim != 2 or F.shape[1] != 3:
        raise ValueError(f"{name} must be an m × 3 array of vertex indices, got shape {F.shape}")
    if F.dtype.kind not in "iu":
        raise ValueError(f"{name} must hold integers, got dtype {F.dtype}")
    if F.dtype.kind == "u" and F.size and F.max() > np.iinfo(np.int64).max:
        raise ValueError(f"{name}: index {F.max()} out of range")
    return F.astype(np.int64, copy=False)


def _matrix(D, name):
    D = np.asarray(D)
    if D.ndim != 2:
        raise ValueError(f"{name} must be a 2-D array, got shape {D.shape}")
    if D.dtype.kind not in "fiu":
        raise ValueError(f"{name} must hold real numbers, got dtype {D.dtype}")
    return D.astype(np.float64, copy=False)


def read_mesh(path):
    """Reads a mesh file (.off, .obj, .ply) as written: ``(V, F)``, float64 (n, 3) and int64
    (m, 3), polygons fanned into triangles, nothing repaired yet.

    Raises ``MeshError`` (with the file and line) for a file that cannot be read."""
    return _asmw.read_mesh(str(path))


def write_mesh(path, V, F):
    """Writes ``(V, F)`` to ``path`` (.off, .obj or .ply by its extension)."""
    _asmw.write_mesh(str(path), _vertices(V), _faces(F))


#: The keywords of WFT's, AWFT's and DEP's own recipes (None keeps the library default).
BASELINE_KEYWORDS = ("wft_taus", "wft_functions", "awft_taus", "awft_alphas", "awft_angles",
                     "awft_functions", "awft_scaling", "dep_deltas", "dep_c",
                     "dep_memory_budget")


def _floats(x):
    return None if x is None else [float(v) for v in np.atleast_1d(np.asarray(x, dtype=float))]


def _baselines(kw):
    unknown = sorted(set(kw) - set(BASELINE_KEYWORDS))
    if unknown:
        raise TypeError(f"unexpected keyword argument(s) {', '.join(unknown)}")
    out = {}
    for key, value in kw.items():
        if value is None:
            continue
        if key.endswith(("_taus", "_alphas", "_deltas")):
            value = _floats(value)
        elif key.endswith("_functions"):
            value = [str(v) for v in ([value] if isinstance(value, str) else value)]
        out[key] = value
    return out


def describe_all(V, F, descriptors=("asmwd",), *, k=200, alpha=10.0, angles=8, scales=5,
                 e_low=None, angle_range="half", area_weighted_delta=False, threads=0,
                 tol=1e-10, dimensions=48, smoothing_rings=2, columns="area-rms",
                 vertex_areas="voronoi", memory_limit=None, **baseline_recipes):
    """Several descriptors of one mesh, solving each distinct operator once: a dict from the
    lower-case descriptor name to its (n, D) float64 array. Keywords as in ``describe``."""
    names = [str(d).lower() for d in descriptors]
    return _asmw.describe_all(
        _vertices(V), _faces(F), names, k=k, alpha=alpha, angles=angles, scales=scales,
        e_low=e_low, angle_range=angle_range, area_weighted_delta=area_weighted_delta,
        threads=threads, tol=tol, dimensions=dimensions, smoothing_rings=smoothing_rings,
        columns=columns, vertex_areas=vertex_areas, memory_limit=memory_limit,
        **_baselines(baseline_recipes))


def describe(V, F, descriptor="asmwd", *, k=200, alpha=10.0, angles=8, scales=5, e_low=None,
             angle_range="half", area_weighted_delta=False, threads=0, tol=1e-10, dimensions=48,
             smoothing_rings=2, columns="area-rms", vertex_areas="voronoi", memory_limit=None,
             **baseline_recipes):
    """The (n, 48) descriptor of a mesh, one row per vertex of ``V`` (NaN rows for vertices
    repair removed).

    descriptor: one of ``DESCRIPTORS`` — ``asmwd`` (the anisotropic spectral manifold wavelet
        descriptor), ``hks``, ``wks``, ``sgws``, ``ahks``, ``wft``, ``awft``, ``dep``.
    k: eigenpairs per operator (200).
    alpha: anisotropy α, or a list of them (ASMWD stacks one block set per α; AHKS uses the
        first). AWFT's own α = 100, 300 are fixed by its recipe.
    angles: the number L of angles θ (8), over ``angle_range`` ``"half"`` ([0, π), all
        distinct) or ``"full"`` (the paper's [0, 2π)).
    scales: wavelet scales J (5); e_low: their λ_max / λ_min (None: 100 for ASMWD, 20 SGWS).
    area_weighted_delta: the paper's a_i delta normalisation instead of the intrinsic one.
    threads: threads for the distinct operators, as the CLI's ``--threads`` (0: all cores).
    tol: eigensolver tolerance; dimensions: columns of HKS, WKS, SGWS and AHKS (48).
    smoothing_rings: curvature smoothing (rings) for the frames and the shape index (2).
    columns: column scaling, ``"area-rms"`` (unit area-weighted RMS), ``"l2"`` or ``"none"``.
    vertex_areas: the lumped mass, ``"voronoi"`` (mixed Voronoi, libigl's) or ``"barycentric"``.
    memory_limit: bytes the call may allocate (None: no limit). Fewer operators are solved at
        once when the threads would not fit; a mesh whose single eigensolve does not fit raises
        ``DescriptorError`` (naming the memory it needs) before any eigensolve.
    The baselines' own recipes (``BASELINE_KEYWORDS``; None keeps the default shown):
    wft_taus: WFT window scales τ (6 log-spaced in [0.001, 0.1]); wft_functions: its input
        functions, labels ``"geovecM"`` (M ≥ 1), ``"const"``, ``"fiedler"``, ``"si"`` (shape
        index) (geovec1, 3, 4, 5, 6, const, fiedler, si).
    awft_taus (0.002, 0.05), awft_alphas (100, 300), awft_angles (4, over [0, π)),
        awft_functions (geovec3, si, fiedler), awft_scaling (``"none"``; ``"ratio"`` divides
        the ALBO eigenvalues by 1 + α as the authors' code does).
    dep_deltas: DEP thresholds, ascending (48 in [0.04, 1]); dep_c: the contraction in (0, 1)
        (0.1); dep_memory_budget: bytes the n × n distances may take (2 GiB: 23,170 vertices;
        larger meshes raise ``DescriptorError``).
    Columns: WFT len(wft_functions) × len(wft_taus), AWFT len(awft_alphas) × awft_angles ×
    len(awft_functions) × len(awft_taus), DEP len(dep_deltas).

    Ctrl-C stops the computation (before its next eigensolve) and raises KeyboardInterrupt.

    >>> D = asmw.describe(V, F, "asmwd", k=100)            # doctest: +SKIP
    >>> D.shape                                             # doctest: +SKIP
    (4999, 48)
    """
    return describe_all(V, F, [descriptor], k=k, alpha=alpha, angles=angles, scales=scales,
                        e_low=e_low, angle_range=angle_range,
                        area_weighted_delta=area_weighted_delta, threads=threads, tol=tol,
                        dimensions=dimensions, smoothing_rings=smoothing_rings, columns=columns,
                        vertex_areas=vertex_areas, memory_limit=memory_limit,
                        **baseline_recipes)[str(descriptor).lower()]


def spectrum(V, F, k=200, alpha=0.0, theta=0.0, *, tol=1e-10):
    """The k smallest generalized eigenpairs of the ALBO (α, θ) with the lumped (mixed Voronoi)
    mass: ``(values (k,), vectors (n, k), mass (n,))``, ``vectors.T @ diag(mass) @ vectors = I``.
    ``alpha = 0`` is the cotangent Laplace–Beltrami operator."""
    return _asmw.spectrum(_vertices(V), _faces(F), k=k, alpha=alpha, theta=theta, tol=tol)


def match(desc_src, desc_tgt):
    """For each row of ``desc_src``, the index (int64) of the nearest row of ``desc_tgt``."""
    return _asmw.match(_matrix(desc_src, "desc_src"), _matrix(desc_tgt, "desc_tgt"))


def dense_map(V_src, F_src, desc_src, V_tgt, F_tgt, desc_tgt, refine="fmap-zoomout", *,
              k_fit=30, k_init=20, k_final=100, step=5, orientation_weight=None, samples=2000,
              mirror=None, second_fit=20, trust=None, nearest_opinion=True, discrete_opinion=True,
              joint_choice=True, doubt=None, coarse=5000, coarse_above=10000,
              bcicp_iterations=None, bcicp_polish_below=None, candidates=False):
    """A vertex-to-vertex map source → target (int64, one entry per source vertex, -1 where
    repair removed the vertex), as ``asmw match`` makes it from the two descriptors. With
    ``candidates=True``, ``(map, candidates)``: the maps ``both-ways``, ``best`` and ``bcicp``
    chose from,
    as ``(name, map score, map)`` with the kept one first (empty for the other pipelines).

    refine: one of ``REFINEMENTS`` — ``none`` (nearest neighbours), ``fmap`` (a functional
        map fitted on k_fit eigenfunctions), ``zoomout`` (ZoomOut from the nearest-neighbour
        map, k_init → k_final by step), ``fmap-zoomout`` (the default), ``discrete``, ``best``,
        ``oriented`` (``fmap-zoomout`` with its flipped regions repaired; needs ``mirror``),
        ``both-ways`` (``oriented`` in each direction, the lower map score kept; needs
        ``mirror``), ``bcicp`` (``both-ways``' map where its map score says it is solved,
        otherwise BCICP: the pair's maps in both directions refined together, from the fitted
        map's and from the nearest neighbours' maps, the lower score kept; for shapes that are
        not isometric; needs ``mirror``; at most 20 000 vertices).
    orientation_weight: the fit's orientation term (None: the library default).
    samples: farthest-point samples for the intermediate iterations (0: every vertex).
    mirror: how a reflection permutes the descriptor columns, ``mirror_columns(...)`` with the
        keywords the descriptors were made with (needed by ``oriented`` and ``both-ways``).
    second_fit: ``both-ways`` only: the size of the second opinion's fit (k × k), the other
        direction fitted once more when the map scores as possibly wrong on a near-isometric
        pair (0: off).
    trust: ``both-ways`` only: a forward map whose map score is below this (and not in doubt)
        is kept without running the reverse direction (0: both directions on every pair;
        None: the library default).
    nearest_opinion: ``both-ways`` only: for a map in doubt, two more candidates, ZoomOut from
        the descriptors' nearest-neighbour map in each direction, the reverse one reversed
        (False: off).
    discrete_opinion: ``both-ways`` only: for a map still in doubt after those, one more
        candidate, the discrete optimisation (False: off).
    joint_choice: ``both-ways`` only: for a map in doubt, the pair's two maps chosen together,
        each candidate by its own map score times that of the map it implies the other way
        (False: off).
    doubt: ``both-ways`` only: a map scoring above this is in doubt and asks the opinions and
        the joint choice (None: the library default, 0.27).
    coarse, coarse_above: a shape with more than ``coarse_above`` vertices is matched on a
        decimated copy of ``coarse`` vertices and the functional map read off once at full
        resolution (``coarse=0``: every shape at full resolution).
    bcicp_iterations: ``bcicp`` only: BCICP's iterations (None: the library default, 20).
    bcicp_polish_below: ``bcicp`` only: a map in doubt whose ``both-ways`` map scores below this
        is also refined from ``both-ways``' own two maps (None: the library default, 1.1;
        0: never)."""
    kw = dict(refine=refine, k_fit=k_fit, k_init=k_init, k_final=k_final, step=step,
              samples=samples, second_fit=second_fit, nearest_opinion=bool(nearest_opinion),
              discrete_opinion=bool(discrete_opinion), joint_choice=bool(joint_choice),
              coarse=coarse, coarse_above=coarse_above)
    if mirror is not None:
        kw["mirror"] = [int(c) for c in mirror]
    if orientation_weight is not None:
        kw["orientation_weight"] = orientation_weight
    if trust is not None:
        kw["trust"] = trust
    if doubt is not None:
        kw["doubt"] = float(doubt)
    if bcicp_iterations is not None:
        kw["bcicp_iterations"] = int(bcicp_iterations)
    if bcicp_polish_below is not None:
        kw["bcicp_polish_below"] = float(bcicp_polish_below)
    out = _asmw.dense_map(_vertices(V_src, "V_src"), _faces(F_src, "F_src"),
                          _matrix(desc_src, "desc_src"), _vertices(V_tgt, "V_tgt"),
                          _faces(F_tgt, "F_tgt"), _matrix(desc_tgt, "desc_tgt"), **kw)
    if candidates:
        return out["map"], list(out["candidates"])
    return out["map"]


def mirror_columns(descriptor="asmwd", *, alpha=10.0, angles=8, scales=5, angle_range="half",
                   dimensions=48, **baseline_recipes):
    """How a reflection of the shape permutes the columns of ``descriptor`` (int64): column c
    of the mirror image's descriptor is column ``result[c]`` of the shape's (the angle blocks
    l and L − l swap; the identity for the isotropic descriptors). Keywords as in ``describe``.

    >>> D = asmw.describe(V, F)                                        # doctest: +SKIP
    >>> m = asmw.dense_map(V, F, D, V2, F2, D2, "oriented", mirror=asmw.mirror_columns())  # doctest: +SKIP
    """
    return _asmw.mirror_columns(str(descriptor).lower(), alpha=alpha, angles=angles,
                                scales=scales, angle_range=angle_range, dimensions=dimensions,
                                **_baselines(baseline_recipes))


def functional_map(V_src, F_src, desc_src, V_tgt, F_tgt, desc_tgt, *, k_fit=30, **kw):
    """``dense_map(..., refine="fmap")``: the map of a functional map fitted on the descriptors."""
    return dense_map(V_src, F_src, desc_src, V_tgt, F_tgt, desc_tgt, "fmap", k_fit=k_fit, **kw)


def zoomout(V_src, F_src, desc_src, V_tgt, F_tgt, desc_tgt, *, k_init=20, k_final=100, step=5,
            **kw):
    """``dense_map(..., refine="zoomout")``: ZoomOut from the nearest-neighbour map."""
    return dense_map(V_src, F_src, desc_src, V_tgt, F_tgt, desc_tgt, "zoomout", k_init=k_init,
                     k_final=k_final, step=step, **kw)


def refine(V_src, F_src, desc_src, V_tgt, F_tgt, desc_tgt, method="best", **kw):
    """``dense_map`` with ``method`` (default ``best``: the candidate maps scored, the best kept)."""
    return dense_map(V_src, F_src, desc_src, V_tgt, F_tgt, desc_tgt, method, **kw)


def geodesics(V, F, sources, *, time_factor=1.0):
    """Heat-method geodesic distances (Crane et al. 2013) from each vertex in ``sources`` to
    every vertex: a (len(sources), n) float64 array (NaN at vertices repair removed)."""
    src = np.atleast_1d(np.asarray(sources))
    if src.ndim != 1 or src.dtype.kind not in "iu":
        raise ValueError("sources must be a sequence of vertex indices")
    return _asmw.geodesics(_vertices(V), _faces(F), [int(s) for s in src],
                           time_factor=time_factor)


def area(V, F):
    """The surface area (geodesic errors are normalised by its square root)."""
    return _asmw.area(_vertices(V), _faces(F))


def geodesic_errors(V_tgt, F_tgt, predicted, truth):
    """The geodesic distance on the target between each predicted and true target vertex,
    divided by √area (the paper's error)."""
    predicted = np.asarray(predicted, dtype=np.int64).ravel()
    truth = np.asarray(truth, dtype=np.int64).ravel()
    if predicted.shape != truth.shape:
        raise ValueError(f"predicted has {predicted.size} entries, truth {truth.size}")
    if (predicted < 0).any():
        raise ValueError("predicted has unmatched (-1) entries")
    uniq, inverse = np.unique(truth, return_inverse=True)
    fields = geodesics(V_tgt, F_tgt, uniq)
    return fields[inverse, predicted] / np.sqrt(area(V_tgt, F_tgt))


def evaluate(errors, symmetric=None, ranks=None):
    """The correspondence metrics of matches with known geodesic errors (normalised): a dict
    with ``mean_geodesic_error`` (asymmetric: against the direct truth), ``sym_tolerant_error``
    (against the nearer of truth and mirror), ``flip_rate``, ``cmc`` [(r, fraction)] when
    ``ranks`` are given, and ``cqc`` [(ε, fraction)]."""
    e = [float(x) for x in np.asarray(errors, dtype=np.float64).ravel()]
    s = None if symmetric is None else [float(x) for x in np.asarray(symmetric, dtype=np.float64).ravel()]
    r = None if ranks is None else [int(x) for x in np.asarray(ranks).ravel()]
    return _asmw.evaluate(e, s, r)


def synthetic_bodies(subjects=1, poses=2, levels=2, seed=2019):
    """Bodies of the embedded CAESAR-style collection (no download): a list of ``(V, F)``,
    subject-major, all of one connectivity, so the ground-truth map between any two is the
    identity. ``levels`` 2 gives 1634 vertices, 3 gives 6530."""
    return _asmw.synthetic_bodies(subjects=subjects, poses=poses, levels=levels, seed=seed)

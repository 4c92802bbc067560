"""The Python package: values against the CLI, dtypes and layouts, every error path, the GIL
released, Ctrl-C, pyFM and trimesh interoperability, and the Dask batch."""

import _thread
import os
import pathlib
import shutil
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import asmw

ROOT = pathlib.Path(__file__).resolve().parents[2]
TORUS = ROOT / "fixtures" / "bumpy_torus.off"


def cli():
    """The `asmw` binary (ASMW_BIN, or the workspace's target folder); None if not built."""
    env = os.environ.get("ASMW_BIN")
    if env:
        return env
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "asmw"
        if p.exists():
            return str(p)
    return shutil.which("asmw")


@pytest.fixture(scope="module")
def torus():
    return asmw.read_mesh(TORUS)


@pytest.fixture(scope="module")
def bodies():
    return asmw.synthetic_bodies(subjects=1, poses=3, levels=2)


def test_read_write_round_trip(tmp_path, torus):
    V, F = torus
    assert V.dtype == np.float64 and F.dtype == np.int64 and V.shape[1] == F.shape[1] == 3
    asmw.write_mesh(tmp_path / "t.ply", V, F)
    V2, F2 = asmw.read_mesh(tmp_path / "t.ply")
    np.testing.assert_allclose(V2, V, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(F2, F)


@pytest.mark.parametrize("descriptor", ["asmwd", "hks", "wft"])
def test_values_equal_the_cli(tmp_path, torus, descriptor):
    exe = cli()
    if exe is None:
        pytest.skip("the asmw binary is not built (cargo build -p asmw-cli, or set ASMW_BIN)")
    out = tmp_path / "d.npy"
    subprocess.run([exe, "describe", str(TORUS), "--descriptor", descriptor, "--k", "60",
                    "--out", str(out), "-q"], check=True)
    want = np.load(out)
    got = asmw.describe(*torus, descriptor, k=60)
    assert got.shape == want.shape == (torus[0].shape[0], 48)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.abs(want).max())


def test_dtypes_and_layouts_give_the_same_values(torus):
    V, F = torus
    ref = asmw.describe(V, F, "hks", k=40)
    variants = [
        (V, F.astype(np.int32)),
        (np.asfortranarray(V), np.asfortranarray(F)),
        (np.repeat(V, 2, axis=0)[::2], F.astype(np.uint32)),  # row stride 2
    ]
    strided = np.empty((V.shape[0], 6))
    strided[:, ::2] = V
    variants.append((strided[:, ::2], F.astype(np.int64)))
    for v, f in variants:
        np.testing.assert_allclose(asmw.describe(v, f, "hks", k=40), ref, rtol=0, atol=1e-12)
    # float32 positions are accepted (converted): close to the float64 result.
    d32 = asmw.describe(V.astype(np.float32), F, "hks", k=40)
    assert np.abs(d32 - ref).max() < 1e-3 * np.abs(ref).max()


def test_keywords_reach_the_configuration(torus):
    V, F = torus
    plain = asmw.describe(V, F, "hks", k=40)
    raw = asmw.describe(V, F, "hks", k=40, columns="none")
    # Columns scaled to unit area-weighted RMS: the raw columns divided by their RMS.
    _, _, mass = asmw.spectrum(V, F, k=2)
    rms = np.sqrt((mass[:, None] * raw ** 2).sum(0) / mass.sum())
    np.testing.assert_allclose(plain, raw / rms, rtol=1e-10)
    bary = asmw.describe(V, F, "hks", k=40, vertex_areas="barycentric")
    assert np.abs(bary - plain).max() > 1e-6
    rough = asmw.describe(V, F, "asmwd", k=40, smoothing_rings=0)
    assert np.abs(rough - asmw.describe(V, F, "asmwd", k=40)).max() > 1e-6


def test_describe_all_shares_and_returns_every_descriptor(torus):
    out = asmw.describe_all(*torus, ["asmwd", "ahks", "hks"], k=40)
    assert sorted(out) == ["ahks", "asmwd", "hks"]
    np.testing.assert_allclose(out["hks"], asmw.describe(*torus, "hks", k=40), rtol=0,
                               atol=1e-10)


def test_spectrum_is_m_orthonormal_and_starts_at_zero(torus):
    values, vectors, mass = asmw.spectrum(*torus, k=20)
    assert values.shape == (20,) and vectors.shape == (torus[0].shape[0], 20)
    assert abs(values[0]) < 1e-8 and np.all(np.diff(values) >= -1e-12)
    np.testing.assert_allclose((vectors.T * mass) @ vectors, np.eye(20), atol=1e-10)
    assert abs(mass.sum() - asmw.area(*torus)) < 1e-9 * mass.sum()


def test_removed_vertices_get_nan_rows():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [5, 5, 5.0]])
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    D = asmw.describe(V, F, "hks", k=3)
    assert D.shape == (5, 48) and np.isnan(D[4]).all() and np.isfinite(D[:4]).all()


@pytest.mark.parametrize(
    "call, exc, text",
    [
        (lambda V, F: asmw.describe(V[:, :2], F), ValueError, "n × 3"),
        (lambda V, F: asmw.describe(V, F[:, :2]), ValueError, "m × 3"),
        (lambda V, F: asmw.describe(np.where(np.arange(V.size).reshape(V.shape) == 7, np.nan, V), F),
         ValueError, "vertex 2 has a non-finite"),
        (lambda V, F: asmw.describe(V, F + V.shape[0]), ValueError, "outside 0.."),
        (lambda V, F: asmw.describe(V, -F), ValueError, "outside 0.."),
        (lambda V, F: asmw.describe(V, F.astype(float)), ValueError, "integers"),
        (lambda V, F: asmw.describe(V.astype(str), F), ValueError, "real numbers"),
        (lambda V, F: asmw.describe(V, F, "sift"), ValueError, "unknown descriptor"),
        (lambda V, F: asmw.describe(V, F, angle_range="quarter"), ValueError, "angle_range"),
        (lambda V, F: asmw.describe(V, F, k=10**6), asmw.DescriptorError, "k = 1000000"),
        (lambda V, F: asmw.describe(V, F, alpha="ten"), ValueError, "alpha"),
        (lambda V, F: asmw.describe(V, F, columns="max"), ValueError, "columns"),
        (lambda V, F: asmw.describe(V, F, vertex_areas="cot"), ValueError, "vertex_areas"),
        (lambda V, F: asmw.read_mesh("/no/such/mesh.off"), asmw.MeshError, "/no/such/mesh.off"),
        (lambda V, F: asmw.read_mesh(ROOT / "fixtures" / "broken_syntax.off"), asmw.MeshError,
         "broken_syntax.off"),
        (lambda V, F: asmw.match(np.zeros((3, 2)), np.zeros((3, 4))), ValueError, "columns"),
        (lambda V, F: asmw.match(np.full((3, 2), np.nan), np.zeros((3, 2))), ValueError, "finite"),
        (lambda V, F: asmw.geodesics(V, F, [V.shape[0]]), ValueError, "outside"),
        (lambda V, F: asmw.dense_map(V, F, np.zeros((V.shape[0], 4)), V, F,
                                     np.zeros((V.shape[0], 4)), "magic"), ValueError,
         "unknown refinement"),
        (lambda V, F: asmw.dense_map(V, F, np.zeros((3, 4)), V, F, np.zeros((V.shape[0], 4))),
         ValueError, "one row per vertex"),
        (lambda V, F: asmw.evaluate([0.1, float("nan")]), ValueError, "finite"),
    ],
)
def test_bad_input_raises_never_crashes(torus, call, exc, text):
    V, F = torus
    with pytest.raises(exc, match=None) as e:
        call(V, F)
    assert text in str(e.value), str(e.value)
    assert issubclass(asmw.DescriptorError, asmw.AsmwError)


def test_the_gil_is_released_during_a_call(torus):
    # A Python thread counts while the main thread is inside describe: it can only count if the
    # call has let go of the interpreter. The count is compared with the count during a sleep
    # of the same length, which releases it. A call that held it (checked with a long builtin
    # `sum`) lets the counter run only at its edges: about 3 % of the sleep's count. No timing
    # ratio between serial and threaded runs: that check once failed under another job's load.
    V, F = torus
    asmw.describe(V, F, "asmwd", k=100, threads=1)  # warm
    ticks = 0
    started, stop = threading.Event(), threading.Event()

    def count():
        nonlocal ticks
        started.set()
        while not stop.is_set():
            ticks += 1

    counter = threading.Thread(target=count)
    counter.start()
    started.wait()
    try:
        before = ticks
        t = time.perf_counter()
        asmw.describe(V, F, "asmwd", k=100, threads=1)
        seconds = time.perf_counter() - t
        during = ticks - before
        before = ticks
        time.sleep(seconds)
        sleeping = ticks - before
    finally:
        stop.set()
        counter.join()
    print(f"a Python thread counted {during} times during a {seconds:.2f} s describe, "
          f"{sleeping} during a sleep as long")
    assert during > 0.25 * sleeping, (during, sleeping)

    # And two calls from two threads both finish, with the right values.
    out = [None, None]

    def job(i):
        out[i] = asmw.describe(V, F, "asmwd", k=100, threads=1)

    threads = [threading.Thread(target=job, args=(i,)) for i in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    reference = asmw.describe(V, F, "asmwd", k=100, threads=1)
    for o in out:
        np.testing.assert_array_equal(np.asarray(o), np.asarray(reference))


def test_ctrl_c_interrupts_a_long_call(bodies):
    V, F = asmw.synthetic_bodies(subjects=1, poses=1, levels=3)[0]
    # Ctrl-C every 0.5 s until the call gives up. Under load, after the threaded test above,
    # a first interrupt was once seen to go unnoticed (cause not found); a second one is then
    # what a user presses. The bound below is what the test claims.
    done = threading.Event()
    received = threading.Event()

    def press():
        while not done.wait(0.5) and not received.is_set():
            _thread.interrupt_main()

    # Ctrl-C reaches a Python that handles SIGINT, as an interactive one does. A process started
    # in the background by a shell without job control inherits SIGINT ignored, and Python then
    # leaves it ignored, so interrupt_main does nothing (this test once failed so, under a CI
    # run started with `&`): a handler is put in place for the test's duration. It raises
    # KeyboardInterrupt for the first press only: a press already on its way when the first
    # one landed would otherwise arrive inside pytest.raises' own exit (a CI run once failed
    # so, the KeyboardInterrupt escaping the test at _pytest/raises.py).
    def first_press_only(signum, frame):
        if not received.is_set():
            received.set()
            raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, first_press_only)
    presser = threading.Thread(target=press, daemon=True)
    t = time.perf_counter()
    presser.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            asmw.describe(V, F, "dep", k=200)  # 20-40 s when not interrupted
    finally:
        done.set()
        presser.join()
        time.sleep(0.05)  # a press still pending is handled (and ignored) here
        signal.signal(signal.SIGINT, previous)
    elapsed = time.perf_counter() - t
    assert elapsed < 5.0, elapsed
    # The computation itself was stopped, not left running: its worker thread is gone.
    tasks = pathlib.Path("/proc/self/task")
    if tasks.is_dir():
        def workers():
            return sum((p / "comm").read_text().strip() == "asmw-worker" for p in tasks.iterdir()
                       if (p / "comm").exists())
        deadline = time.perf_counter() + 2.0
        while workers() and time.perf_counter() < deadline:
            time.sleep(0.02)
        assert workers() == 0, "the interrupted computation is still running"


# Each baseline's recipe keywords pick a subset of its default columns: every column depends
# only on its own (function, window, operator) or threshold, and is scaled on its own.
def test_wft_recipe_keywords(torus):
    V, F = torus
    full = asmw.describe(V, F, "wft", k=60)
    taus = list(np.exp(np.linspace(np.log(0.001), np.log(0.1), 6)))
    sub = asmw.describe(V, F, "wft", k=60, wft_taus=[taus[1], taus[4]],
                        wft_functions=["const", "si"])
    assert sub.shape == (V.shape[0], 4)
    # Default functions geovec1, 3, 4, 5, 6, const (5), fiedler, si (7); functions outer.
    np.testing.assert_allclose(sub, full[:, [31, 34, 43, 46]], rtol=1e-9, atol=1e-12)


def test_awft_recipe_keywords(torus):
    V, F = torus
    full = asmw.describe(V, F, "awft", k=60)
    sub = asmw.describe(V, F, "awft", k=60, awft_alphas=[100.0], awft_angles=2)
    # Angles 0 and π/2 are the default's first and third of four; 3 functions × 2 windows each.
    assert sub.shape == (V.shape[0], 12)
    np.testing.assert_allclose(sub, full[:, list(range(0, 6)) + list(range(12, 18))],
                               rtol=1e-7, atol=1e-9)
    ratio = asmw.describe(V, F, "awft", k=60, awft_alphas=[100.0], awft_angles=2,
                          awft_scaling="ratio")
    assert not np.allclose(ratio, sub)


def test_dep_recipe_keywords(torus):
    V, F = torus
    deltas = [0.04 + (1.0 - 0.04) * q / 47.0 for q in range(48)]
    full = asmw.describe(V, F, "dep", k=60)
    sub = asmw.describe(V, F, "dep", k=60, dep_deltas=[deltas[10], deltas[30]])
    assert sub.shape == (V.shape[0], 2)
    np.testing.assert_allclose(sub, full[:, [10, 30]], rtol=1e-9, atol=1e-12)
    assert not np.allclose(asmw.describe(V, F, "dep", k=60, dep_deltas=[deltas[10]], dep_c=0.5),
                           full[:, [10]])
    with pytest.raises(asmw.DescriptorError, match="memory budget"):
        asmw.describe(V, F, "dep", k=60, dep_memory_budget=1000)


def test_bad_recipe_keywords(torus):
    V, F = torus
    with pytest.raises(ValueError, match="unknown input function"):
        asmw.describe(V, F, "wft", k=20, wft_functions=["geovec0"])
    with pytest.raises(ValueError, match="awft_scaling"):
        asmw.describe(V, F, "awft", k=20, awft_scaling="half")
    with pytest.raises(TypeError, match="wft_tau"):
        asmw.describe(V, F, "wft", k=20, wft_tau=[0.1])
    with pytest.raises(asmw.DescriptorError, match="ascending"):
        asmw.describe(V, F, "dep", k=20, dep_deltas=[0.5, 0.1])
    with pytest.raises(asmw.DescriptorError, match="window scales"):
        asmw.describe(V, F, "wft", k=20, wft_taus=[-1.0])


def test_a_shape_onto_itself(torus):
    V, F = torus
    D = asmw.describe(V, F, k=60)
    assert (asmw.match(D, D) == np.arange(V.shape[0])).mean() > 0.99
    m = asmw.dense_map(V, F, D, V, F, D, "fmap-zoomout", k_final=40, k_fit=20)
    assert m.dtype == np.int64 and m.shape == (V.shape[0],)
    assert (m == np.arange(V.shape[0])).mean() > 0.95


def test_bcicp_keeps_the_map_both_ways_solves(torus):
    V, F = torus
    D = asmw.describe(V, F, k=60)
    assert "bcicp" in asmw.REFINEMENTS
    m, cands = asmw.dense_map(V, F, D, V, F, D, "bcicp", k_final=40, k_fit=20,
                              mirror=asmw.mirror_columns(), candidates=True)
    assert [c[0] for c in cands] == ["both-ways"]
    assert (m == np.arange(V.shape[0])).mean() > 0.95
    # BCICP's iterations are an option; a negative count raises instead of wrapping round.
    m2 = asmw.dense_map(V, F, D, V, F, D, "bcicp", k_final=40, k_fit=20,
                        mirror=asmw.mirror_columns(), bcicp_iterations=2)
    np.testing.assert_array_equal(m2, m)
    with pytest.raises((OverflowError, ValueError)):
        asmw.dense_map(V, F, D, V, F, D, "bcicp", k_final=40, k_fit=20,
                       mirror=asmw.mirror_columns(), bcicp_iterations=-1)
    # The polish threshold is an option too (the torus' map is kept before it is asked); a
    # negative or NaN one raises.
    m3 = asmw.dense_map(V, F, D, V, F, D, "bcicp", k_final=40, k_fit=20,
                        mirror=asmw.mirror_columns(), bcicp_polish_below=0.0)
    np.testing.assert_array_equal(m3, m)
    for bad in (-1.0, float("nan")):
        with pytest.raises(ValueError, match="polish"):
            asmw.dense_map(V, F, D, V, F, D, "bcicp", k_final=40, k_fit=20,
                           mirror=asmw.mirror_columns(), bcicp_polish_below=bad)


def test_mirror_columns_and_the_oriented_pipeline(bodies):
    m = asmw.mirror_columns()
    assert m.dtype == np.int64 and m.shape == (48,)
    np.testing.assert_array_equal(m[6:12], np.arange(42, 48))  # blocks θ_1 and θ_7 swap
    np.testing.assert_array_equal(m[m], np.arange(48))
    np.testing.assert_array_equal(asmw.mirror_columns("hks"), np.arange(48))
    assert asmw.mirror_columns(alpha=[3.0, 30.0], angles=4).shape == (2 * 4 * 6,)
    # The mirror image's descriptor is the shape's with its columns permuted.
    V, F = bodies[2]
    D = asmw.describe(V, F, k=60)
    Vm = V * np.array([-1.0, 1.0, 1.0])
    Dm = asmw.describe(Vm, F[:, [0, 2, 1]], k=60)
    np.testing.assert_allclose(Dm, D[:, m], rtol=0, atol=1e-6 * np.abs(D).max())
    V0, F0 = bodies[0]
    D0 = asmw.describe(V0, F0, k=60)
    p2p = asmw.dense_map(V, F, D, V0, F0, D0, "oriented", k_final=60, k_fit=30, mirror=m)
    err = asmw.geodesic_errors(V0, F0, p2p[::10], np.arange(V.shape[0])[::10]).mean()
    assert err < 0.03, err
    assert "both-ways" in asmw.REFINEMENTS
    p2p = asmw.dense_map(V, F, D, V0, F0, D0, "both-ways", k_final=60, k_fit=30, mirror=m)
    err = asmw.geodesic_errors(V0, F0, p2p[::10], np.arange(V.shape[0])[::10]).mean()
    assert err < 0.03, err
    # The second opinion off: both-ways' two maps alone.
    off = asmw.dense_map(V, F, D, V0, F0, D0, "both-ways", k_final=60, k_fit=30, mirror=m,
                         second_fit=0)
    err = asmw.geodesic_errors(V0, F0, off[::10], np.arange(V.shape[0])[::10]).mean()
    assert err < 0.03, err
    # Trusted maps: the forward map kept alone when it scores below the threshold; both
    # directions on every pair when it is 0.
    fwd = asmw.dense_map(V, F, D, V0, F0, D0, "both-ways", k_final=60, k_fit=30, mirror=m,
                         trust=0.3)
    err = asmw.geodesic_errors(V0, F0, fwd[::10], np.arange(V.shape[0])[::10]).mean()
    assert err < 0.03, err
    never = asmw.dense_map(V, F, D, V0, F0, D0, "both-ways", k_final=60, k_fit=30, mirror=m,
                           trust=0.0)
    err = asmw.geodesic_errors(V0, F0, never[::10], np.arange(V.shape[0])[::10]).mean()
    assert err < 0.03, err
    # The third opinion off (it is asked only for maps in doubt, so here nothing changes).
    alone = asmw.dense_map(V, F, D, V0, F0, D0, "both-ways", k_final=60, k_fit=30, mirror=m,
                           nearest_opinion=False)
    err = asmw.geodesic_errors(V0, F0, alone[::10], np.arange(V.shape[0])[::10]).mean()
    assert err < 0.03, err
    # The fourth opinion off (the discrete optimisation, asked only for maps still in doubt).
    no4 = asmw.dense_map(V, F, D, V0, F0, D0, "both-ways", k_final=60, k_fit=30, mirror=m,
                         discrete_opinion=False)
    err = asmw.geodesic_errors(V0, F0, no4[::10], np.arange(V.shape[0])[::10]).mean()
    assert err < 0.03, err
    # The joint choice off (asked only for maps in doubt, as the opinions are).
    solo = asmw.dense_map(V, F, D, V0, F0, D0, "both-ways", k_final=60, k_fit=30, mirror=m,
                          joint_choice=False)
    err = asmw.geodesic_errors(V0, F0, solo[::10], np.arange(V.shape[0])[::10]).mean()
    assert err < 0.03, err
    # A higher doubt threshold (below the second fit's bound of 3), and a NaN one refused.
    sure = asmw.dense_map(V, F, D, V0, F0, D0, "both-ways", k_final=60, k_fit=30, mirror=m,
                          doubt=2.0)
    err = asmw.geodesic_errors(V0, F0, sure[::10], np.arange(V.shape[0])[::10]).mean()
    assert err < 0.03, err
    with pytest.raises(ValueError, match="doubt"):
        asmw.dense_map(V, F, D, V0, F0, D0, "both-ways", mirror=m, doubt=float("nan"))
    # The candidates both-ways chose from: the kept one first, each with its score and map.
    kept, cands = asmw.dense_map(V, F, D, V0, F0, D0, "both-ways", k_final=60, k_fit=30,
                                 mirror=m, trust=0.0, candidates=True)
    assert np.array_equal(kept, never)
    assert len(cands) >= 2 and {c[0] for c in cands} >= {"oriented", "reverse-oriented"}
    name, score, first = cands[0]
    assert np.array_equal(first, kept) and np.isfinite(score) and score > 0
    assert all(c[2].dtype == np.int64 and c[2].shape == kept.shape for c in cands)
    plain, none = asmw.dense_map(V, F, D, V0, F0, D0, "zoomout", k_final=60, candidates=True)
    assert none == [] and plain.shape == kept.shape
    with pytest.raises(ValueError, match="trust"):
        asmw.dense_map(V, F, D, V0, F0, D0, "both-ways", mirror=m, trust=-1.0)
    # Coarse to fine: decimated to 600 vertices, read off once at full resolution.
    assert V.shape[0] > 1000
    c2f = asmw.dense_map(V, F, D, V0, F0, D0, "both-ways", k_final=60, k_fit=30, mirror=m,
                         coarse=600, coarse_above=1000)
    assert c2f.shape == (V.shape[0],)
    err = asmw.geodesic_errors(V0, F0, c2f[::10], np.arange(V.shape[0])[::10]).mean()
    assert err < 0.03, err
    # A coarse size out of range is a bad argument, refused before any work (as every option).
    with pytest.raises(ValueError, match="coarse matching"):
        asmw.dense_map(V, F, D, V0, F0, D0, "both-ways", mirror=m, coarse=50, coarse_above=1000)
    with pytest.raises(asmw.MatchError, match="mirror permutations"):
        asmw.dense_map(V, F, D, V0, F0, D0, "both-ways", k_final=60, k_fit=30)
    with pytest.raises(asmw.MatchError, match="mirror permutation"):
        asmw.dense_map(V, F, D, V0, F0, D0, "oriented", k_final=60, k_fit=30)
    with pytest.raises(asmw.MatchError, match="not a permutation"):
        asmw.dense_map(V, F, D, V0, F0, D0, "oriented", k_final=60, k_fit=30,
                       mirror=np.zeros(48, dtype=int))
    with pytest.raises(ValueError, match="negative"):
        asmw.dense_map(V, F, D, V0, F0, D0, "oriented", mirror=-np.ones(48, dtype=int))


def test_geodesics_and_metrics(bodies):
    V, F = bodies[0]
    g = asmw.geodesics(V, F, [0, 10])
    assert g.shape == (2, V.shape[0]) and g[0, 0] < 1e-9 and g[1, 10] < 1e-9
    assert np.all(g[:, 1:] >= 0)
    err = asmw.geodesic_errors(V, F, [10, 0], [0, 0])
    np.testing.assert_allclose(err, [g[0, 10] / np.sqrt(asmw.area(V, F)), 0.0], atol=1e-12)
    e = asmw.evaluate([0.0, 0.2], symmetric=[0.1, 0.1], ranks=[1, 3])
    assert abs(e["mean_geodesic_error"] - 0.1) < 1e-12 and abs(e["flip_rate"] - 0.5) < 1e-12
    assert e["cmc"][0] == (1, 0.5)


def test_trimesh_meshes_go_in_as_arrays():
    trimesh = pytest.importorskip("trimesh")
    m = trimesh.creation.icosphere(subdivisions=3)
    D = asmw.describe(m.vertices, m.faces, "hks", k=30)
    assert D.shape == (len(m.vertices), 48) and np.isfinite(D).all()
    m2 = trimesh.load(TORUS, process=False)
    np.testing.assert_allclose(asmw.describe(m2.vertices, m2.faces, "hks", k=30),
                               asmw.describe(*asmw.read_mesh(TORUS), "hks", k=30), atol=1e-9)


def test_asmwd_in_pyfm_beats_pyfm_wks(bodies):
    pytest.importorskip("pyFM")
    from pyFM.functional import FunctionalMapping
    from pyFM.mesh import TriMesh

    (Va, Fa), (Vb, Fb) = bodies[1], bodies[2]
    # pyFM 1.3 (pip install pyfmaps): the descriptors are set after preprocess (its
    # add-descriptors step); it maps mesh2 -> mesh1: mesh1 is the target b, mesh2 the source a.
    def pyfm_map(descriptors):
        m1, m2 = TriMesh(Vb, Fb, area_normalize=True), TriMesh(Va, Fa, area_normalize=True)
        m1.process(k=100, intrinsic=False, verbose=False)
        m2.process(k=100, intrinsic=False, verbose=False)
        model = FunctionalMapping(m1, m2)
        model.preprocess(subsample_step=5, descr_type="WKS", n_descr=100, k_process=100)
        if descriptors is not None:
            d1, d2 = descriptors
            model.descr1 = d1 / np.sqrt(m1.l2_sqnorm(d1))[None, :]
            model.descr2 = d2 / np.sqrt(m2.l2_sqnorm(d2))[None, :]
        model.fit(K=(30, 30), w_descr=1e0, w_lap=1e-2, w_dcomm=1e-1, w_orient=0)
        fm = model.zoomout_refine(nit=10, step=5)
        return model.get_p2p(FM=fm, n_jobs=1)

    truth = np.arange(Va.shape[0])  # one connectivity: vertex i is vertex i
    da, db = asmw.describe(Va, Fa, k=100), asmw.describe(Vb, Fb, k=100)
    ours = asmw.geodesic_errors(Vb, Fb, pyfm_map((db, da)), truth).mean()
    wks = asmw.geodesic_errors(Vb, Fb, pyfm_map(None), truth).mean()
    print(f"pyFM fit + ZoomOut: from ASMWD {ours:.4f}, from pyFM's WKS {wks:.4f}")
    assert ours < wks


def test_dask_batch_on_a_local_cluster(tmp_path, bodies):
    distributed = pytest.importorskip("distributed")
    import asmw.dask

    folder = tmp_path / "meshes"
    folder.mkdir()
    for i, (V, F) in enumerate(bodies):
        asmw.write_mesh(folder / f"body{i}.off", V, F)
    (folder / "broken.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n")
    paths = sorted(str(p) for p in folder.iterdir())
    out = tmp_path / "out"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        status = asmw.dask.describe_files(client, paths, str(out), descriptor="hks", k=30,
                                          threads=1)
        assert [status[p] for p in paths if "body" in p] == ["done"] * 3
        assert status[str(folder / "broken.off")].startswith("MeshError")
        for i, (V, F) in enumerate(bodies):
            np.testing.assert_allclose(np.load(out / f"body{i}.npy"),
                                       asmw.describe(V, F, "hks", k=30), atol=1e-12)
        again = asmw.dask.describe_files(client, paths, str(out), descriptor="hks", k=30)
        assert [again[p] for p in paths if "body" in p] == ["skipped"] * 3


def test_the_readme_example_runs(tmp_path, monkeypatch):
    """The README's Python example, run as written on two synthetic bodies saved as a.off and
    b.off (one connectivity: the true map is the identity)."""
    pytest.importorskip("pyFM")
    import re
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Python"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    (Va, Fa), (Vb, Fb) = asmw.synthetic_bodies(subjects=1, poses=2, levels=2)
    monkeypatch.chdir(tmp_path)
    asmw.write_mesh("a.off", Va, Fa)
    asmw.write_mesh("b.off", Vb, Fb)
    scope = {}
    exec(compile(code, "README.md", "exec"), scope)
    n = Va.shape[0]
    for name in ("p2p", "ours"):
        m = np.asarray(scope[name])
        assert m.shape == (n,) and m.min() >= 0 and m.max() < Vb.shape[0], name
        err = asmw.geodesic_errors(Vb, Fb, m[::10], np.arange(n)[::10]).mean()
        print(name, err)
        assert err < 0.03, (name, err)


def test_memory_limit(torus):
    V, F = torus
    with pytest.raises(asmw.DescriptorError, match="for one eigensolve.*memory limit of 0.1 MiB"):
        asmw.describe(V, F, k=40, memory_limit=100_000)
    np.testing.assert_array_equal(asmw.describe(V, F, "hks", k=40, memory_limit=4 << 30),
                                  asmw.describe(V, F, "hks", k=40))

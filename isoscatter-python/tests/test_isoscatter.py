"""Tests of the Python bindings: small data (a few thousand points), each test well under a
second in a release build."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import isoscatter

CENTRE = np.array([0.5, 0.5, 0.5])


def sphere_data(n=5000, seed=7, scale=1.0):
    rng = np.random.default_rng(seed)
    pts = rng.random((n, 3)) * scale
    vals = np.linalg.norm(pts - CENTRE * scale, axis=1)
    return pts, vals


def radii(s, scale=1.0):
    return np.linalg.norm(s.points - CENTRE * scale, axis=1)


@pytest.fixture(scope="module")
def data():
    return sphere_data()


def test_sphere_within_1e3(data):
    pts, vals = data
    s = isoscatter.extract(pts, vals, 0.3)
    assert isinstance(s, isoscatter.Surface)
    assert len(s) > 200
    assert s.points.shape == (len(s), 3) and s.points.dtype == np.float64
    assert s.normals.shape == (len(s), 3)
    assert s.radius.shape == (len(s),) and (s.radius > 0).all()
    assert (s.values == 0.3).all()
    assert np.abs(radii(s) - 0.3).max() < 1e-3
    # Unit normals toward increasing value: outward.
    out = (s.points - CENTRE) / radii(s)[:, None]
    assert np.allclose(np.linalg.norm(s.normals, axis=1), 1.0, atol=1e-9)
    assert (np.einsum("ij,ij->i", out, s.normals) > 0.9).all()
    assert s.vertices is None and s.faces is None
    r = s.report
    assert r["data_points"] == 5000
    assert r["contour"]["projected"] == len(s)
    assert r["isovalues"] == [0.3]


def test_mesh(data):
    pts, vals = data
    s = isoscatter.extract(pts, vals, 0.3, mesh=True)
    assert s.vertices is s.points
    assert s.faces.dtype == np.uint32 and s.faces.ndim == 2 and s.faces.shape[1] == 3
    assert len(s.faces) > len(s)
    assert s.faces.max() < len(s.points)
    # A closed sphere: Euler characteristic 2 (V - E + F with E = 3F/2).
    assert len(s.points) - len(s.faces) // 2 == 2


def test_several_isovalues(data):
    pts, vals = data
    out = isoscatter.extract(pts, vals, [0.2, 0.3, 0.35])
    assert isinstance(out, list) and [s.iso for s in out] == [0.2, 0.3, 0.35]
    for s in out:
        assert len(s) > 50
        # The interpolant's error on 5000 random points (the smaller sphere is sampled by
        # fewer of them).
        err = radii(s) - s.iso
        assert np.abs(err).max() < 5e-3 and np.sqrt((err**2).mean()) < 1e-3
        assert s.report is out[0].report
    # A list of one gives a list.
    assert isinstance(isoscatter.extract(pts, vals, [0.3]), list)
    # numpy scalars are single isovalues.
    assert isinstance(isoscatter.extract(pts, vals, np.float64(0.3)), isoscatter.Surface)


def test_outside_range_is_empty_with_a_message(data):
    pts, vals = data
    s = isoscatter.extract(pts, vals, 5.0)
    assert len(s) == 0 and s.points.shape == (0, 3)
    assert any("outside the data's range" in m for m in s.report["messages"])


def test_same_output_whatever_the_threads_and_layout(data):
    pts, vals = data
    a = isoscatter.extract(pts, vals, 0.3)
    b = isoscatter.extract(pts, vals, 0.3, threads=1)
    assert np.array_equal(a.points, b.points)
    # Fortran order, float32-free conversion of a list of lists, a strided view: converted.
    c = isoscatter.extract(np.asfortranarray(pts), list(vals), 0.3)
    assert np.array_equal(a.points, c.points)
    wide = np.zeros((len(pts), 6))
    wide[:, ::2] = pts
    d = isoscatter.extract(wide[:, ::2], vals, 0.3)
    assert np.array_equal(a.points, d.points)
    ints = isoscatter.extract((pts * 1000).astype(np.int64), vals, 0.3)
    assert len(ints) > 0


def test_parameters_as_keywords(data):
    pts, vals = data
    s = isoscatter.extract(pts, vals, 0.3, newton_tol=1e-6, max_rbf_points=60, alpha=0.8)
    assert np.abs(radii(s) - 0.3).max() < 1e-3
    p = isoscatter.extract(pts, vals, 0.3, paper=True)
    assert p.report["tolerance"] == 0.01
    with pytest.raises(TypeError, match="unexpected keyword argument 'nope'"):
        isoscatter.extract(pts, vals, 0.3, nope=1)
    with pytest.raises(TypeError, match="alpha"):
        isoscatter.extract(pts, vals, 0.3, alpha="big")
    with pytest.raises(ValueError, match="alpha"):
        isoscatter.extract(pts, vals, 0.3, alpha=0.4)
    with pytest.raises(ValueError, match="max_rbf_points"):
        isoscatter.extract(pts, vals, 0.3, max_rbf_points=-3)
    with pytest.raises(ValueError, match="domain"):
        isoscatter.extract(pts, vals, 0.3, domain="everywhere")
    with pytest.raises(ValueError, match="allow_large"):
        isoscatter.extract(pts, vals, 0.3, max_rbf_points=5000)
    with pytest.raises(ValueError, match="threads"):
        isoscatter.extract(pts, vals, 0.3, threads=0)


def test_spacing_in_input_units():
    pts, vals = sphere_data(3000, seed=3, scale=10.0)
    s = isoscatter.extract(pts, vals, 3.0, spacing=0.5)
    extent = (pts.max(axis=0) - pts.min(axis=0)).max()
    assert s.report["spacing"] == pytest.approx(0.5 / extent)
    assert np.abs(radii(s, 10.0) - 3.0).max() < 1e-2
    with pytest.raises(ValueError, match="spacing"):
        isoscatter.extract(pts, vals, 3.0, spacing=-1.0)
    with pytest.raises(ValueError, match="spacing"):
        isoscatter.extract(pts, vals, 3.0, spacing=1e-6)
    # within the limit at its own step, not once the lattice is refined twice (16x samples)
    with pytest.raises(ValueError, match="refined 2 times"):
        isoscatter.extract(pts, vals, 3.0, spacing=5e-3)


def test_isolines_2d():
    rng = np.random.default_rng(2)
    pts = rng.random((3000, 2)) * 10.0
    vals = np.linalg.norm(pts - 5.0, axis=1)
    lines = isoscatter.extract_isolines(pts, vals, 3.0)
    assert isinstance(lines, isoscatter.Isolines)
    assert lines.points.shape == (len(lines), 2) and len(lines) > 50
    assert np.abs(np.linalg.norm(lines.points - 5.0, axis=1) - 3.0).max() < 1e-3
    assert lines.closed == [True]
    assert sorted(np.concatenate(lines.polylines).tolist()) == list(range(len(lines)))
    (xy,) = lines.lines()
    assert np.array_equal(xy[0], xy[-1])
    two = isoscatter.extract_isolines(pts, vals, [2.0, 3.0])
    assert [l.iso for l in two] == [2.0, 3.0]
    assert np.abs(np.linalg.norm(two[0].points - 5.0, axis=1) - 2.0).max() < 5e-3
    with pytest.raises(ValueError, match=r"points: expected an array of shape \(N, 2\)"):
        isoscatter.extract_isolines(np.zeros((10, 3)), np.zeros(10), 0.0)


def test_bad_input():
    pts, vals = sphere_data(500)
    bad = pts.copy()
    bad[17, 1] = np.nan
    with pytest.raises(ValueError, match="point 17: coordinate y is not finite"):
        isoscatter.extract(bad, vals, 0.3)
    v = vals.copy()
    v[3] = np.inf
    with pytest.raises(ValueError, match="point 3: value is not finite"):
        isoscatter.extract(pts, v, 0.3)
    with pytest.raises(ValueError, match="at least 4"):
        isoscatter.extract(pts[:3], vals[:3], 0.3)
    with pytest.raises(ValueError, match="at least 3"):
        isoscatter.extract_isolines(pts[:2, :2], vals[:2], 0.3)
    with pytest.raises(ValueError, match=r"points: expected an array of shape \(N, 3\)"):
        isoscatter.extract(pts[:, :2], vals, 0.3)
    with pytest.raises(ValueError, match=r"points: expected an array of shape \(N, 3\)"):
        isoscatter.extract(pts.ravel(), vals, 0.3)
    with pytest.raises(ValueError, match="values: expected 500 values"):
        isoscatter.extract(pts, vals[:-1], 0.3)
    with pytest.raises(ValueError, match=r"values: expected an array of shape \(N,\)"):
        isoscatter.extract(pts, vals[:, None], 0.3)
    with pytest.raises(ValueError, match="points: cannot be read"):
        isoscatter.extract([["a", "b", "c"]] * 5, vals[:5], 0.3)
    with pytest.raises(ValueError, match="iso"):
        isoscatter.extract(pts, vals, np.nan)
    with pytest.raises(ValueError, match="iso"):
        isoscatter.extract(pts, vals, [])
    with pytest.raises(TypeError, match="iso"):
        isoscatter.extract(pts, vals, "0.3")
    flat = pts.copy()
    flat[:, 2] = 0.0
    with pytest.raises(ValueError, match="3D extent"):
        isoscatter.extract(flat, vals, 0.3)


def test_cancel_by_returning_false(data):
    pts, vals = data
    seen = []

    def progress(p):
        seen.append(p)
        return False

    with pytest.raises(isoscatter.Cancelled, match="cancelled after 0 of [0-9]+ local fits"):
        isoscatter.extract(pts, vals, 0.3, progress=progress)
    # the first report is the local fits' start: the run stops before any fit
    assert len(seen) == 1 and seen[0]["stage"] == "local fits" and seen[0]["done"] == 0
    assert set(seen[0]) == {"stage", "done", "total"}
    with pytest.raises(isoscatter.Cancelled):
        isoscatter.extract_isolines(pts[:, :2], vals, 0.3, progress=progress)


def test_cancel_by_raising(data):
    pts, vals = data

    class Stop(Exception):
        pass

    def progress(p):
        raise Stop("enough")

    with pytest.raises(Stop, match="enough"):
        isoscatter.extract(pts, vals, 0.3, progress=progress)


def test_progress_that_continues(data):
    pts, vals = data
    seen = []
    s = isoscatter.extract(pts, vals, 0.3, progress=lambda p: seen.append(p) or True)
    assert len(s) > 0 and seen
    stages = [p["stage"] for p in seen]
    # the fits first, then the contouring, each to its end
    k = stages.index("contouring")
    assert k > 0 and set(stages[:k]) == {"local fits"} and set(stages[k:]) == {"contouring"}
    fits = seen[k - 1]
    assert fits["done"] == fits["total"] == s.report["local_rbfs"]
    assert seen[-1]["stencils_done"] == seen[-1]["stencils_total"]
    assert seen[-1]["done"] == seen[-1]["total"]


def test_cancel_during_the_contouring(data):
    pts, vals = data

    def progress(p):
        return p["stage"] != "contouring"

    with pytest.raises(isoscatter.Cancelled, match="stencils"):
        isoscatter.extract(pts, vals, 0.3, progress=progress)


@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(), reason="signals")
def test_ctrl_c_cancels(data):
    pts, vals = data

    def progress(p):
        os.kill(os.getpid(), signal.SIGINT)  # as Ctrl-C would
        time.sleep(0.3)  # the calling thread notices within 50 ms

    # Python's own handler, whatever the runner inherited: a process started as a background
    # job of a non-interactive shell ignores SIGINT, and Python keeps that.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            isoscatter.extract(pts, vals, 0.3, progress=progress)
    finally:
        signal.signal(signal.SIGINT, previous)


def test_gil_is_released(data):
    pts, vals = sphere_data(20000, seed=5)
    ticks = [0]
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks[0] += 1
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    try:
        start = ticks[0]
        isoscatter.extract(pts, vals, 0.3)
        during = ticks[0] - start
    finally:
        done.set()
        t.join()
    # A held GIL would leave the counter at (about) zero while the run computes.
    assert during > 5


def test_to_pyvista(data):
    pv = pytest.importorskip("pyvista")
    pts, vals = data
    s = isoscatter.extract(pts, vals, 0.3, mesh=True)
    m = s.to_pyvista()
    assert isinstance(m, pv.PolyData)
    assert m.n_points == len(s) and m.n_cells == len(s.faces)

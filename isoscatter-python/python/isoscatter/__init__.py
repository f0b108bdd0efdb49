"""isoscatter: isosurfaces (3D) and isolines (2D) extracted directly from scattered data.

The method of Co, Hamann, Joy et al. (2005): local Delaunay tetrahedrizations that provably
cover the domain, an interpolant of blended local Hardy multiquadrics (MPU), and a
point-based isosurface projected by Newton's method onto the interpolant's own surface
``F = iso``. numpy arrays in, numpy arrays out; the computation runs in Rust with the GIL
released.

Entry points:

- :func:`extract` -- (N, 3) points and (N,) values in, a :class:`Surface` per isovalue out
  (points with normals and splat radii, optionally a welded triangle mesh).
- :func:`extract_isolines` -- (N, 2) points, an :class:`Isolines` per isovalue out.

Example::

    import numpy as np, isoscatter
    rng = np.random.default_rng(7)
    pts = rng.random((5000, 3))
    vals = np.linalg.norm(pts - 0.5, axis=1)
    s = isoscatter.extract(pts, vals, 0.3)
    r = np.linalg.norm(s.points - 0.5, axis=1)   # all close to 0.3

See docs/PYTHON.md in the repository for the parameters and the behaviour.
"""

from __future__ import annotations

import json
import math
from numbers import Integral, Real
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

import numpy as np

from ._isoscatter import PARAM_NAMES, Cancelled, __version__, _extract, _extract_isolines

__all__ = [
    "extract",
    "extract_isolines",
    "Surface",
    "Isolines",
    "Cancelled",
    "PARAM_NAMES",
    "__version__",
]

#: The method's keyword arguments accepted by :func:`extract` and :func:`extract_isolines`.
PARAM_NAMES = tuple(PARAM_NAMES)


class Surface:
    """The isosurface ``F = iso`` of one isovalue.

    Attributes:
        iso: the isovalue.
        points: (K, 3) float64, positions on ``F = iso`` in the input's coordinates.
        normals: (K, 3) float64, unit normals toward increasing value.
        radius: (K,) float64, splat radius per point (the surface lattice's step).
        values: (K,) float64, the isovalue of each point (all equal to ``iso``).
        vertices: with ``mesh=True``, the mesh's vertices: the same array as ``points``;
            else ``None``.
        faces: with ``mesh=True``, (M, 3) uint32 indices into ``vertices``, counterclockwise
            seen from the side of increasing value; else ``None``.
        report: the run's report as a dict (timings, counts, drops by reason, messages); one
            report for all the isovalues of a call, shared by their surfaces.
    """

    def __init__(self, raw: Dict[str, Any], report: Dict[str, Any], mesh: bool):
        self.iso: float = raw["iso"]
        self.points: np.ndarray = raw["points"]
        self.normals: np.ndarray = raw["normals"]
        self.radius: np.ndarray = raw["radius"]
        self.values: np.ndarray = raw["values"]
        self.vertices: Optional[np.ndarray] = self.points if mesh else None
        self.faces: Optional[np.ndarray] = raw.get("faces")
        self.report: Dict[str, Any] = report

    def __len__(self) -> int:
        return len(self.points)

    def __repr__(self) -> str:
        faces = "" if self.faces is None else f", {len(self.faces)} faces"
        return f"Surface(iso={self.iso!r}, {len(self.points)} points{faces})"

    def to_pyvista(self):
        """The surface as a ``pyvista.PolyData``: the welded mesh if the surface has faces,
        else the point cloud (with vertex cells), with point data ``normals``, ``radius`` and
        ``values``. Needs pyvista (imported only here).

        Raises:
            ImportError: pyvista is not installed.
        """
        try:
            import pyvista as pv
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Surface.to_pyvista() needs pyvista: pip install pyvista") from e
        if self.faces is not None and len(self.faces):
            cells = np.hstack(
                [np.full((len(self.faces), 1), 3, dtype=np.int64), self.faces.astype(np.int64)]
            ).ravel()
            mesh = pv.PolyData(self.points, faces=cells)
        else:
            mesh = pv.PolyData(self.points)  # pyvista adds one vertex cell per point
        mesh.point_data["normals"] = self.normals
        mesh.point_data["radius"] = self.radius
        mesh.point_data["values"] = self.values
        return mesh


class Isolines:
    """The isolines ``F = iso`` of one isovalue, in the plane.

    Attributes:
        iso: the isovalue.
        points: (K, 2) float64, positions on ``F = iso`` in the input's coordinates.
        normals: (K, 2) float64, unit normals toward increasing value.
        values: (K,) float64, all equal to ``iso``.
        polylines: a list of uint32 index arrays into ``points``, each a polyline with the
            higher values on its left; every point is in exactly one.
        closed: a list of bools, one per polyline: whether its last point joins its first.
        report: the run's report as a dict (shared by the isovalues of a call).
    """

    def __init__(self, raw: Dict[str, Any], report: Dict[str, Any]):
        self.iso: float = raw["iso"]
        self.points: np.ndarray = raw["points"]
        self.normals: np.ndarray = raw["normals"]
        self.values: np.ndarray = raw["values"]
        self.polylines: List[np.ndarray] = list(raw["polylines"])
        self.closed: List[bool] = list(raw["closed"])
        self.report: Dict[str, Any] = report

    def __len__(self) -> int:
        return len(self.points)

    def __repr__(self) -> str:
        return (
            f"Isolines(iso={self.iso!r}, {len(self.points)} points, "
            f"{len(self.polylines)} polylines)"
        )

    def lines(self) -> List[np.ndarray]:
        """The polylines as (L, 2) coordinate arrays, closed ones with their first point
        repeated at the end (ready for ``matplotlib``'s ``plot``)."""
        out = []
        for idx, closed in zip(self.polylines, self.closed):
            if closed and len(idx):
                idx = np.append(idx, idx[0])
            out.append(self.points[idx])
        return out


def _array(name: str, a: Any, ndim: int, cols: Optional[int] = None) -> np.ndarray:
    """``a`` as a C-contiguous float64 array (copied only if needed), shape checked."""
    try:
        arr = np.ascontiguousarray(a, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: cannot be read as an array of float64 numbers: {e}") from e
    if arr.ndim != ndim or (cols is not None and arr.shape[1] != cols):
        want = f"(N, {cols})" if cols is not None else "(N,)"
        raise ValueError(f"{name}: expected an array of shape {want}, got shape {arr.shape}")
    return arr


def _isovalues(iso: Any):
    """The isovalues as a list of floats, and whether a single number was given."""
    if isinstance(iso, (Real, np.floating, np.integer)) and not isinstance(iso, bool):
        return [float(iso)], True
    if isinstance(iso, np.ndarray) and iso.ndim == 0:
        return [float(iso)], True
    if isinstance(iso, (str, bytes)):
        raise TypeError(f"iso: expected a number or a list of numbers, got {type(iso).__name__}")
    try:
        values = [float(v) for v in iso]
    except TypeError as e:
        raise TypeError(f"iso: expected a number or a list of numbers, got {type(iso).__name__}") from e
    if not values:
        raise ValueError("iso: at least one isovalue")
    return values, False


def _common(points, values, cols, spacing, threads, progress):
    pts = _array("points", points, 2, cols)
    vals = _array("values", values, 1)
    if len(vals) != len(pts):
        raise ValueError(
            f"values: expected {len(pts)} values (one per point), got {len(vals)}"
        )
    if spacing is not None:
        if isinstance(spacing, bool) or not isinstance(spacing, (Real, np.floating, np.integer)):
            raise TypeError(f"spacing: expected a number, got {type(spacing).__name__}")
        spacing = float(spacing)
        if not (math.isfinite(spacing) and spacing > 0):
            raise ValueError(f"spacing = {spacing}: a positive number (in the input's units)")
    if threads is not None:
        if isinstance(threads, bool) or not isinstance(threads, Integral):
            raise TypeError(f"threads: expected an integer, got {type(threads).__name__}")
        if threads < 1:
            raise ValueError(f"threads = {threads}: at least 1")
        threads = int(threads)
    if progress is not None and not callable(progress):
        raise TypeError("progress: expected a callable or None")
    return pts, vals, spacing, threads


def extract(
    points: Any,
    values: Any,
    iso: Union[float, Sequence[float]],
    *,
    spacing: Optional[float] = None,
    mesh: bool = False,
    threads: Optional[int] = None,
    progress: Optional[Callable[[Dict[str, int]], Optional[bool]]] = None,
    **params: Any,
) -> Union[Surface, List[Surface]]:
    """Extracts the isosurfaces ``F = iso`` of scattered 3D data.

    Args:
        points: (N, 3) array-like of coordinates (converted to C-contiguous float64 if it is
            not already).
        values: (N,) array-like, one scalar per point.
        iso: an isovalue, or a list of them.
        spacing: the step of the lattice the surface is meshed on, in the input's units
            (default: 2/3 of the binning cell); the mesh's vertices are about half a step apart.
        mesh: also return the welded triangle mesh (``Surface.vertices``, ``Surface.faces``).
        threads: worker threads (default: all cores; at most 4 per core unless
            ``allow_large=True``).
        progress: called now and then with a dict whose ``"stage"`` is ``"local fits"``
            (the interpolant's fits, about every percent of them) or ``"contouring"``, with
            ``"done"`` and ``"total"`` steps of that stage (the contouring's also
            ``"stencils_done"``, ``"stencils_total"`` and ``"points"`` emitted so far);
            return ``False`` to cancel (raises :class:`Cancelled`); an exception it raises
            cancels the run and is re-raised. Ctrl-C is noticed at these reports, so the
            octree, the node placement and the regularization (a small part of a run)
            finish before it takes effect.
        **params: the method's parameters, with the names and defaults of the Rust
            ``isoscatter::Params`` (see ``PARAM_NAMES`` and docs/PYTHON.md): ``alpha``,
            ``hardy_c`` (a fixed c) or ``hardy_nn`` (a factor of the local point spacing),
            ``max_rbf_points``, ``min_rbf_points``, ``newton_tol``, ``newton_max_iterations``,
            ``binning_level``, ``binning_min_level``, ``max_points_per_cell``, ``max_cells``,
            ``stencil_width``, ``domain`` ("data" or "covered"), ``trust``,
            ``max_refinement``, ``paper`` (start from the paper's parameters), ``duplicates``
            ("average", "first" or "error") and ``allow_large``.

    Returns:
        A :class:`Surface` for a single isovalue, else a list of them, in the order given.

    Raises:
        TypeError: an unknown keyword, or an argument of the wrong type.
        ValueError: bad data (NaN, too few points, no 3D extent, wrong shapes) or a parameter
            out of range.
        RuntimeError: a later stage failed (with its message).
        Cancelled: ``progress`` returned ``False``.
        KeyboardInterrupt: Ctrl-C during the run.
    """
    pts, vals, spacing, threads = _common(points, values, 3, spacing, threads, progress)
    isos, single = _isovalues(iso)
    raw, report_json = _extract(
        pts, vals, isos, spacing, bool(mesh), threads, progress, params
    )
    report = json.loads(report_json)
    surfaces = [Surface(r, report, bool(mesh)) for r in raw]
    return surfaces[0] if single else surfaces


def extract_isolines(
    points: Any,
    values: Any,
    iso: Union[float, Sequence[float]],
    *,
    spacing: Optional[float] = None,
    threads: Optional[int] = None,
    progress: Optional[Callable[[Dict[str, int]], Optional[bool]]] = None,
    **params: Any,
) -> Union[Isolines, List[Isolines]]:
    """Extracts the isolines ``F = iso`` of scattered 2D data: as :func:`extract`, with
    (N, 2) points, returning an :class:`Isolines` (or a list, one per isovalue). The
    method's parameters are the same keywords (``mesh`` does not apply)."""
    pts, vals, spacing, threads = _common(points, values, 2, spacing, threads, progress)
    isos, single = _isovalues(iso)
    raw, report_json = _extract_isolines(pts, vals, isos, spacing, threads, progress, params)
    report = json.loads(report_json)
    lines = [Isolines(r, report) for r in raw]
    return lines[0] if single else lines

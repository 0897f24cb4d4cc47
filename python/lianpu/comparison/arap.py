"""As-rigid-as-possible mesh warp (Igarashi, Moscovich & Hughes, SIGGRAPH 2005).

The mesh. Its vertices are the handles, then a regular grid of spacing ``h`` over a box (the
handles' bounding box by default; the image frame in the bitmap warp) with nodes along the
box's edges as well as inside; a grid node nearer than ``h`` to a handle is left out, so that
no sliver joins a node to a handle beside it and a point handle drags no node lagging close
behind it across a triangle (the box's corners stay). The Delaunay triangulation of these
points (:class:`scipy.spatial.Delaunay`) covers the box with triangles of about ``h``. The
handles are fixed at their targets; every other vertex is free.

The deformation, the paper's two steps in closed form, each one sparse linear least-squares
problem whose normal matrix depends on the rest mesh only (factorised once by
:func:`scipy.sparse.linalg.splu`, then every deformation is two pairs of triangular solves):

1. *Similarity step.* In each triangle, each vertex has fixed coordinates ``(x, y)`` in the
   frame of the opposite edge ``a -> b``: ``v = a + x (b - a) + y R90 (b - a)``. The free
   vertices minimise the sum over triangles and their three vertices of
   ``|v - a - x (b - a) - y R90 (b - a)|^2``, which any similarity leaves at zero.
2. *Scale adjustment.* Each rest triangle is fitted to its step-1 triangle by a similarity
   (the least-squares rotation and uniform scale; the paper's closed form) and the scale is
   divided out, leaving a rotated copy of the rest triangle. The free vertices then
   minimise the sum over every triangle's edges ``(a, b)`` of
   ``|(v_b - v_a) - (v'_b - v'_a)|^2``, with ``v'`` the fitted triangle's corners; one
   matrix serves both coordinates.

Any rigid motion of all the handles moves the whole mesh rigidly (both energies are zero
there and their minimisers are unique), and unmoved handles leave the mesh where it is.

The image warp needs the backward map: each deformed triangle is rasterised (the pixel
centres inside it, edges included) and a pixel takes the rest-mesh point of its barycentric
coordinates. Pixels outside every deformed triangle keep the identity.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu
from scipy.spatial import Delaunay
from scipy.spatial.distance import cdist

from lianpu._util.validate import is_number
from lianpu.comparison.mls import as_points
from lianpu.errors import InputError

__all__ = ["ArapMesh"]

#: Least distance from a grid node to a handle, in grid spacings.
_CLEARANCE = 1.0
#: Candidate pixels per chunk of the rasterisation.
_CHUNK_PIXELS = 1 << 20


class ArapMesh:
    """A triangulated rest mesh with handle vertices, deformed as rigidly as possible.

    Parameters
    ----------
    handles : array-like of shape (H, 2)
        Rest positions of the handles, distinct, at least two; pixel coordinates in the
        image warps (any unit otherwise).
    spacing : float
        Grid spacing ``h`` of the free vertices, same unit.
    box : tuple of float, optional
        ``(x0, y0, x1, y1)`` to cover with the mesh, containing every handle; the handles'
        bounding box by default.

    Attributes
    ----------
    vertices : ndarray of shape (V, 2)
        Rest positions; the first ``H`` are the handles, in the order given.
    triangles : ndarray of shape (T, 3), int
        Vertex indices, each triangle with positive signed area
        (``(b - a) x (c - a) > 0``).
    handle_count : int
        ``H``, the number of handles.
    spacing : float
        The grid spacing ``h``.

    Examples
    --------
    >>> mesh = ArapMesh([(0, 0), (40, 0), (0, 30), (40, 30)], spacing=10)
    >>> moved = mesh.deform([(5, 2), (45, 2), (5, 32), (45, 32)])
    >>> np.allclose(moved, mesh.vertices + (5, 2))
    True
    """

    def __init__(self, handles, spacing: float, box=None):
        rest = as_points(handles, "handles")
        if len(rest) < 2:
            raise InputError(f"handles: expected at least two points, got {len(rest)}")
        if len(np.unique(rest, axis=0)) != len(rest):
            raise InputError("handles: expected distinct points, got duplicates")
        if not is_number(spacing) or not spacing > 0 or not np.isfinite(spacing):
            raise InputError(f"spacing: expected a positive number, got {spacing!r}")
        lo, hi = rest.min(axis=0), rest.max(axis=0)
        if box is not None:
            corners = as_points(np.reshape(box, (2, 2)), "box") if np.size(box) == 4 else None
            if (corners is None or np.any(corners[1] <= corners[0])
                    or np.any(rest < corners[0]) or np.any(rest > corners[1])):
                raise InputError("box: expected (x0, y0, x1, y1) with x0 < x1, y0 < y1, "
                                 f"containing every handle, got {box!r}")
            lo, hi = corners
        if np.any(hi - lo <= 0):
            raise InputError("handles: expected points spanning an area (not on one line), "
                             f"got a box of {tuple(hi - lo)}")
        self.handle_count = len(rest)
        self.spacing = float(spacing)
        self.vertices = np.concatenate([rest, _grid(lo, hi, self.spacing, rest)])
        self.triangles = _triangulate(self.vertices)
        self._factorise()

    # -- set-up ------------------------------------------------------------------------------
    def _factorise(self) -> None:
        V, H = len(self.vertices), self.handle_count
        tri, r = self.triangles, self.vertices
        free = np.arange(H, V)
        # Step 1 on interleaved coordinates (x_0, y_0, x_1, ...): the handles' come first.
        A = _similarity_residuals(r, tri)
        A_free, A_handle = A[:, 2 * H:], A[:, :2 * H]
        self._step1 = splu((A_free.T @ A_free).tocsc())
        self._step1_rhs = -(A_free.T @ A_handle).tocsr()
        # Step 2: one edge-difference matrix for both coordinates.
        D, self._edges = _edge_differences(r, tri)
        D_free = D[:, free]
        self._step2 = splu((D_free.T @ D_free).tocsc())
        self._step2_free_t = D_free.T.tocsr()
        self._step2_handle = D[:, :H].tocsr()
        centred = r[tri] - r[tri].mean(axis=1, keepdims=True)
        self._rest_centred = centred[..., 0] + 1j * centred[..., 1]  # (T, 3)

    # -- deformation -------------------------------------------------------------------------
    def deform(self, moved) -> np.ndarray:
        """Vertex positions with the handles at ``moved``, as rigid as possible.

        Parameters
        ----------
        moved : array-like of shape (H, 2)
            Targets of the handles, in their order.

        Returns
        -------
        ndarray of shape (V, 2)
            Deformed vertices; the first ``H`` are ``moved`` exactly.
        """
        q = as_points(moved, "moved")
        H = self.handle_count
        if len(q) != H:
            raise InputError(f"moved: expected one target per handle ({H}), got {len(q)}")
        out = np.empty_like(self.vertices)
        out[:H] = q
        if len(out) == H:
            return out
        # Step 1: the similarity-invariant fit.
        out[H:] = self._step1.solve(self._step1_rhs @ q.ravel()).reshape(-1, 2)
        # Step 2a: the rotation of each triangle, from its least-squares similarity fit.
        inter = out[self.triangles]
        inter = inter - inter.mean(axis=1, keepdims=True)
        z = np.einsum("tk,tk->t", self._rest_centred.conj(), inter[..., 0] + 1j * inter[..., 1])
        norm = np.abs(z)
        rot = np.where(norm > 0, z / np.where(norm > 0, norm, 1.0), 1.0)
        # Step 2b: edges as close as possible to the rotated rest edges.
        rot3 = np.repeat(rot, 3)
        edges = self._edges[:, 0] + 1j * self._edges[:, 1]
        fitted = rot3 * edges
        target = np.stack([fitted.real, fitted.imag], axis=1) - self._step2_handle @ q
        out[H:] = self._step2.solve(np.asfortranarray(self._step2_free_t @ target))
        return out

    def signed_areas(self, vertices) -> np.ndarray:
        """Twice the signed area of every triangle at ``vertices`` ``(V, 2)``; negative: flipped."""
        v = np.asarray(vertices, dtype=np.float64)[self.triangles]
        e1, e2 = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
        return e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]

    # -- the image warp ----------------------------------------------------------------------
    def backward_map(self, shape, moved) -> tuple[np.ndarray, np.ndarray]:
        """The backward map of the warp with the handles at ``moved``, for ``cv2.remap``.

        Parameters
        ----------
        shape : tuple of int
            ``(rows, cols)`` of the output image; pixel centres at integer ``(x, y)``.
        moved : array-like of shape (H, 2)
            Handle targets, pixel coordinates.

        Returns
        -------
        map_x, map_y : ndarray of shape (rows, cols), float64
            The rest-mesh point of every output pixel inside a deformed triangle (its
            barycentric coordinates there), the pixel itself elsewhere.
        """
        rows, cols = (int(n) for n in shape)
        deformed = self.deform(moved)
        gx, gy = np.meshgrid(np.arange(cols, dtype=np.float64),
                             np.arange(rows, dtype=np.float64))
        _rasterise(deformed[self.triangles], self.vertices[self.triangles], gx, gy)
        return gx, gy


def _similarity_residuals(r, tri) -> sp.csc_matrix:
    """Step 1's residuals as a sparse ``(6 T, 2 V)`` matrix on interleaved coordinates.

    Per triangle and apex ``c`` (opposite edge ``a -> b``), two rows of
    ``v_c - v_a - x (v_b - v_a) - y R90 (v_b - v_a)``, ``R90 (dx, dy) = (-dy, dx)``, with
    ``(x, y)`` the apex's coordinates in the rest edge's frame.
    """
    T = len(tri)
    rows, cols, vals = [], [], []
    for k in range(3):
        a, b, c = tri[:, k], tri[:, (k + 1) % 3], tri[:, (k + 2) % 3]
        e, d = r[b] - r[a], r[c] - r[a]
        ee = np.einsum("ij,ij->i", e, e)
        x = np.einsum("ij,ij->i", d, e) / ee
        y = (e[:, 0] * d[:, 1] - e[:, 1] * d[:, 0]) / ee
        rx = 2 * (k * T + np.arange(T))
        ry = rx + 1
        for row, col, val in ((rx, 2 * c, 1.0), (rx, 2 * a, x - 1), (rx, 2 * b, -x),
                              (rx, 2 * a + 1, -y), (rx, 2 * b + 1, y),
                              (ry, 2 * c + 1, 1.0), (ry, 2 * a + 1, x - 1), (ry, 2 * b + 1, -x),
                              (ry, 2 * a, y), (ry, 2 * b, -y)):
            rows.append(row)
            cols.append(col)
            vals.append(np.broadcast_to(val, T))
    return sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(6 * T, 2 * len(r)))


def _edge_differences(r, tri) -> tuple[sp.csc_matrix, np.ndarray]:
    """Step 2's ``(3 T, V)`` matrix of edge vectors ``v_b - v_a`` and the rest edges."""
    a, b = tri.ravel(), tri[:, [1, 2, 0]].ravel()
    m = np.arange(len(a))
    D = sp.csc_matrix((np.concatenate([-np.ones(len(a)), np.ones(len(a))]),
                       (np.concatenate([m, m]), np.concatenate([a, b]))), shape=(len(a), len(r)))
    return D, r[b] - r[a]


def _grid(lo, hi, h, handles) -> np.ndarray:
    """Grid nodes over the box ``lo``..``hi``, edges included, away from the handles."""
    nx, ny = (max(1, int(np.ceil(n))) for n in (hi - lo) / h)
    xs, ys = np.linspace(lo[0], hi[0], nx + 1), np.linspace(lo[1], hi[1], ny + 1)
    nodes = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    gap = cdist(nodes, handles).min(axis=1)
    # The box's corners stay (unless a handle is one), so that the mesh covers the box.
    corner = np.isin(nodes[:, 0], xs[[0, -1]]) & np.isin(nodes[:, 1], ys[[0, -1]])
    return nodes[(gap >= _CLEARANCE * h) | (corner & (gap > 0))]


def _triangulate(points) -> np.ndarray:
    tri = Delaunay(points)
    if len(tri.coplanar):  # pragma: no cover - distinct points in the plane are all used
        raise InputError("handles: the triangulation left some points out (coincident?)")
    t = tri.simplices.astype(np.intp)
    v = points[t]
    e1, e2 = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
    area = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    t = t[np.abs(area) > 1e-12 * np.abs(area).max()]
    area = area[np.abs(area) > 1e-12 * np.abs(area).max()]
    t[area < 0] = t[area < 0][:, [0, 2, 1]]
    return np.ascontiguousarray(t)


def _rasterise(deformed, rest, map_x, map_y) -> None:
    """Write into ``map_x``, ``map_y`` the rest point of every pixel in a deformed triangle.

    ``deformed`` and ``rest`` are ``(T, 3, 2)`` corners. A pixel centre is inside when its
    three barycentric coordinates are >= 0 (to rounding); on a shared edge both triangles
    give the same point, the map being continuous.
    """
    rows, cols = map_x.shape
    d0 = deformed[:, 0]
    e1, e2 = deformed[:, 1] - d0, deformed[:, 2] - d0
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    lo = np.clip(np.ceil(deformed.min(axis=1)), 0, (cols - 1, rows - 1)).astype(np.intp)
    hi = np.clip(np.floor(deformed.max(axis=1)), -1, (cols - 1, rows - 1)).astype(np.intp)
    width = np.maximum(hi[:, 0] - lo[:, 0] + 1, 0)
    height = np.maximum(hi[:, 1] - lo[:, 1] + 1, 0)
    count = np.where(det != 0, width * height, 0)
    ends = np.cumsum(count)
    start = 0
    while start < len(count):
        # Whole triangles per chunk, about _CHUNK_PIXELS candidate pixels each.
        base = ends[start] - count[start]
        stop = max(start + 1, int(np.searchsorted(ends, base + _CHUNK_PIXELS, "right")))
        t = np.repeat(np.arange(start, stop), count[start:stop])
        offset = np.arange(len(t)) - np.repeat(ends[start:stop] - count[start:stop] - base,
                                               count[start:stop])
        px = lo[t, 0] + offset % width[t]
        py = lo[t, 1] + offset // width[t]
        dx, dy = px - d0[t, 0], py - d0[t, 1]
        l1 = (dx * e2[t, 1] - dy * e2[t, 0]) / det[t]
        l2 = (e1[t, 0] * dy - e1[t, 1] * dx) / det[t]
        eps = 1e-12
        inside = (l1 >= -eps) & (l2 >= -eps) & (l1 + l2 <= 1 + eps)
        t, px, py, l1, l2 = t[inside], px[inside], py[inside], l1[inside], l2[inside]
        r0 = rest[t, 0]
        src = r0 + l1[:, None] * (rest[t, 1] - r0) + l2[:, None] * (rest[t, 2] - r0)
        map_x[py, px] = src[:, 0]
        map_y[py, px] = src[:, 1]
        start = stop

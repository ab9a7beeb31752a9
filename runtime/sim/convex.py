"""Approximate convex decomposition of a collision mesh, for MuJoCo's convex-only mesh contacts.

MuJoCo collides a mesh geom through its convex hull. The links of Talos's gripper linkage are
arched bars (an L-shaped inner bar, a motor bar that curls from its hub to the finger): their
hulls are 2.3-4.9 times their volume and fill the inside of the hand, exactly where a grasped
ball should sit. Each such mesh is cut into nearly convex pieces, and each piece collides
through its own hull.

The cut is greedy and plane-based, in the spirit of Lien and Amato's approximate convex
decomposition (*Computational Geometry* 35, 2006) and of V-HACD/CoACD: the surface S of a piece
(a triangle soup; no closed volume is needed, the URDF's collision meshes are not watertight) is
clipped by a plane n·p = c into S⁻ and S⁺, and the *gain* of that cut is the hull volume it
removes,

    g(n, c) = V(hull S) − V(hull S⁻) − V(hull S⁺)        (m³).

The candidate planes go through the surface points lying deepest inside hull S (the depth of p is
min over hull facets of −(aₖ·p + bₖ), the distance to the hull's boundary: a pocket's bottom),
with normals along the mesh axes and their diagonals. The piece whose best cut gains most is cut
first, until no cut gains ``min_gain`` or there are ``max_pieces`` pieces. Each piece is returned as
the vertices of its hull, in the mesh's own frame.

Decomposing Talos's finger meshes takes over a second (thousands of Qhull calls), so
:func:`mesh_pieces` keeps its results on disk between processes (:func:`cache_dir`), under a key
that hashes everything the result depends on: the mesh file's bytes, the scale, this module's
source and the numpy and scipy versions. A stored result is the exact arrays the decomposition
returned; an unreadable or missing one is recomputed.
"""

from __future__ import annotations

import hashlib
import heapq
import os
import tempfile
import zipfile
from functools import cache
from pathlib import Path

import numpy as np
import scipy
from scipy.spatial import ConvexHull, QhullError

__all__ = ["CACHE_ENV", "cache_dir", "clip", "decompose", "mesh_pieces", "read_stl"]

CACHE_ENV = "SOTLANG_CACHE_DIR"  # where results are kept; empty: keep none

_NORMALS = (
    np.array(
        [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 1, 1], [0, 1, -1], [1, 0, 1], [1, 0, -1], [1, 1, 0]],
        dtype=float,
    )
    / np.sqrt([1, 1, 1, 2, 2, 2, 2, 2])[:, None]
)  # (8, 3) unit normals of the candidate cuts
_DEEP_POINTS = 2  # candidate cut points per piece
_POINT_SPACING = 5e-3  # m between the candidate points of a piece


def read_stl(path: str | Path, scale: np.ndarray | None = None) -> np.ndarray:
    """Triangles (T, 3, 3) of a binary or ASCII STL file (m, after ``scale`` (3,))."""
    raw = Path(path).read_bytes()
    count = int(np.frombuffer(raw[80:84], np.uint32)[0]) if len(raw) >= 84 else -1
    if len(raw) == 84 + 50 * count:
        record = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
        tris = np.frombuffer(raw, record, count, offset=84)["v"].astype(float)
    else:
        words = raw.decode("ascii", errors="replace").split()
        vertex = [i for i, w in enumerate(words) if w == "vertex"]
        xyz = [float(words[i + k]) for i in vertex for k in (1, 2, 3)]
        tris = np.array(xyz, dtype=float).reshape(-1, 3, 3)
    return tris * (np.ones(3) if scale is None else np.asarray(scale, dtype=float))


def clip(tris: np.ndarray, normal: np.ndarray, offset: float) -> np.ndarray:
    """The part of the triangle soup ``tris`` (T, 3, 3) where normal·p ≤ offset, as triangles."""
    s = tris @ normal - offset  # (T, 3) signed distances of the corners
    inside = s <= 0.0
    kept = inside.sum(axis=1)
    out = [tris[kept == 3]]
    for n_in in (1, 2):
        rows = kept == n_in
        if not rows.any():
            continue
        ins, dist = inside[rows], s[rows]
        lone = np.argmax(ins if n_in == 1 else ~ins, axis=1)  # the corner alone on its side
        order = (lone[:, None] + np.arange(3)) % 3
        P = np.take_along_axis(tris[rows], order[:, :, None], axis=1)
        S = np.take_along_axis(dist, order, axis=1)
        a, b, c = P[:, 0], P[:, 1], P[:, 2]
        ab = a + (S[:, 0] / (S[:, 0] - S[:, 1]))[:, None] * (b - a)
        ac = a + (S[:, 0] / (S[:, 0] - S[:, 2]))[:, None] * (c - a)
        if n_in == 1:
            out.append(np.stack([a, ab, ac], axis=1))
        else:  # the quadrilateral ab, b, c, ac
            out += [np.stack([ab, b, c], axis=1), np.stack([ab, c, ac], axis=1)]
    return np.concatenate(out)


def _hull(tris: np.ndarray) -> ConvexHull | None:
    try:
        return ConvexHull(tris.reshape(-1, 3))
    except (QhullError, ValueError):  # flat or too few points
        return None


def _deep_points(tris: np.ndarray, hull: ConvexHull) -> list[np.ndarray]:
    """Up to ``_DEEP_POINTS`` surface points deepest inside ``hull``, ``_POINT_SPACING`` apart."""
    pts = np.concatenate([tris.reshape(-1, 3), tris.mean(axis=1)])  # (P, 3) corners, centroids
    depth = (-(pts @ hull.equations[:, :3].T + hull.equations[:, 3])).min(axis=1)  # (P,) m
    chosen: list[np.ndarray] = []
    for i in np.argsort(-depth):
        if depth[i] <= 1e-4 or len(chosen) == _DEEP_POINTS:
            break
        if all(np.linalg.norm(pts[i] - p) > _POINT_SPACING for p in chosen):
            chosen.append(pts[i])
    return chosen


def _best_cut(tris: np.ndarray, hull: ConvexHull) -> tuple[float, np.ndarray, np.ndarray]:
    """The cut of largest gain (m³) and the two halves (empty arrays when nothing gains)."""
    best = (0.0, tris[:0], tris[:0])
    for point in _deep_points(tris, hull):
        for n in _NORMALS:
            c = float(point @ n)
            lo, hi = clip(tris, n, c), clip(tris, -n, -c)
            h_lo, h_hi = _hull(lo), _hull(hi)
            if h_lo is None or h_hi is None:
                continue
            gain = hull.volume - h_lo.volume - h_hi.volume
            if gain > best[0]:
                best = (gain, lo, hi)
    return best


def decompose(
    tris: np.ndarray, min_gain: float = 5e-7, max_pieces: int = 12
) -> tuple[np.ndarray, ...]:
    """Nearly convex pieces of the surface ``tris`` (T, 3, 3): each piece's hull vertices (k, 3).

    A convex mesh comes back whole (one piece). ``min_gain`` is in m³ (5e-7: 0.5 cm³).
    """
    whole = _hull(tris)
    if whole is None:
        return ()
    heap: list[tuple[float, int, np.ndarray, ConvexHull, np.ndarray, np.ndarray]] = []
    serial = 0

    def push(piece: np.ndarray, hull: ConvexHull) -> None:
        nonlocal serial
        gain, lo, hi = _best_cut(piece, hull)
        heapq.heappush(heap, (-gain, serial, piece, hull, lo, hi))
        serial += 1

    push(tris, whole)
    while len(heap) < max_pieces and -heap[0][0] >= min_gain:
        _, _, _, _, lo, hi = heapq.heappop(heap)
        for half in (lo, hi):
            hull = _hull(half)
            if hull is not None:
                push(half, hull)
    hulls = [entry[3] for entry in sorted(heap, key=lambda entry: entry[1])]
    return tuple(np.asarray(h.points[h.vertices]) for h in hulls)


@cache
def mesh_pieces(
    path: str, scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
) -> tuple[np.ndarray, ...]:
    """:func:`decompose` of an STL file, computed once per file and scale in a process and
    kept on disk for the next ones (see the module docstring)."""
    folder = cache_dir()
    if folder is None:
        return decompose(read_stl(path, np.array(scale)))
    stored = folder / "convex" / f"{_cache_key(path, scale)}.npz"
    pieces = _load(stored)
    if pieces is None:
        pieces = decompose(read_stl(path, np.array(scale)))
        _store(stored, pieces)
    return pieces


def cache_dir() -> Path | None:
    """The folder of kept results: ``$SOTLANG_CACHE_DIR`` if set (empty: none), else
    ``$XDG_CACHE_HOME/sotlang`` or ``~/.cache/sotlang``."""
    env = os.environ.get(CACHE_ENV)
    if env is not None:
        return Path(env) if env.strip() else None
    xdg = os.environ.get("XDG_CACHE_HOME", "").strip()
    return (Path(xdg) if xdg else Path.home() / ".cache") / "sotlang"


def _cache_key(path: str, scale: tuple[float, float, float]) -> str:
    h = hashlib.sha256()
    for part in (
        Path(path).read_bytes(),
        repr(tuple(float(s) for s in scale)).encode(),
        Path(__file__).read_bytes(),
        np.__version__.encode(),
        scipy.__version__.encode(),
    ):
        h.update(len(part).to_bytes(8, "little"))
        h.update(part)
    return h.hexdigest()


def _load(stored: Path) -> tuple[np.ndarray, ...] | None:
    """The pieces kept in ``stored``, or None if it is missing or unreadable."""
    try:
        with np.load(stored) as data:
            return tuple(np.array(data[f"arr_{i}"]) for i in range(len(data.files)))
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return None


def _store(stored: Path, pieces: tuple[np.ndarray, ...]) -> None:
    """Keep ``pieces`` in ``stored`` (atomically; a folder that cannot be written is skipped)."""
    try:
        stored.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=stored.parent, suffix=".tmp")
    except OSError:
        return
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, *pieces)  # arr_0, arr_1, ...
        os.replace(tmp, stored)
    except OSError:
        Path(tmp).unlink(missing_ok=True)

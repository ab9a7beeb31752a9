"""Coarser copies of a robot's meshes for drawing: vertex clustering.

A robot camera draws the robot's own body every frame, on a software renderer whose cost grows
with the triangles it rasterises. Some URDFs ship their visual meshes as their collision meshes
(Unitree's G1: some 500 000 triangles, against Talos's 26 000 collision triangles), which then
cost 50-60 ms per 320 × 180 image instead of 10-15 ms. At the cameras' resolution a pixel spans
millimetres on the body, so a mesh simplified to a few millimetres draws the same image but for
a few edge pixels.

The simplification is vertex clustering (Rossignac and Borrel, "Multi-resolution 3D
approximations for rendering complex scenes", 1993): every vertex is snapped to the cell of a
regular grid of side ``cell`` (m) that holds it, the vertices of a cell merge into their mean,
and the triangles whose corners fell into fewer than three cells vanish. It keeps a mesh's
outline to within a cell, needs no connectivity, and is fast on a triangle soup. The meshes only
draw: the robot's contacts are its soles and the grip pieces of :mod:`runtime.sim.convex`, and
its inertias are the URDF's.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cluster_vertices"]


def cluster_vertices(tris: np.ndarray, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """The triangle soup ``tris`` (T, 3, 3) m simplified on a grid of side ``cell`` (m):
    vertices (V, 3) and triangles (F, 3) of vertex indices, each triangle once, none
    degenerate (module docstring)."""
    if cell <= 0.0:
        raise ValueError(f"cell must be > 0 m, got {cell!r}")
    corners = tris.reshape(-1, 3)
    if not len(corners):
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    keys = np.floor(corners / cell).astype(np.int64)
    cells, index = np.unique(keys, axis=0, return_inverse=True)
    index = index.reshape(-1)
    counts = np.bincount(index, minlength=len(cells)).astype(float)
    vertices = np.zeros((len(cells), 3))
    np.add.at(vertices, index, corners)
    vertices /= counts[:, None]
    faces = index.reshape(-1, 3)
    distinct = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2])
    distinct &= faces[:, 0] != faces[:, 2]
    faces = faces[distinct]
    # a triangle once, whatever corner it starts from (its orientation kept)
    start = np.argmin(faces, axis=1)
    rolled = faces[np.arange(len(faces))[:, None], (start[:, None] + np.arange(3)) % 3]
    _, first = np.unique(rolled, axis=0, return_index=True)
    faces = faces[np.sort(first)]
    used = np.unique(faces)
    remap = np.full(len(vertices), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return vertices[used], remap[faces]

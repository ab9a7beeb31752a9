"""Vertex clustering keeps a mesh's outline within a cell, with far fewer triangles, none
degenerate or repeated."""

import numpy as np
import pytest

from runtime.sim.decimate import cluster_vertices


def sphere(radius=0.02, n=60):
    """A UV sphere as a triangle soup (T, 3, 3)."""
    theta = np.linspace(0, np.pi, n)
    phi = np.linspace(0, 2 * np.pi, 2 * n)
    p = radius * np.stack(
        [np.outer(np.sin(theta), np.cos(phi)), np.outer(np.sin(theta), np.sin(phi)),
         np.outer(np.cos(theta), np.ones_like(phi))], axis=-1)  # fmt: skip
    a, b, c, d = p[:-1, :-1], p[1:, :-1], p[1:, 1:], p[:-1, 1:]
    return np.concatenate([np.stack([a, b, c], -2), np.stack([a, c, d], -2)]).reshape(-1, 3, 3)


@pytest.mark.parametrize("cell", [0.002, 0.005])
def test_the_outline_stays_within_a_cell_with_fewer_triangles(cell):
    tris = sphere()
    vertices, faces = cluster_vertices(tris, cell)
    assert 0 < len(faces) < len(tris) / 4
    assert faces.min() >= 0 and faces.max() < len(vertices)
    assert len(np.unique(faces)) == len(vertices)  # every vertex used
    radii = np.linalg.norm(vertices, axis=1)
    assert np.all(np.abs(radii - 0.02) <= np.sqrt(3) * cell)  # a mean of a cell's vertices
    assert np.all((faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]))
    assert np.all(faces[:, 0] != faces[:, 2])
    canonical = {tuple(np.roll(f, -int(np.argmin(f)))) for f in faces}
    assert len(canonical) == len(faces)  # each triangle once


def test_a_mesh_smaller_than_a_cell_vanishes_and_a_bad_cell_is_refused():
    inside_one_cell = sphere(radius=0.001) + 0.025  # the grid's corners are at multiples of 0.05
    _vertices, faces = cluster_vertices(inside_one_cell, 0.05)
    assert len(faces) == 0
    with pytest.raises(ValueError, match="cell must be > 0"):
        cluster_vertices(sphere(), 0.0)

"""Approximate convex decomposition: clipping, STL reading, and pieces that hug concave meshes."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from runtime.robots.assets import package_share
from runtime.sim import convex
from runtime.sim.convex import clip, decompose, mesh_pieces, read_stl

GRIPPER_MESHES = "example-robot-data/robots/talos_data/meshes/gripper"


def _box(lo, hi) -> np.ndarray:
    """The 12 triangles (12, 3, 3) of an axis-aligned box."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    corners = np.array([[(hi if (i >> k) & 1 else lo)[k] for k in range(3)] for i in range(8)])
    hull = ConvexHull(corners)
    return corners[hull.simplices]


def _area(tris: np.ndarray) -> float:
    return float(
        0.5
        * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1).sum()
    )


def test_clip_keeps_the_part_below_the_plane():
    cube = _box((0, 0, 0), (1, 1, 1))
    below = clip(cube, np.array([0.0, 0.0, 1.0]), 0.25)
    assert below.reshape(-1, 3)[:, 2].max() == pytest.approx(0.25)
    # bottom face (1) + four side strips of height 0.25; no cap (a triangle soup)
    assert _area(below) == pytest.approx(1.0 + 4 * 0.25)
    assert len(clip(cube, np.array([0.0, 0.0, 1.0]), -1.0)) == 0
    assert _area(clip(cube, np.array([0.0, 0.0, 1.0]), 2.0)) == pytest.approx(6.0)


def test_a_convex_mesh_stays_whole():
    pieces = decompose(_box((0, 0, 0), (0.1, 0.02, 0.03)))
    assert len(pieces) == 1
    assert ConvexHull(pieces[0]).volume == pytest.approx(0.1 * 0.02 * 0.03)


def test_an_l_shaped_bar_is_cut_into_its_two_arms():
    """Two 10 cm × 1 cm × 1 cm bars meeting at a right angle: the hull of the L is a prism of
    ≈ 55 cm³ over its 19 cm³; the pieces must fit the bars within 20 %."""
    arm_x = _box((0.0, 0.0, 0.0), (0.1, 0.01, 0.01))
    arm_y = _box((0.0, 0.01, 0.0), (0.01, 0.1, 0.01))
    volume = 0.1 * 0.01 * 0.01 + 0.01 * 0.09 * 0.01  # m³
    tris = np.concatenate([arm_x, arm_y])
    assert ConvexHull(tris.reshape(-1, 3)).volume > 2.5 * volume
    pieces = decompose(tris)
    assert 2 <= len(pieces) <= 4
    assert sum(ConvexHull(p).volume for p in pieces) < 1.2 * volume
    # no piece reaches into the empty corner of the L
    corner = np.array([0.06, 0.06, 0.005])
    for p in pieces:
        eq = ConvexHull(p).equations
        assert np.any(eq[:, :3] @ corner + eq[:, 3] > 0.0)


def test_binary_stl_round_trip(tmp_path):
    tris = _box((0, 0, 0), (1, 2, 3)).astype(np.float32)
    record = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    data = np.zeros(len(tris), record)
    data["v"] = tris
    path = tmp_path / "box.stl"
    path.write_bytes(b"\0" * 80 + np.uint32(len(tris)).tobytes() + data.tobytes())
    np.testing.assert_allclose(read_stl(path, np.array([0.001, 0.001, 0.001])), tris * 0.001)


def test_ascii_stl(tmp_path):
    path = tmp_path / "tri.stl"
    path.write_text(
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
        "endloop\nendfacet\nendsolid t\n"
    )
    np.testing.assert_allclose(read_stl(path), [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]])


@pytest.mark.parametrize("name", ["inner_double", "inner_single", "gripper_motor_double"])
def test_talos_finger_links_lose_the_hull_that_filled_the_hand(name):
    """The inner bars' hulls are 2.3-2.5× the mesh volume, the motor bar's 4.9×; the pieces
    together keep at most 1.3× the mesh's own (divergence-theorem) volume."""
    path = package_share("example-robot-data") / GRIPPER_MESHES / f"{name}_collision.STL"
    tris = read_stl(path)
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    volume = abs(float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum()) / 6.0)
    assert ConvexHull(tris.reshape(-1, 3)).volume > 2.0 * volume
    pieces = mesh_pieces(str(path))
    assert len(pieces) > 1
    assert sum(ConvexHull(p).volume for p in pieces) < 1.3 * volume


def _l_bar_stl(path, arm=0.1):
    """A binary STL of an L-shaped bar (two boxes), a concave mesh that gets cut."""
    tris = np.concatenate([_box((0, 0, 0), (arm, 0.02, 0.01)), _box((0, 0, 0), (0.02, arm, 0.01))])
    record = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    data = np.zeros(len(tris), record)
    data["v"] = tris
    path.write_bytes(b"\0" * 80 + np.uint32(len(tris)).tobytes() + data.tobytes())


def test_pieces_kept_on_disk_are_the_computed_ones_bit_for_bit(tmp_path, monkeypatch):
    monkeypatch.setenv(convex.CACHE_ENV, str(tmp_path / "cache"))
    mesh = tmp_path / "l.stl"
    _l_bar_stl(mesh)
    computed = decompose(read_stl(mesh))
    assert len(computed) > 1
    mesh_pieces.cache_clear()
    first = mesh_pieces(str(mesh))  # computes and stores
    stored = list((tmp_path / "cache" / "convex").glob("*.npz"))
    assert len(stored) == 1
    mesh_pieces.cache_clear()
    again = mesh_pieces(str(mesh))  # read back
    for pieces in (first, again):
        assert [p.tobytes() for p in pieces] == [p.tobytes() for p in computed]
    # another mesh (or scale) is another entry; a corrupt entry is recomputed
    _l_bar_stl(mesh, arm=0.12)
    mesh_pieces.cache_clear()
    assert len(mesh_pieces(str(mesh))[0]) and len(list(stored[0].parent.glob("*.npz"))) == 2
    for entry in stored[0].parent.glob("*.npz"):
        entry.write_bytes(b"not a zip")
    mesh_pieces.cache_clear()
    _l_bar_stl(mesh)
    assert [p.tobytes() for p in mesh_pieces(str(mesh))] == [p.tobytes() for p in computed]
    mesh_pieces.cache_clear()


def test_an_empty_cache_variable_keeps_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv(convex.CACHE_ENV, "")
    monkeypatch.setenv("HOME", str(tmp_path))
    assert convex.cache_dir() is None
    mesh = tmp_path / "l.stl"
    _l_bar_stl(mesh)
    mesh_pieces.cache_clear()
    assert len(mesh_pieces(str(mesh))) > 1
    assert not list(tmp_path.rglob("*.npz"))
    mesh_pieces.cache_clear()

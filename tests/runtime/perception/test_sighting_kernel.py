"""The oracle's compiled sighting against :meth:`CameraView.sighting`, which it compiles."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from stereo_pair import stereo_pair

from runtime.perception.sighting_kernel import SIGHTING_STATUSES, sighting_core

RADIUS = 0.04


def _points(view, rng, n):
    """Points all over the view: in front (inside, at the border, off the image) and behind."""
    x = rng.uniform(-1.6, 1.6, n)
    y = rng.uniform(-1.2, 1.2, n)
    z = rng.uniform(-0.5, 3.0, n)
    z[:5] = [0.04, 0.05, 0.0499, 0.5, 0.0]  # at the behind threshold r + 1 cm, and around
    return view.position + np.stack([x * np.abs(z), y * np.abs(z), z], axis=1) @ view.rotation.T


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sighting_core_is_camera_view_sighting(seed):
    rng = np.random.default_rng(seed)
    head = Rotation.from_rotvec(rng.normal(0.0, 0.3, 3)).as_matrix()
    views = list(stereo_pair(head).values())
    geo = np.concatenate([v.packed for v in views])
    seen = set()
    for p in _points(views[0], rng, 400):
        out = sighting_core(geo, p.copy(), RADIUS, 1.0)
        assert out.shape == (4 * len(views),)
        for i, view in enumerate(views):
            status, uv, rho = view.sighting(p, RADIUS)
            code, u, v, r = out[4 * i : 4 * i + 4]
            assert SIGHTING_STATUSES[int(code)] == status
            seen.add(status)
            assert np.allclose([u, v], uv, rtol=0.0, atol=1e-9, equal_nan=True)
            assert math.isnan(r) == math.isnan(rho)
            if not math.isnan(rho):
                assert r == pytest.approx(rho, rel=1e-12)
    assert seen == set(SIGHTING_STATUSES)  # every branch was compared

import numpy as np
import pinocchio as pin

from runtime.engine.engine import _quaternion_xyzw


def test_the_log_quaternion_is_pinocchios_bit_for_bit():
    rng = np.random.default_rng(11)
    branches = set()
    for n in range(20000):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        R = pin.Quaternion(q[3], q[0], q[1], q[2]).toRotationMatrix()
        if n % 3 == 0:
            R = R + 1e-9 * rng.normal(size=(3, 3))  # not quite orthonormal, as measured
        branches.add(-1 if np.trace(R) > 0 else int(np.argmax(np.diag(R))))
        assert _quaternion_xyzw(R).tobytes() == np.asarray(pin.Quaternion(R).coeffs()).tobytes()
    assert branches == {-1, 0, 1, 2}  # every branch of the algorithm was taken


def test_special_rotations():
    for R in (
        np.eye(3),
        np.diag([1.0, -1.0, -1.0]),
        np.diag([-1.0, 1.0, -1.0]),
        np.diag([-1.0, -1.0, 1.0]),
    ):
        q = _quaternion_xyzw(R)
        assert q.tobytes() == np.asarray(pin.Quaternion(R).coeffs()).tobytes()
        assert np.allclose(pin.Quaternion(q[3], q[0], q[1], q[2]).toRotationMatrix(), R)

"""The pinhole camera shared with the simulation, and the image of a sphere.

Convention (the simulation renders with the same one): the optical frame has Z forward, X right,
Y down. A point (X, Y, Z) of that frame has normalised coordinates x = X/Z, y = Y/Z and pixel

    u = cx + f·x,   v = cy + f·y,   f = (h/2) / tan(fovy/2),   cx = w/2,   cy = h/2,

with (0, 0) the top-left corner of the top-left pixel, so that the centre of pixel (i, j) is
(i + 0.5, j + 0.5). These normalised coordinates are the ones the centring task e_G = p_left uses
(paper eq. (16); interaction matrix of the point, DESIGN §6).

**The image of a sphere is not centred on the projection of its centre.** The rays tangent to a
sphere of centre C = (X, Y, Z) and radius r form the cone (x·C)² = |x|²(|C|² − r²); in normalised
coordinates x = (x, y, 1) it is the conic xᵀ(CCᵀ − kI)x = 0 with k = |C|² − r². The centre of
that ellipse, −[[X²−k, XY], [XY, Y²−k]]⁻¹ (XZ, YZ), simplifies to

    (x_e, y_e) = (X, Y) · Z / (Z² − r²),

the centre projection pushed outward by 1/(1 − r²/Z²). A segmented blob's centroid estimates this
ellipse centre, so triangulation and the oracle both use it (0.1 px at the image edge for a 4 cm
ball at 1.4 m: small, but a bias, not noise).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache, cached_property

import numpy as np

from runtime.perception.errors import PerceptionError
from runtime.robots.profile import CameraSpec

__all__ = [
    "CameraView",
    "intrinsics",
    "sphere_center_jacobian",
    "sphere_image_center",
    "sphere_image_radius",
]


def intrinsics(spec: CameraSpec) -> np.ndarray:
    """K (3, 3): [[f, 0, w/2], [0, f, h/2], [0, 0, 1]], f in pixels."""
    f = spec.focal_px
    return np.array([[f, 0.0, 0.5 * spec.width], [0.0, f, 0.5 * spec.height], [0.0, 0.0, 1.0]])


def sphere_image_center(p_cam: np.ndarray, radius: float) -> np.ndarray:
    """Normalised centre (2,) of the image of a sphere at ``p_cam`` (3,), optical frame (m).

    (X, Y)·Z/(Z² − r²); r = 0 gives the pinhole projection (X/Z, Y/Z). Needs Z > r.
    """
    X, Y, Z = p_cam
    s = Z / (Z * Z - radius * radius)
    return np.array([X * s, Y * s])


def sphere_center_jacobian(p_cam: np.ndarray, radius: float) -> np.ndarray:
    """∂(x_e, y_e)/∂(X, Y, Z) (2, 3) of :func:`sphere_image_center`.

    With D = Z² − r²: ∂x_e/∂X = Z/D, ∂x_e/∂Z = −X(Z² + r²)/D² (likewise for y_e).
    """
    X, Y, Z = p_cam
    r2 = radius * radius
    D = Z * Z - r2
    a = Z / D
    c = -(Z * Z + r2) / (D * D)
    return np.array([[a, 0.0, X * c], [0.0, a, Y * c]])


def sphere_image_radius(p_cam: np.ndarray, radius: float) -> float:
    """Half-extent (normalised units) of a sphere's image along its longer (radial) axis.

    The tangent cone has half-angle α = asin(r/|C|) around a direction at angle θ from the
    optical axis; the image spans tan(θ−α) … tan(θ+α) radially, so the half-extent is
    (tan(θ+α) − tan(θ−α))/2 (= tan α on the axis). Infinite when θ + α ≥ 90°.
    """
    d = float(np.linalg.norm(p_cam))
    return _image_radius(d, float(p_cam[0]), float(p_cam[1]), float(p_cam[2]), radius)


def _image_radius(d: float, X: float, Y: float, Z: float, radius: float) -> float:
    """:func:`sphere_image_radius` of the point (X, Y, Z) at distance d = ‖(X, Y, Z)‖ (m)."""
    if d <= radius:
        return math.inf
    alpha = math.asin(radius / d)
    theta = math.atan2(math.hypot(X, Y), Z)
    if theta + alpha >= 0.5 * math.pi:
        return math.inf
    return 0.5 * (math.tan(theta + alpha) - math.tan(theta - alpha))


_OFF_TOLERANCE = 1e-6  # np.allclose(RᵀR, I, atol=1e-6)'s bounds: |(RᵀR)ᵢⱼ − δᵢⱼ| ≤ 1e-6 + 1e-5·δᵢⱼ
_DIAGONAL_TOLERANCE = 1e-6 + 1e-5


def _is_rotation(R: np.ndarray) -> bool:
    """Whether R (3, 3) is orthonormal to 1e-6 (``np.allclose(RᵀR, I, atol=1e-6)``: its columns
    x, y, z of unit length and orthogonal within those bounds) with det R = x·(y × z) > 0, on
    Python floats (a CameraView is made for every camera frame; NaN fails every test)."""
    (a, b, c), (d, e, f), (g, h, i) = R.tolist()  # columns x = (a, d, g), y = (b, e, h), z
    unit = _DIAGONAL_TOLERANCE
    if not (
        abs(a * a + d * d + g * g - 1.0) <= unit
        and abs(b * b + e * e + h * h - 1.0) <= unit
        and abs(c * c + f * f + i * i - 1.0) <= unit
        and abs(a * b + d * e + g * h) <= _OFF_TOLERANCE
        and abs(a * c + d * f + g * i) <= _OFF_TOLERANCE
        and abs(b * c + e * f + h * i) <= _OFF_TOLERANCE
    ):
        return False
    return a * (e * i - h * f) + d * (h * c - b * i) + g * (b * f - e * c) >= 0.0


@cache
def _intrinsics_and_inverse(spec: CameraSpec) -> tuple[np.ndarray, np.ndarray]:
    """K (3, 3) and K⁻¹ of a camera (read-only: every view of that camera shares them)."""
    K = intrinsics(spec)
    K_inv = np.linalg.inv(K)
    K.setflags(write=False)
    K_inv.setflags(write=False)
    return K, K_inv


@cache
def _camera_constants(
    spec: CameraSpec,
) -> tuple[np.ndarray, np.ndarray, tuple[float, float, float], np.ndarray]:
    """K, K⁻¹ (3, 3), K's f, cx, cy (px) as Python floats (K[0, 0], K[0, 2], K[1, 2]) and as
    an array (3,) (the tail of :attr:`CameraView.packed`): what every view of a camera shares,
    looked up once per view."""
    K, K_inv = _intrinsics_and_inverse(spec)
    f_cx_cy = float(K[0, 0]), float(K[0, 2]), float(K[1, 2])
    tail = np.array(f_cx_cy)
    tail.setflags(write=False)
    return K, K_inv, f_cx_cy, tail


@dataclass(frozen=True)
class CameraView:
    """One camera at one capture instant: its spec, its optical-frame pose in the world, its image.

    ``rotation`` (3, 3) maps optical-frame vectors to the world (its columns are the X right,
    Y down, Z forward axes in world coordinates); ``position`` (3,) is the optical centre in the
    world (m). ``image`` is the rendered RGB frame (h, w, 3) uint8, or None (oracle perception).
    """

    name: str
    spec: CameraSpec
    rotation: np.ndarray  # (3, 3) optical frame -> world
    position: np.ndarray  # (3,) m, world
    image: np.ndarray | None = None  # (h, w, 3) uint8 RGB
    K: np.ndarray = field(init=False, repr=False, compare=False)  # (3, 3)
    K_inv: np.ndarray = field(init=False, repr=False, compare=False)  # (3, 3)
    _f_cx_cy: tuple[float, float, float] = field(init=False, repr=False, compare=False)  # K's
    # (15,) R row-major (9), position (3), f, cx, cy: the view as the compiled triangulation
    # (runtime.perception.stereo_kernel) takes it
    packed: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        R = np.asarray(self.rotation, dtype=float)
        p = np.asarray(self.position, dtype=float).reshape(-1)
        if R.shape != (3, 3) or p.shape != (3,):
            raise PerceptionError(
                f"camera {self.name!r}: rotation must be (3, 3) and position (3,), "
                f"got {R.shape} and {p.shape}"
            )
        if not _is_rotation(R):
            raise PerceptionError(f"camera {self.name!r}: rotation is not a rotation matrix: {R}")
        if self.image is not None:
            expected = (self.spec.height, self.spec.width, 3)
            if self.image.shape != expected or self.image.dtype != np.uint8:
                raise PerceptionError(
                    f"camera {self.name!r}: image must be {expected} uint8 RGB, "
                    f"got {self.image.shape} {self.image.dtype}"
                )
        object.__setattr__(self, "rotation", R)
        object.__setattr__(self, "position", p)
        K, K_inv, f_cx_cy, tail = _camera_constants(self.spec)
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "K_inv", K_inv)
        object.__setattr__(self, "_f_cx_cy", f_cx_cy)
        object.__setattr__(self, "packed", np.concatenate((R.ravel(), p, tail)))

    @property
    def focal_px(self) -> float:
        return float(self.K[0, 0])

    def to_camera(self, p_world: np.ndarray) -> np.ndarray:
        """The world point ``p_world`` (3,) in the optical frame (3,): Rᵀ(p − c)."""
        return self.rotation.T.dot(np.asarray(p_world, dtype=float) - self.position)

    @cached_property
    def P(self) -> np.ndarray:  # noqa: N802 (the matrix's name)
        """P (3, 4) = K [Rᵀ | −Rᵀc], made when first read (the compiled triangulation takes
        :attr:`packed`; a frame's views never need it)."""
        extrinsics = np.empty((3, 4))  # [Rᵀ | −Rᵀc]
        extrinsics[:, :3] = self.rotation.T
        extrinsics[:, 3] = -self.rotation.T.dot(self.position)  # ndarray.dot: @'s BLAS products
        return self.K.dot(extrinsics)

    def projection_matrix(self) -> np.ndarray:
        """P (3, 4) = K [Rᵀ | −Rᵀc]: homogeneous world point -> homogeneous pixel."""
        return self.P

    def pixel_of_normalized(self, xy: np.ndarray) -> np.ndarray:
        """Pixel (2,) of normalised coordinates ``xy`` (2,)."""
        return self.focal_px * np.asarray(xy) + self.K[:2, 2]

    def normalized_of_pixel(self, uv: np.ndarray) -> np.ndarray:
        """Normalised coordinates (2,) of pixel ``uv`` (2,)."""
        return (np.asarray(uv, dtype=float) - self.K[:2, 2]) / self.focal_px

    def project(self, p_world: np.ndarray, radius: float = 0.0) -> np.ndarray:
        """Pixel (2,) of the centre of the image of a sphere (a point when radius = 0).

        NaN when the centre is not in front of the camera (Z ≤ r).
        """
        pc = self.to_camera(p_world)
        if pc[2] <= radius or pc[2] <= 0.0:
            return np.full(2, np.nan)
        return self.pixel_of_normalized(sphere_image_center(pc, radius))

    def project_jacobian(self, p_world: np.ndarray, radius: float = 0.0) -> np.ndarray:
        """∂pixel/∂p_world (2, 3) of :meth:`project`: f · ∂(x_e, y_e)/∂p_cam · Rᵀ."""
        pc = self.to_camera(p_world)
        return self.focal_px * sphere_center_jacobian(pc, radius) @ self.rotation.T

    def project_with_jacobian(
        self, p_world: np.ndarray, radius: float = 0.0
    ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`project` (2,) and :meth:`project_jacobian` (2, 3) at once (Z > r assumed)."""
        uv, J = np.empty(2), np.empty((2, 3))
        self.project_with_jacobian_into(p_world, radius, uv, J)
        return uv, J

    def project_with_jacobian_into(
        self, p_world: np.ndarray, radius: float, uv: np.ndarray, J: np.ndarray, row: int = 0
    ) -> None:
        """:meth:`project_with_jacobian` written into ``uv[row : row + 2]`` and the C-contiguous
        ``J[row : row + 2]`` (several views stacked in one (2n,), (2n, 3) pair)."""
        Rt = self.rotation.T
        X, Y, Z = Rt.dot(p_world - self.position).tolist()  # Python floats: the same products
        r2 = radius * radius
        D = Z * Z - r2
        f, cx, cy = self._f_cx_cy
        a, c = f * Z / D, -f * (Z * Z + r2) / (D * D)
        uv[row] = cx + a * X
        uv[row + 1] = cy + a * Y
        # ∂(u, v)/∂p_cam (2, 3) times Rᵀ, the product written in place (np.dot's own BLAS call)
        np.dot(np.array([[a, 0.0, c * X], [0.0, a, c * Y]]), Rt, out=J[row : row + 2])

    def visibility(self, p_world: np.ndarray, radius: float, margin_px: float = 1.0) -> str:
        """Whether a sphere's image lies in this camera's image.

        "behind" (not in front: Z ≤ r + 1 cm), "outside" (centre off the image), "partial"
        (the image crosses the border band of ``margin_px``) or "visible". Occlusion by other
        bodies is not modelled (no pixels).
        """
        return self.sighting(p_world, radius, margin_px)[0]

    def sighting(
        self, p_world: np.ndarray, radius: float, margin_px: float = 1.0
    ) -> tuple[str, np.ndarray, float]:
        """:meth:`visibility`, with what it computed on the way: the pixel (2,) of the image's
        centre (:meth:`project`; NaN when "behind") and the image's radial half-extent ρ (px,
        f·:func:`sphere_image_radius`; NaN unless "partial" or "visible")."""
        # the arithmetic of to_camera, sphere_image_center, pixel_of_normalized and
        # sphere_image_radius, the same operations in the same order, on Python floats
        pc = self.to_camera(p_world)
        xc, yc, zc = pc.tolist()  # (X, Y, Z), m
        if zc <= radius + 0.01:
            return "behind", np.full(2, np.nan), math.nan
        s = zc / (zc * zc - radius * radius)
        f, cx, cy = self._f_cx_cy
        u, v = f * (xc * s) + cx, f * (yc * s) + cy
        w, h = self.spec.width, self.spec.height
        if not (0.0 <= u < w and 0.0 <= v < h):
            return "outside", np.array([u, v]), math.nan
        # ‖pc‖ as np.linalg.norm takes it: √(pc·pc)
        rho_image = f * _image_radius(math.sqrt(pc.dot(pc)), xc, yc, zc, radius)
        rho = rho_image + margin_px
        inside = rho <= u <= w - rho and rho <= v <= h - rho
        return ("visible" if inside else "partial"), np.array([u, v]), rho_image

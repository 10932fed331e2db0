"""Scene geometry of springs: the coil every output draws, and the same coil in the spring's own
frame (what the MCAP sink sends)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from pendviz.scene import coils, helix
from pendviz.scene._springs import COIL_POINTS_PER_TURN


def _planar_pairs(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    start, end = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    start[:, 1] = end[:, 1] = 0.0  # the plane of motion is Y = 0
    return start, end


def test_helix_winds_about_the_spring_axis_with_its_envelope() -> None:
    """Each coil point lies a fraction s of the way along the axis and radius·envelope(s) from it;
    the coil starts and ends on the axis at the spring's end points."""
    start, end = _planar_pairs(20, 1)
    turns, radius = 8, 0.05
    points = helix(start, end, turns=turns, radius=radius)
    m = turns * COIL_POINTS_PER_TURN + 1
    assert points.shape == (20, m, 3)
    axis = end - start
    length = np.linalg.norm(axis, axis=1)
    s = np.linspace(0.0, 1.0, m)
    rel = points - start[:, None, :]
    along = np.einsum("nmi,ni->nm", rel, axis) / length[:, None] ** 2
    np.testing.assert_allclose(along, np.broadcast_to(s, along.shape), atol=1e-12)
    off = rel - along[:, :, None] * axis[:, None, :]
    envelope = np.clip(np.minimum(s, 1 - s) * 12, 0, 1)
    np.testing.assert_allclose(np.linalg.norm(off, axis=2), np.broadcast_to(radius * envelope, along.shape), atol=1e-12)
    np.testing.assert_allclose(points[:, 0], start, atol=1e-15)
    np.testing.assert_allclose(points[:, -1], end, atol=1e-12)


def test_coils_in_their_own_frames_are_the_helix() -> None:
    """Posed by their frames (proper rotations, z along the spring, y the plane normal), the coils
    are the helix; in those frames only z changes from one spring length to another."""
    start, end = _planar_pairs(30, 2)
    end[4] = start[4]  # a spring of zero length
    c = coils(start, end, turns=5, radius=0.1)
    matrices = Rotation.from_quat(c.rotation).as_matrix()
    np.testing.assert_allclose(np.linalg.det(matrices), 1.0, atol=1e-12)
    posed = c.origin[:, None, :] + np.einsum("nij,nmj->nmi", matrices, c.points)
    np.testing.assert_allclose(posed, helix(start, end, turns=5, radius=0.1), atol=1e-12)
    np.testing.assert_allclose(matrices[:, :, 1], np.tile([0.0, 1.0, 0.0], (30, 1)), atol=1e-12)
    axis = end - start
    length = np.linalg.norm(axis, axis=1)
    keep = length > 0
    np.testing.assert_allclose(matrices[keep, :, 2], axis[keep] / length[keep, None], atol=1e-12)
    assert np.all(c.points[:, :, :2] == c.points[:1, :, :2])
    np.testing.assert_allclose(
        c.points[:, :, 2], np.linspace(0.0, 1.0, 5 * COIL_POINTS_PER_TURN + 1)[None, :] * length[:, None], atol=1e-15
    )

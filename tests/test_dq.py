"""Dual-quaternion algebra: identities and agreement with rotation and homogeneous matrices."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from dqfabrik import dq
from tests.helpers import assert_dq_close, random_poses, random_quats

finite = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
vec3 = arrays(np.float64, (3,), elements=finite)
quat4 = arrays(np.float64, (4,), elements=finite).filter(lambda q: np.linalg.norm(q) > 1e-3)
nonzero3 = vec3.filter(lambda v: np.linalg.norm(v) > 1e-3)
SHAPES = [(), (1,), (3, 1, 2), (400,)]  # (400,) exercises the large-batch kernel


def unit(q: np.ndarray) -> np.ndarray:
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def rodrigues(axis: np.ndarray, angle: float) -> np.ndarray:
    k = axis / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


@settings(max_examples=200, deadline=None)
@given(quat4, vec3, quat4, vec3)
def test_product_matches_matrix_product(qa, ta, qb, tb):
    """to_matrix(a (.) b) equals to_matrix(a) @ to_matrix(b)."""
    a = dq.from_rt(unit(qa), ta)
    b = dq.from_rt(unit(qb), tb)
    np.testing.assert_allclose(
        dq.to_matrix(dq.mul(a, b)), dq.to_matrix(a) @ dq.to_matrix(b), atol=1e-9
    )


@settings(max_examples=200, deadline=None)
@given(vec3.filter(lambda v: np.linalg.norm(v) > 1e-3), st.floats(-7, 7))
def test_axis_angle_matches_rodrigues(axis, angle):
    """The quaternion of eq. (15) gives the Rodrigues rotation matrix."""
    q = dq.from_axis_angle(axis / np.linalg.norm(axis), angle)
    np.testing.assert_allclose(dq.quat_to_matrix(q), rodrigues(axis, angle), atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(quat4, vec3)
def test_matrix_round_trip(q, t):
    """from_matrix(to_matrix(a)) is the same pose as a, and w >= 0 comes back."""
    a = dq.from_rt(unit(q), t)
    b = dq.from_matrix(dq.to_matrix(a))
    assert_dq_close(a, b)
    assert b[0] >= 0


@settings(max_examples=200, deadline=None)
@given(quat4, vec3, vec3)
def test_transform_point_matches_matrix(q, t, p):
    """transform_point(a, p) equals R p + t of the pose's matrix, and the combined conjugate
    sandwich a (1 + eps p) a~ gives the same point."""
    a = dq.from_rt(unit(q), t)
    m = dq.to_matrix(a)
    expected = m[:3, :3] @ p + m[:3, 3]
    np.testing.assert_allclose(dq.transform_point(a, p), expected, atol=1e-9)
    point = np.concatenate([[1, 0, 0, 0, 0], p])
    sandwich = dq.mul(dq.mul(a, point), dq.combined_conj(a))
    np.testing.assert_allclose(sandwich[:5], [1, 0, 0, 0, 0], atol=1e-9)
    np.testing.assert_allclose(sandwich[5:], expected, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(quat4, vec3)
def test_rt_round_trip(q, t):
    """rotation() and translation() (eq. 16) recover what from_rt (eq. 12) was given."""
    a = dq.from_rt(unit(q), t)
    np.testing.assert_allclose(dq.rotation(a), unit(q), atol=1e-12)
    np.testing.assert_allclose(dq.translation(a), t, atol=1e-9)


@pytest.mark.parametrize("shape", SHAPES)
def test_inverse_and_identity(shape):
    """q (.) q* = 1 for unit DQs, on every batch shape."""
    a = random_poses(np.random.default_rng(1), shape)
    np.testing.assert_allclose(dq.mul(a, dq.conj(a)), dq.identity(shape), atol=1e-12)
    np.testing.assert_allclose(dq.mul(dq.conj(a), a), dq.identity(shape), atol=1e-12)
    np.testing.assert_allclose(dq.mul(a, dq.identity()), a, atol=1e-15)


@pytest.mark.parametrize("shape", SHAPES)
def test_associativity(shape):
    """(a b) c = a (b c) on every batch shape."""
    rng = np.random.default_rng(2)
    a, b, c = (random_poses(rng, shape) for _ in range(3))
    np.testing.assert_allclose(dq.mul(dq.mul(a, b), c), dq.mul(a, dq.mul(b, c)), atol=1e-10)


def test_broadcasting_shapes():
    """Products broadcast over leading axes like numpy, and keep () as ()."""
    rng = np.random.default_rng(3)
    a = random_poses(rng, (3, 1, 2))
    b = random_poses(rng, (2,))
    assert dq.mul(a, b).shape == (3, 1, 2, 8)
    assert dq.mul(a[0, 0, 0], b[0]).shape == (8,)
    assert dq.mul(a[:1, 0, :1], b[:1]).shape == (1, 1, 8)
    np.testing.assert_allclose(dq.mul(a, b)[2, 0, 1], dq.mul(a[2, 0, 1], b[1]), atol=1e-14)


def test_small_and_large_batch_kernels_agree():
    """The index-table kernel and the component kernel give the same products."""
    rng = np.random.default_rng(4)
    a = random_poses(rng, (1000,))
    b = random_poses(rng, (1000,))
    large = dq.mul(a, b)
    small = np.array([dq.mul(a[i], b[i]) for i in range(0, 1000, 37)])
    np.testing.assert_allclose(large[::37], small, atol=1e-14)
    qa, qb = a[:, :4], b[:, :4]
    np.testing.assert_allclose(
        dq.qmul(qa, qb)[::37], np.array([dq.qmul(qa[i], qb[i]) for i in range(0, 1000, 37)])
    )


def test_sign_is_one_pose_only_as_a_whole():
    """-q is the same pose as q, but flipping only the real or only the dual part is not."""
    a = random_poses(np.random.default_rng(5))
    np.testing.assert_allclose(dq.to_matrix(-a), dq.to_matrix(a), atol=1e-12)
    assert_dq_close(a, -a)
    half_flip = np.concatenate([-a[:4], a[4:]])
    assert not np.allclose(dq.to_matrix(half_flip), dq.to_matrix(a), atol=1e-6)
    with pytest.raises(AssertionError):
        assert_dq_close(a, half_flip)


def test_conjugates():
    """The three conjugates: quaternion [r*, d*], dual-number [r, -d], combined [r*, -d*]."""
    a = np.arange(1.0, 9.0)
    np.testing.assert_array_equal(dq.conj(a), [1, -2, -3, -4, 5, -6, -7, -8])
    np.testing.assert_array_equal(dq.dual_conj(a), [1, 2, 3, 4, -5, -6, -7, -8])
    np.testing.assert_array_equal(dq.combined_conj(a), [1, -2, -3, -4, -5, 6, 7, 8])


def test_normalize():
    """normalize gives unit DQs (|r| = 1, r . d = 0), keeps the pose, and is idempotent."""
    rng = np.random.default_rng(6)
    a = random_poses(rng, (50,))
    noisy = 1.7 * a + 1e-4 * rng.normal(size=a.shape)
    n = dq.normalize(noisy)
    np.testing.assert_allclose(np.linalg.norm(n[:, :4], axis=-1), 1.0, atol=1e-14)
    np.testing.assert_allclose(np.sum(n[:, :4] * n[:, 4:], axis=-1), 0.0, atol=1e-14)
    np.testing.assert_allclose(dq.normalize(n), n, atol=1e-14)
    np.testing.assert_allclose(dq.to_matrix(n), dq.to_matrix(a), atol=1e-3)
    with pytest.raises(ValueError, match="real part is zero"):
        dq.normalize(np.zeros(8))


@settings(max_examples=300, deadline=None)
@given(
    vec3.filter(lambda v: np.linalg.norm(v) > 1e-3), vec3.filter(lambda v: np.linalg.norm(v) > 1e-3)
)
def test_rotation_between(u, v):
    """rotation_between(u, v) is a unit quaternion that turns u's direction into v's."""
    q = dq.rotation_between(u, v)
    assert abs(np.linalg.norm(q) - 1) < 1e-12
    np.testing.assert_allclose(
        dq.qrotate(q, u / np.linalg.norm(u)), v / np.linalg.norm(v), atol=1e-7
    )


def test_rotation_between_nearly_antiparallel():
    """A direction 1e-5 rad from antiparallel is turned onto its target, not merely flipped
    (a case hypothesis found: 1 + u.v cancels there)."""
    q = dq.rotation_between(np.array([0.0, -1.0, 1e-5]), np.array([0.0, 1.0, 0.0]))
    u = np.array([0.0, -1.0, 1e-5]) / np.linalg.norm([0.0, -1.0, 1e-5])
    np.testing.assert_allclose(dq.qrotate(q, u), [0.0, 1.0, 0.0], atol=1e-12)


def test_rotation_between_degenerate_cases():
    """Antiparallel and nearly antiparallel vectors give a half turn; zero gives identity."""
    rng = np.random.default_rng(7)
    for _ in range(50):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        for v in (-u, -u + 1e-10 * rng.normal(size=3), -u + 1e-5 * rng.normal(size=3)):
            q = dq.rotation_between(u, v)
            assert np.all(np.isfinite(q))
            np.testing.assert_allclose(dq.qrotate(q, u), v / np.linalg.norm(v), atol=1e-7)
    np.testing.assert_array_equal(dq.rotation_between(np.zeros(3), [1.0, 0, 0]), [1, 0, 0, 0])
    batch = dq.rotation_between(
        np.array([[1.0, 0, 0], [0, 1, 0]]), np.array([[-1.0, 0, 0], [0, 1, 0]])
    )
    assert batch.shape == (2, 4)


def test_project_and_line_vector():
    """Eq. (19) removes the axis component; eq. (18) is a unit direction, zero for zero length."""
    rng = np.random.default_rng(8)
    u = rng.normal(size=(20, 3))
    d = unit(rng.normal(size=(20, 3)))
    p = dq.project_to_plane(u, d)
    np.testing.assert_allclose(np.sum(p * d, axis=-1), 0.0, atol=1e-12)
    t = rng.normal(size=(20, 3))
    direction, length = dq.line_vector(dq.from_rt(random_quats(rng, (20,)), t))
    np.testing.assert_allclose(direction * length[:, None], t, atol=1e-12)
    direction, length = dq.line_vector(dq.identity())
    np.testing.assert_array_equal(direction, [0, 0, 0])
    assert length == 0


@settings(max_examples=200, deadline=None)
@given(vec3.filter(lambda v: np.linalg.norm(v) > 1e-3), st.floats(-3.14, 3.14))
def test_angle_about_axis_round_trip(axis, angle):
    """angle_about_axis reads back the angle of a rotation about that axis, for q and -q."""
    axis = axis / np.linalg.norm(axis)
    q = dq.from_axis_angle(axis, angle)
    assert abs(dq.angle_about_axis(q, axis) - angle) < 1e-9
    assert abs(dq.angle_about_axis(-q, axis) - angle) < 1e-9

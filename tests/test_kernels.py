"""The solver kernels: the aim (eq. 19/23/24 generalised), half-angle pairs and joint limits."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dqfabrik
from dqfabrik import dq
from dqfabrik._kernels import Limits, aim, half_angle, turn_matrix, turn_points, z_from_angles

angles = st.floats(-np.pi + 1e-6, np.pi - 1e-6)


def unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@settings(max_examples=200, deadline=None)
@given(angles, st.integers(0, 2**32 - 1))
def test_aim_recovers_a_rotation_about_the_axis(theta, seed):
    """Points turned by theta about a line are carried back exactly: aim finds theta."""
    rng = np.random.default_rng(seed)
    origin, axis = rng.normal(size=(1, 3)), unit(rng.normal(size=(1, 3)))
    src = rng.normal(size=(1, 5, 3))
    rot = turn_matrix(axis, z_from_angles(np.array([theta])))
    dst = turn_points(origin, rot, src)
    h = aim(origin, axis, src, dst)
    assert np.angle(h[0] ** 2) == pytest.approx(theta, abs=1e-9)


def test_aim_with_one_point_is_equation_24():
    """With one point, aim is the rotation between the two line vectors projected on the
    joint's plane (eq. 19, 23, 24)."""
    rng = np.random.default_rng(1)
    for _ in range(50):
        axis = unit(rng.normal(size=3))
        u, v = rng.normal(size=3), rng.normal(size=3)
        h = aim(np.zeros((1, 3)), axis[None], u[None, None], v[None, None])[0]
        q = dq.rotation_between(dq.project_to_plane(u, axis), dq.project_to_plane(v, axis))
        angle = dq.angle_about_axis(q, axis)
        assert np.angle(h**2) == pytest.approx(angle, abs=1e-9)


def test_aim_degenerate_points_give_the_identity():
    """Points on the axis (zero-length line vectors) carry no information: no turn, no NaN."""
    axis = np.array([[0.0, 0.0, 1.0]])
    on_axis = np.array([[[0.0, 0.0, 0.3], [0.0, 0.0, -1.0]]])
    h = aim(np.zeros((1, 3)), axis, on_axis, on_axis[:, ::-1])
    assert h[0] == 1.0
    # A half turn (antiparallel line vectors) is found, not a division by zero.
    h = aim(np.zeros((1, 3)), axis, np.array([[[1.0, 0, 0]]]), np.array([[[-1.0, 0, 0]]]))
    assert abs(np.angle(h[0] ** 2)) == pytest.approx(np.pi)


@settings(max_examples=200, deadline=None)
@given(st.floats(-50, 50), st.floats(-50, 50))
def test_half_angle_is_unit_and_halves(c, s):
    """half_angle(c, s) is a unit pair whose square has the direction of (c, s)."""
    h = half_angle(np.array([c]), np.array([s]))[0]
    assert abs(abs(h) - 1) < 1e-12
    if np.hypot(c, s) > 1e-12:
        assert abs(h**2 - (c + 1j * s) / np.hypot(c, s)) < 1e-9


@pytest.mark.parametrize("name", ["puma560", "ur5", "iiwa7"])
def test_limits_clamp_and_read_back(name):
    """Clamped pairs read back inside the limits, unchanged when already inside; joints of a
    full turn or more read back nearest the start, inside their range."""
    chain = dqfabrik.robots.load(name)
    limits = Limits.of(chain, True)
    rng = np.random.default_rng(2)
    q = rng.uniform(-3 * np.pi, 3 * np.pi, size=(500, chain.dof))
    z = limits.clamp(z_from_angles(q))
    back = limits.angles(z, np.zeros_like(q))
    assert np.all(back >= chain.lower - 1e-9) and np.all(back <= chain.upper + 1e-9)
    inside = rng.uniform(
        np.maximum(chain.lower, -np.pi), np.minimum(chain.upper, np.pi), size=(500, chain.dof)
    )
    again = limits.angles(limits.clamp(z_from_angles(inside)), inside)
    np.testing.assert_allclose(again, inside, atol=1e-9)
    # A clamped angle is the nearest limit (on the circle) to the angle asked for.
    outside = np.where(limits.limited, chain.upper + 0.05, 0.0)
    clamped = limits.angles(limits.clamp(z_from_angles(outside[None])), outside[None])[0]
    np.testing.assert_allclose(clamped[limits.limited], chain.upper[limits.limited], atol=1e-9)
    side = limits.side(limits.clamp(z_from_angles(outside[None])))[0]
    assert np.all(side[limits.limited] == 1)


def test_aim_ignores_rounding_noise_relative_to_the_points():
    """A point off the axis by rounding noise only (1e-16 of its size) carries no information:
    the turn is the identity, not an angle decided by the noise (the absolute 1e-30 rule let
    the last joint of ur5 spin at random in position-only solves)."""
    axis = np.array([[0.0, 0.0, 1.0]])
    src = np.array([[[1e-17, -2e-17, 0.4]]])
    dst = np.array([[[0.3, -0.2, 0.1]]])
    assert aim(np.zeros((1, 3)), axis, src, dst)[0] == 1.0
    # A point really off the axis (1 um at 0.4 m) still gives its angle.
    src = np.array([[[1e-6, 0.0, 0.4]]])
    h = aim(np.zeros((1, 3)), axis, src, dst)[0]
    assert np.angle(h**2) == pytest.approx(np.arctan2(-0.2, 0.3), abs=1e-9)


@pytest.mark.parametrize("name", ["ur5", "iiwa7", "puma560"])
def test_last_joint_through_the_tip_keeps_its_angle_in_position_solves(name):
    """The last joint's axis passes through the tip: a position-only CCD attempt never turns it
    (rounding noise used to), so its angle stays the start's (a restart draws a new one)."""
    chain = dqfabrik.robots.load(name)
    rng = np.random.default_rng(5)
    q0 = chain.default_q() + 0.1
    kept = 0
    for _ in range(8):
        q = q0 + rng.uniform(-0.5, 0.5, chain.dof)
        res = dqfabrik.solve(chain, chain.fk(q)[:3, 3], method="ccd", q0=q0, refine=False)
        if res.attempts == 1:
            assert res.q[-1] == pytest.approx(q0[-1], abs=1e-12)
            kept += 1
    assert kept >= 4

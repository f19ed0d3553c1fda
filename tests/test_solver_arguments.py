"""Solver arguments are checked by type and range, with messages naming the argument."""

from __future__ import annotations

import numpy as np
import pytest

import dqfabrik
from dqfabrik import DQFabrikError

T = np.array([0.3, 0.2, 0.5])


@pytest.fixture(scope="module")
def chain():
    return dqfabrik.robots.load("ur5")


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"tol": None}, r"tol must be a positive number, got None"),
        ({"tol": "abc"}, r"tol must be a positive number, got 'abc'"),
        ({"tol": -1.0}, r"tol must be a positive number"),
        ({"tol": np.nan}, r"tol must be a positive number"),
        ({"tol": True}, r"tol must be a positive number"),
        ({"orientation_tol": 4.0}, r"orientation_tol must be a number in \(0, 3.14159\]"),
        ({"orientation_tol": 0.0}, r"orientation_tol must be a number in \(0"),
        ({"orientation_tol": None}, r"orientation_tol must be"),
        ({"max_iter": np.inf}, r"max_iter must be an integer, got inf"),
        ({"max_iter": 2.7}, r"max_iter must be an integer, got 2.7"),
        ({"max_iter": "10"}, r"max_iter must be an integer"),
        ({"max_iter": -5}, r"max_iter must be an integer in \[0"),
        ({"seed": "abc"}, r"seed must be an integer, got 'abc'"),
        ({"seed": 1.5}, r"seed must be an integer"),
        ({"seed": -1}, r"seed must be an integer in \[0"),
        ({"method": None}, r"method must be one of"),
        ({"method": ["fabrik"]}, r"method must be one of"),
        ({"limits": "no"}, r"limits must be True or False, got 'no'"),
        ({"refine": None}, r"refine must be True or False"),
        ({"trace": 2}, r"trace must be True, False, .stage. or .joint., got 2"),
        ({"q0": np.zeros(6) + 0j}, r"q0 must be an array of real numbers"),
    ],
)
def test_bad_arguments_name_the_argument(chain, kwargs, match):
    with pytest.raises(DQFabrikError, match=match):
        dqfabrik.solve(chain, T, **kwargs)
    if "trace" not in kwargs:
        batch_kwargs = dict(kwargs)
        if "q0" in batch_kwargs:
            batch_kwargs["q0"] = np.zeros((2, 6)) + 0j
        with pytest.raises(DQFabrikError, match=match):
            dqfabrik.solve_batch(chain, np.tile(T, (2, 1)), **batch_kwargs)


@pytest.mark.parametrize(
    "target, match",
    [
        ({"x": 1.0}, r"target must be an array of real numbers, got dict"),
        (
            np.array([0.3, 0.2, 0.5]) + 1e-3j,
            r"target must be an array of real numbers, got dtype complex",
        ),
        (["a", "b", "c"], r"target must be an array of real numbers, got dtype <U1"),
        (None, r"target must be an array of real numbers, got NoneType"),
        (np.array([1e155, 0.0, 0.0]), r"1e\+155 m from the base is refused"),
        (np.array([2e6, 0.0, 0.0]), r"within 1e\+06 m"),
    ],
)
def test_bad_targets_name_the_target(chain, target, match):
    with pytest.raises(DQFabrikError, match=match):
        dqfabrik.solve(chain, target)


def test_far_pose_targets_are_refused_in_every_form(chain):
    pose = np.eye(4)
    pose[:3, 3] = [0.0, 3e6, 0.0]
    with pytest.raises(DQFabrikError, match="refused"):
        dqfabrik.solve(chain, pose)
    with pytest.raises(DQFabrikError, match="refused"):
        dqfabrik.solve(chain, dqfabrik.dq.from_matrix(pose))
    with pytest.raises(DQFabrikError, match="targets: a target"):
        dqfabrik.solve_batch(chain, pose[None])


def test_good_arguments_of_other_numeric_types_are_accepted(chain):
    """numpy scalars and ints are fine; a target just inside 1e6 m ends cleanly."""
    res = dqfabrik.solve(
        chain, T, tol=np.float32(1e-3), max_iter=np.int64(50), seed=np.uint64(7), limits=1
    )
    assert np.isfinite(res.position_error)
    res = dqfabrik.solve(chain, np.array([9e5, 0.0, 0.0]), orientation_tol=np.pi)
    assert not res.converged and np.isfinite(res.position_error)

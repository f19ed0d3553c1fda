"""The joint-level trace (``trace="joint"``): one row per single joint's turn."""

from __future__ import annotations

import numpy as np
import pytest

import dqfabrik
from dqfabrik import DQFabrikError, dq
from dqfabrik.kernel.tables import wrist_joints
from tests.helpers import joint_samples

SETTINGS = {
    "default": {},
    "paper": {"refine": False, "fold_orientation": False},
}
CASES = [
    ("scara", "position"),
    ("puma560", "pose"),
    ("iiwa7", "pose"),
    ("kuka_kr_z5", "position"),
]


def _target(name: str, kind: str, seed: int = 4):
    chain = dqfabrik.robots.load(name)
    q = joint_samples(chain, np.random.default_rng(seed), 1)[0]
    pose = chain.fk(q)
    return chain, (pose[:3, 3] if kind == "position" else pose)


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def _runs(tr) -> list[tuple[int, int]]:
    """``(first, last)`` row of each run of consecutive rows with one iteration and stage."""
    out, first = [], 0
    for k in range(1, len(tr) + 1):
        if k == len(tr) or (tr.iteration[k], tr.stage[k]) != (tr.iteration[k - 1], tr.stage[k - 1]):
            out.append((first, k - 1))
            first = k
    return out


def _solve_both(name, kind, method, setting):
    chain, target = _target(name, kind)
    opts = SETTINGS[setting]
    stage = dqfabrik.solve(chain, target, method=method, trace=True, **opts)
    joint = dqfabrik.solve(chain, target, method=method, trace="joint", **opts)
    return chain, target, stage, joint


@pytest.mark.parametrize("setting", list(SETTINGS))
@pytest.mark.parametrize("method", ["fabrik", "ccd"])
@pytest.mark.parametrize("name,kind", CASES)
def test_joint_trace_ends_in_the_same_answer(name, kind, method, setting):
    """trace="joint" gives the same q, iterations, attempts and answer row as trace=True, and
    the last row of each of its stages is that stage's row of trace=True."""
    chain, _, stage, joint = _solve_both(name, kind, method, setting)
    assert joint.iterations == stage.iterations and joint.attempts == stage.attempts
    assert joint.converged == stage.converged
    np.testing.assert_array_equal(joint.q, stage.q)
    jt, st = joint.trace, stage.trace
    np.testing.assert_array_equal(jt.q[jt.answer], st.q[st.answer])
    assert jt.iteration[jt.answer] == st.iteration[st.answer]
    # Paper-only FABRIK runs one pass per direction of rotation, so a stage name can recur
    # within an iteration; the runs of the joint trace line up with the stage rows one to one.
    lasts = [last for _, last in _runs(jt)]
    stage_runs = [last for _, last in _runs(st)]
    assert len(stage_runs) <= len(lasts)
    # Every stage row appears, in order, as the last row of a run of the joint trace.
    k = 0
    for i in range(len(st)):
        while not (
            jt.stage[lasts[k]] == st.stage[i]
            and jt.iteration[lasts[k]] == st.iteration[i]
            and np.allclose(jt.frames[lasts[k]], st.frames[i], atol=1e-12)
        ):
            k += 1
        k += 1
    assert len(jt) > len(st) or method == "ccd" and chain.dof == 1


@pytest.mark.parametrize("method", ["fabrik", "ccd"])
@pytest.mark.parametrize("name,kind", CASES)
def test_one_row_per_joint_in_stage_order(name, kind, method):
    """Each CCD sweep is one row per joint, last joint first; each FABRIK forward stage opens
    with the chain put on the target (joint -1) and turns its joints last to first; each
    backward stage opens with the base back in place (joint -1) and turns them first to last;
    Algorithm 2 turns the wrist joints."""
    chain, _, _, joint = _solve_both(name, kind, method, "paper")
    tr = joint.trace
    n = chain.dof
    for first, last in _runs(tr):
        s, js = str(tr.stage[first]), tr.joint[first : last + 1].tolist()
        if s in ("start", "restart", "refine"):
            assert js == [-1] * len(js)
        elif s == "sweep":
            assert js == list(range(n - 1, -1, -1))
        elif s.startswith(("forward", "backward")):
            # one run per pass (paper FABRIK: one per direction of rotation); each pass
            # opens with a joint -1 row
            cuts = [i for i, j in enumerate(js) if j == -1] + [len(js)]
            assert cuts[0] == 0
            for a, b in zip(cuts[:-1], cuts[1:]):
                part = js[a + 1 : b]
                want = sorted(part, reverse=s.startswith("forward"))
                assert part == want and len(part) >= 1
        elif s == "orientation":
            assert js == wrist_joints(chain)
        else:
            raise AssertionError(f"unexpected stage {s}")
    # every joint turns at least once per iteration in the position passes (no joint skipped)
    rows = tr.joint >= 0
    assert set(tr.joint[rows].tolist()) == set(range(n))


@pytest.mark.parametrize("setting", list(SETTINGS))
@pytest.mark.parametrize("method", ["fabrik", "ccd"])
@pytest.mark.parametrize("name,kind", CASES)
def test_exactly_that_joint_moved(name, kind, method, setting):
    """Between consecutive configuration rows only the row's joint changes, by its ``turn``;
    in a forward stage the frames from the joint to the tip stay put and the part above it
    moves rigidly, turned by the joint's ``turn``."""
    chain, _, _, joint = _solve_both(name, kind, method, setting)
    tr = joint.trace
    config = ~np.isnan(tr.q).any(axis=1)
    checked = 0
    for k in range(1, len(tr)):
        j = int(tr.joint[k])
        if j < 0:
            assert np.isnan(tr.turn[k]) and np.all(np.isnan(tr.aim[k]))
            continue
        assert np.isfinite(tr.turn[k]) and np.all(np.isfinite(tr.aim[k]))
        if config[k] and config[k - 1]:
            dq_ = _wrap(tr.q[k] - tr.q[k - 1])
            others = np.delete(dq_, j)
            assert np.all(np.abs(others) < 1e-9)
            assert dq_[j] == pytest.approx(tr.turn[k], abs=1e-9)
            checked += 1
        elif not config[k] and not config[k - 1]:
            old, new = tr.frames[k - 1], tr.frames[k]
            same = np.minimum(
                np.abs(old[j:] - new[j:]).max(axis=-1), np.abs(old[j:] + new[j:]).max(axis=-1)
            )
            assert np.all(same < 1e-9)
            # the part above turned rigidly: relative poses among frames 0..j-1 and the base
            up_old = np.concatenate([tr.base[k - 1][None], old[:j]])
            up_new = np.concatenate([tr.base[k][None], new[:j]])
            rel_old = dq.mul(dq.conj(up_old[0]), up_old)
            rel_new = dq.mul(dq.conj(up_new[0]), up_new)
            gap = np.minimum(
                np.abs(rel_old - rel_new).max(axis=-1), np.abs(rel_old + rel_new).max(axis=-1)
            )
            assert np.all(gap < 1e-9)
            swing = dq.qmul(up_new[0, :4], dq.qconj(up_old[0, :4]))
            angle = 2 * np.arctan2(np.linalg.norm(swing[1:]), abs(swing[0]))
            assert angle == pytest.approx(abs(tr.turn[k]), abs=1e-7)
            checked += 1
    assert checked > 0


def test_ccd_aims_the_tip_at_the_target():
    """CCD without orientation: each row aims the tip (where it was before the turn) at the
    target."""
    chain, target = _target("kuka_kr_z5", "position")
    tr = dqfabrik.solve(chain, target, method="ccd", trace="joint", refine=False).trace
    rows = np.flatnonzero(tr.joint >= 0)
    np.testing.assert_allclose(tr.aim[rows, 1], np.broadcast_to(target, (len(rows), 3)))
    np.testing.assert_allclose(tr.aim[rows, 0], dq.translation(tr.frames[rows - 1, -1]), atol=1e-9)


def test_fabrik_backward_aims_the_neighbour_where_the_forward_stage_put_it():
    """SCARA backward stage: joint j aims joint j+1 (the tip for the last joint), from where it
    was, at where the forward stage left it."""
    chain, target = _target("scara", "position")
    tr = dqfabrik.solve(chain, target, trace="joint", refine=False).trace
    for k in np.flatnonzero((tr.stage == "backward") & (tr.joint >= 0)):
        j = int(tr.joint[k])
        fwd = k
        while tr.stage[fwd] != "forward":
            fwd -= 1
        put = dq.translation(tr.frames[fwd])
        np.testing.assert_allclose(tr.aim[k, 1], put[j + 1], atol=1e-9)
        np.testing.assert_allclose(tr.aim[k, 0], dq.translation(tr.frames[k - 1])[j + 1], atol=1e-9)


def test_stages_open_with_the_tip_on_the_target_and_the_base_back():
    """A forward stage opens with the chain moved so its tip is on the target (eq. 21); a
    backward stage with the base back in place and the forward stage's joint angles (eq. 28)."""
    chain, target = _target("scara", "position")
    tr = dqfabrik.solve(chain, target, trace="joint", refine=False).trace
    opens = np.flatnonzero((tr.stage == "forward") & (tr.joint == -1))
    assert len(opens) == tr.iteration.max()
    tips = dq.translation(tr.frames[opens, -1])
    np.testing.assert_allclose(tips, np.broadcast_to(target, tips.shape), atol=1e-12)
    assert np.all(np.isnan(tr.q[opens]))
    back = np.flatnonzero((tr.stage == "backward") & (tr.joint == -1))
    assert len(back) == len(opens)
    np.testing.assert_array_equal(tr.base[back][:, 0], 1.0)
    # the base-back row is the forward stage's last shape, put back on the base
    shape = dq.mul(dq.conj(tr.base[back - 1])[:, None, :], tr.frames[back - 1])
    np.testing.assert_allclose(np.abs(shape), np.abs(tr.frames[back]), atol=1e-9)


def test_stage_trace_has_the_new_fields_empty():
    """trace=True keeps stage rows; joint is -1, turn and aim NaN everywhere."""
    chain, target = _target("puma560", "pose")
    tr = dqfabrik.solve(chain, target, trace=True).trace
    S = len(tr)
    assert tr.joint.shape == (S,) and tr.turn.shape == (S,) and tr.aim.shape == (S, 2, 3)
    assert np.all(tr.joint == -1) and np.all(np.isnan(tr.turn)) and np.all(np.isnan(tr.aim))
    same = dqfabrik.solve(chain, target, trace="stage").trace
    np.testing.assert_array_equal(same.frames, tr.frames)


def test_bad_trace_mode_is_refused():
    """An unknown trace mode is a DQFabrikError naming the argument."""
    chain, target = _target("scara", "position")
    with pytest.raises(DQFabrikError, match="trace"):
        dqfabrik.solve(chain, target, trace="joints")


def test_readme_joint_trace_example_runs(capsys):
    """The README's joint-by-joint example runs and prints what its comment says."""
    import re

    from tests.helpers import ROOT

    readme = (ROOT / "README.md").read_text()
    block = re.search(r"\*\*Joint by joint\.\*\*.*?```python\n(.*?)```", readme, re.S).group(1)
    exec(compile(block, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "sweep: joint 1 turned +123.7 deg to aim [0.7 0.  0.3] at [0.2 0.3 0.3]" in out

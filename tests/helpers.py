"""Shared test helpers: seeded samplers and pose comparisons."""

from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np

from dqfabrik import dq

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).resolve().parent / "data"


def random_quats(rng: np.random.Generator, shape: tuple[int, ...] = ()) -> np.ndarray:
    """Uniformly random unit quaternions of shape ``shape + (4,)``."""
    q = rng.normal(size=tuple(shape) + (4,))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def random_poses(rng: np.random.Generator, shape: tuple[int, ...] = ()) -> np.ndarray:
    """Random unit DQs of shape ``shape + (8,)``, translations within about 1 m."""
    return dq.from_rt(random_quats(rng, shape), rng.normal(size=tuple(shape) + (3,)))


def assert_dq_close(a: np.ndarray, b: np.ndarray, atol: float = 1e-9) -> None:
    """Assert DQs are the same pose: equal as whole 8-vectors up to one overall sign."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    same = np.max(np.abs(a - b), axis=-1)
    flipped = np.max(np.abs(a + b), axis=-1)
    worst = float(np.max(np.minimum(same, flipped)))
    assert worst <= atol, f"poses differ by {worst:g} (atol {atol:g})"


def joint_samples(chain, rng: np.random.Generator, n: int) -> np.ndarray:
    """``(n, dof)`` joint vectors uniformly inside the limits (continuous: within +-pi)."""
    lo = np.maximum(chain.lower, -np.pi)
    hi = np.minimum(chain.upper, np.pi)
    return rng.uniform(lo, hi, size=(n, chain.dof))


class ReferenceFK:
    """Tip poses by yourdfpy, an FK independent of dqfabrik's, for checking solver claims."""

    def __init__(self, chain, urdf_path) -> None:
        import yourdfpy

        self.chain = chain
        self.urdf = yourdfpy.URDF.load(str(urdf_path), load_meshes=False)
        names = self.urdf.actuated_joint_names
        self._index = [names.index(n) for n in chain.joint_names]
        self._cfg = np.zeros(len(names))

    def tip(self, q: np.ndarray) -> np.ndarray:
        """``(4, 4)`` tip pose in the base frame for one joint vector."""
        cfg = self._cfg.copy()
        cfg[self._index] = q
        self.urdf.update_cfg(cfg)
        return self.urdf.get_transform(
            frame_to=self.chain.tip_link, frame_from=self.chain.base_link
        )

    def errors(self, qs: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position (m) and orientation (rad) errors of ``qs (N, dof)`` against ``(N, 4, 4)``
        or ``(N, 3)`` targets; orientation error is 0 for position targets."""
        pos, ori = [], []
        for q, t in zip(qs, targets):
            T = self.tip(q)
            if t.shape == (3,):
                pos.append(np.linalg.norm(T[:3, 3] - t))
                ori.append(0.0)
                continue
            pos.append(np.linalg.norm(T[:3, 3] - t[:3, 3]))
            cos = (np.trace(T[:3, :3].T @ t[:3, :3]) - 1) / 2
            ori.append(np.arccos(np.clip(cos, -1, 1)))
        return np.array(pos), np.array(ori)


@contextlib.contextmanager
def live_session(robot: str | None = None):
    """A session without threads (its jobs wait for ``drain()``) on a viser server bound to
    127.0.0.1, on the shipped robot ``robot`` (default: the app's first); closed after."""
    import viser

    from app.robot import shipped_specs
    from app.session import Session

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    specs = shipped_specs()
    spec = specs[0] if robot is None else next(s for s in specs if s.label == robot)
    session = Session(server, specs, spec, threaded=False)
    try:
        assert session.wait_ready()
        yield session
    finally:
        session.close()
        server.stop()


def three_joints(tip: str = "tool") -> str:
    """URDF joints of a 3-joint test arm (m, rad): ``base`` -z-> ``upper`` -y-> ``fore`` -y->
    ``tip``, 0.1, 0.4 and 0.3 m apart; the links are the caller's."""
    return f"""  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="j3" type="revolute"><parent link="fore"/><child link="{tip}"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
"""

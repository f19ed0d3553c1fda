"""What the solvers return: a frozen result per solve, a batch of results, and a trace."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["BatchResult", "IKResult", "Trace"]


@dataclass(frozen=True)
class Trace:
    """Every step of one solve, as stacked arrays with one row per step (``S`` rows).

    Attributes:
        frames: ``(S, dof + 1, 8)`` unit DQs of every joint frame and the tip in the base frame
            after the step. After a FABRIK forward stage the chain hangs from the target and its
            base has left its place: draw those rows as a skeleton.
        base: ``(S, 8)`` the base frame's pose in the (fixed) base frame: the identity, except
            after a forward stage, where the hanging chain has carried it away.
        iteration: ``(S,)`` the iteration the step belongs to (0 for the start), counted over
            all attempts.
        stage: ``(S,)`` strings: ``"start"``; FABRIK's ``"forward"``, ``"backward"`` and
            ``"orientation"`` (the paper's Algorithm 1 and 2), or ``"forward-pose"`` and
            ``"backward-pose"`` when the target's frame is carried through both stages
            (``fold_orientation``, beyond the paper); CCD's ``"sweep"``; a Jacobian method's
            ``"step"``; ``"refine"`` (the
            optional polish, beyond the paper); ``"restart"`` (a new attempt's start). A
            ``trace="joint"`` trace has the same names, one row per joint turn inside a stage.
        attempt: ``(S,)`` which attempt (0 = from ``q0``, then seeded restarts).
        position_error: ``(S,)`` distance from tip to target (m).
        orientation_error: ``(S,)`` angle between tip and target orientation (rad); 0 when
            orientation is not controlled.
        q: ``(S, dof)`` joint angles (rad), NaN rows where the step is not a configuration (a
            forward stage, whose base has moved).
        answer: the row that holds the answer (the best configuration over all attempts); the
            last row when the solve converged.
        joint: ``(S,)`` int, with ``trace="joint"`` the joint whose turn the row is (0-based,
            ``chain.joint_names[joint]``); -1 for rows that are no single joint's turn (start,
            restart, refine, the row that opens each FABRIK forward stage (eq. 21: the chain
            moved so its tip is on the target) and each backward stage (eq. 28: the base back
            in its place, with the forward stage's joint angles), and every row of a
            ``trace=True`` trace).
        turn: ``(S,)`` how far that joint's angle changed in the row (rad, in [-pi, pi],
            after its limit clamp), NaN where ``joint`` is -1. In a forward stage the joint
            turns the part of the chain above it (toward the base); elsewhere the part below.
        aim: ``(S, 2, 3)`` in the base frame: the point the joint turned (where it was before
            the turn) and where it aimed it. CCD: the tip (or, when the tip lies on the joint's
            axis, a point of the tip's frame) and the target's. FABRIK forward: the joint's
            upper neighbour's origin and where it was before the stage; backward: the lower
            neighbour's origin and where the forward stage put it; when the neighbour lies on
            the joint's axis, the next point along that is off it. Orientation (Algorithm 2):
            the point at the end of one of the tip's frame axes (the one farthest from the
            joint's axis first) and where the target frame's axis would put it. The turn is the
            least-squares aim over all the points the joint carries, so it aims this point
            exactly only when it is the one point (CCD without orientation). NaN where
            ``joint`` is -1.
        damping: ``(S,)`` the damping (m) a damped least-squares row used (``"refine"``
            rows, and the ``"dls"`` method's ``"step"`` rows), NaN elsewhere.
    """

    frames: np.ndarray
    base: np.ndarray
    iteration: np.ndarray
    stage: np.ndarray
    attempt: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    q: np.ndarray
    answer: int
    joint: np.ndarray | None = None
    turn: np.ndarray | None = None
    aim: np.ndarray | None = None
    damping: np.ndarray | None = None

    def __post_init__(self) -> None:
        # A trace built without the joint-level fields (a stage trace) gets them empty.
        n = len(self)
        if self.joint is None:
            object.__setattr__(self, "joint", np.full(n, -1, dtype=np.int64))
        if self.turn is None:
            object.__setattr__(self, "turn", np.full(n, np.nan))
        if self.aim is None:
            object.__setattr__(self, "aim", np.full((n, 2, 3), np.nan))
        if self.damping is None:
            object.__setattr__(self, "damping", np.full(n, np.nan))

    def __len__(self) -> int:
        return int(self.iteration.shape[0])


@dataclass(frozen=True)
class IKResult:
    """The outcome of one solve.

    Attributes:
        q: ``(dof,)`` joint angles (rad), inside the limits when limits were on.
        converged: whether both tolerances were met.
        iterations: iterations used over all attempts (a FABRIK forward + backward pass, a CCD
            sweep, or a refine step each count one); 0 if the start already met the target.
        position_error: final tip-to-target distance (m).
        orientation_error: final angle between tip and target orientation (rad), reported even
            when orientation is not controlled; 0 for position-only targets.
        attempts: how many starts were tried (1 = only ``q0``).
        limited: ``(dof,)`` bool, joints that ended on a limit.
        trace: every step of every attempt, from the start to the last iteration (its
            ``answer`` row holds the answer), or ``None``.
        compiled: whether the compiled kernel answered (else the same code as plain Python,
            with the same answer).
    """

    q: np.ndarray
    converged: bool
    iterations: int
    position_error: float
    orientation_error: float
    attempts: int
    limited: np.ndarray
    trace: Trace | None = field(default=None, repr=False)
    compiled: bool = False


@dataclass(frozen=True)
class BatchResult:
    """The outcome of ``N`` solves: the fields of :class:`IKResult` with a leading ``N``."""

    q: np.ndarray
    converged: np.ndarray
    iterations: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    attempts: np.ndarray
    limited: np.ndarray
    compiled: bool = False

    def __len__(self) -> int:
        return int(self.q.shape[0])

    def __getitem__(self, i: int) -> IKResult:
        return IKResult(
            q=self.q[i],
            converged=bool(self.converged[i]),
            iterations=int(self.iterations[i]),
            position_error=float(self.position_error[i]),
            orientation_error=float(self.orientation_error[i]),
            attempts=int(self.attempts[i]),
            limited=self.limited[i],
            compiled=self.compiled,
        )

"""``solve`` and ``solve_batch``: one driver for both methods, vectorised over targets.

A single solve is a batch of one. Every target carries its own state (iterations, attempt,
stall counter, refine damping); each loop step advances the targets still running with numpy
over the batch, and targets leave the batch when they converge or run out of budget. This
numpy code is the reference; once compiled, :mod:`dqfabrik._jit` does the same per target in
plain loops (:mod:`dqfabrik._fast` dispatches; ``tests/test_jit.py`` checks the two agree).

Stopping and restarting (gaps the paper leaves open):

* A target already within tolerance gets 0 iterations.
* The score of an iteration is the larger of position error over ``tol`` and orientation
  error over ``orientation_tol``; 1 or less has converged.
* With ``refine`` on, the refine stage takes over an attempt once the score is under
  ``REFINE_NEAR``, or after ``SLOW_PATIENCE`` iterations that each kept more than
  ``SLOW_RATIO`` of it (one joint at a time closes the last part of an error slowly), or when
  the attempt stalls.
* Stalls and unreachable targets: an attempt (or its refine phase) that has not improved its
  best score by 1% for ``PATIENCE`` iterations has stalled; the target then restarts from a
  random configuration inside the limits, as TRAC-IK does, drawn from ``seed`` and the target
  alone (:mod:`dqfabrik._random`: a batch gives each target its own ``solve``'s answer), up to
  ``MAX_ATTEMPTS`` and the iteration budget. A target farther from the first joint than the
  summed link lengths gets one attempt only. The answer is the best configuration over all
  attempts, so an unreachable target ends as close as the arm got, with finite errors and
  ``converged=False``.
* Near the base and at full stretch (singular configurations) the one-joint-at-a-time aims
  degrade but never divide by zero (see :func:`~dqfabrik._kernels.aim`), the refine stage's
  damping keeps its steps bounded there, and the stall rule ends what does not progress.
"""

from __future__ import annotations

import numbers
import weakref
from dataclasses import dataclass, field, replace

import numpy as np

from . import _fast, dq
from ._context import Context
from ._kernels import half_sine_to_angle, pose_errors, z_from_angles
from ._random import target_keys, uniforms
from .ccd import CCD_AIMS, CCD_ORDERS, ccd_iteration
from .chain import Chain
from .errors import DQFabrikError
from .fabrik import fabrik_iteration
from .refine import dls_step
from .result import BatchResult, IKResult, Trace

__all__ = ["solve", "solve_batch"]

METHODS = ("fabrik", "ccd")
DEFAULT_MAX_ITER = {"fabrik": 300, "ccd": 300}
PATIENCE = 8  # iterations without a 1% gain before an attempt (or its refine) has stalled
SLOW_RATIO = 0.8  # an iteration that keeps more than this of the error is slow
SLOW_PATIENCE = 2  # slow iterations in a row before refine takes over
REFINE_NEAR = 20.0  # refine takes over within this many tolerances of the target
REFINE_DAMPING = 0.05  # initial Levenberg-Marquardt damping (m)
MAX_ATTEMPTS = 25
_IDENTITY = dq.identity()
_NO_AIM = np.full((2, 3), np.nan)
TRACE_MODES = (False, True, "stage", "joint")


# ------------------------------------------------------------------------------- input


MAX_DISTANCE = 1e6  # m: targets farther from the base are refused (far beyond any arm)
_KINDS = "iuf"  # numpy dtype kinds a target or q0 may have: integers and reals


def _parse_targets(targets: np.ndarray, batch: bool) -> tuple[np.ndarray, bool, np.ndarray]:
    """Targets as unit DQs ``(N, 8)``, whether they carry an orientation, and the targets as
    given, as float64 rows ``(N, m)`` (``m`` = 3, 8 or 16; they key the restarts)."""
    what = "targets" if batch else "target"
    try:
        arr = np.asarray(targets)
    except Exception as exc:  # ragged nested sequences and the like
        raise DQFabrikError(f"{what} must be an array of real numbers ({exc})") from None
    if arr.dtype.kind not in _KINDS:
        got = type(targets).__name__ if arr.dtype.kind == "O" else f"dtype {arr.dtype}"
        raise DQFabrikError(f"{what} must be an array of real numbers, got {got}")
    arr = arr.astype(float, copy=False)
    if batch:
        ok = (arr.ndim == 2 and arr.shape[1] in (3, 8)) or (
            arr.ndim == 3 and arr.shape[1:] == (4, 4)
        )
        expected = "(N, 4, 4), (N, 8) or (N, 3)"
    else:
        ok = arr.shape in ((4, 4), (8,), (3,))
        expected = "(4, 4), (8,) or (3,)"
    if not ok:
        raise DQFabrikError(f"{what} must have shape {expected}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise DQFabrikError(f"{what} of shape {arr.shape} contains NaN or inf")
    if not batch:
        arr = arr[None]
    raw = arr.reshape(len(arr), -1)
    if arr.shape[1:] == (4, 4):
        rot = arr[:, :3, :3]
        err = np.abs(rot @ rot.transpose(0, 2, 1) - np.eye(3)).max(axis=(1, 2))
        det = np.linalg.det(rot)
        bad = (err > 1e-6) | (det < 0) | (np.abs(arr[:, 3] - [0, 0, 0, 1]).max(axis=1) > 1e-9)
        if np.any(bad):
            raise DQFabrikError(
                f"{what}: a (4, 4) target must be a rigid transform (orthonormal rotation, "
                f"last row 0 0 0 1); {int(bad.sum())} of {len(arr)} are not"
            )
        return _near(dq.from_matrix(arr), what), True, raw
    if arr.shape[1] == 8:
        norm = np.linalg.norm(arr[:, :4], axis=1)
        dot = np.sum(arr[:, :4] * arr[:, 4:], axis=1)
        bad = (np.abs(norm - 1) > 1e-6) | (np.abs(dot) > 1e-6)
        if np.any(bad):
            raise DQFabrikError(
                f"{what}: an (8,) target must be a unit dual quaternion (|q_r| = 1, "
                f"q_r . q_d = 0); {int(bad.sum())} of {len(arr)} are not"
            )
        return _near(dq.normalize(arr), what), True, raw
    return _near(dq.from_translation(arr), what), False, raw


def _near(tgt: np.ndarray, what: str) -> np.ndarray:
    """``tgt`` if every target lies within ``MAX_DISTANCE`` of the base (per coordinate)."""
    far = float(np.abs(dq.translation(tgt)).max())
    if far > MAX_DISTANCE:
        raise DQFabrikError(
            f"{what}: a target {far:.3g} m from the base is refused; targets must lie within "
            f"{MAX_DISTANCE:.0e} m of it"
        )
    return tgt


def _parse_q0(chain: Chain, q0: np.ndarray | None, n: int, limits: bool) -> np.ndarray:
    if q0 is None:
        return np.broadcast_to(chain.default_q(), (n, chain.dof)).copy()
    kind = np.asarray(q0).dtype.kind
    if kind not in _KINDS:
        raise DQFabrikError(
            f"q0 must be an array of real numbers (rad), got {np.asarray(q0).dtype}"
        )
    q = chain.check_q(q0, "q0")
    if q.ndim == 1:
        q = np.broadcast_to(q, (n, chain.dof))
    if q.shape != (n, chain.dof):
        raise DQFabrikError(
            f"q0 must have shape ({chain.dof},) or ({n}, {chain.dof}), got shape {q.shape}"
        )
    if limits:
        outside = (q < chain.lower - 1e-9) | (q > chain.upper + 1e-9)
        if np.any(outside):
            j = int(np.argwhere(outside)[0, 1])
            raise DQFabrikError(
                f"q0 is outside the joint limits at joint '{chain.joint_names[j]}' "
                f"([{chain.lower[j]:.4g}, {chain.upper[j]:.4g}] rad); clip it with chain.clip(q0) "
                "or pass limits=False"
            )
    return np.array(q, dtype=float)


# ------------------------------------------------------------------------------ driver


@dataclass
class _TraceRows:
    """Trace rows of a single solve, collected as lists and stacked at the end."""

    joints: bool = False  # trace="joint": one row per joint turn instead of per stage
    frames: list = field(default_factory=list)
    iteration: list = field(default_factory=list)
    stage: list = field(default_factory=list)
    attempt: list = field(default_factory=list)
    z: list = field(default_factory=list)
    base: list = field(default_factory=list)
    joint: list = field(default_factory=list)
    turn: list = field(default_factory=list)  # half-angle pairs of the joint's turn, or NaN
    aim: list = field(default_factory=list)
    answer: int = 0  # the row that holds the answer (the best configuration over all attempts)

    def add(
        self,
        stage: str,
        fr: np.ndarray,
        zz: np.ndarray | None,
        base: np.ndarray | None = None,
        *,
        it: int,
        att: int,
        joint: int = -1,
        turn: np.ndarray | None = None,
        aim: np.ndarray | None = None,
    ) -> None:
        """Append a row: frames ``(1, dof + 1, 8)``, pairs ``(1, dof)`` or None, the base pose
        ``(1, 8)`` if it has moved, and for a joint's turn its index, pair ``(1,)`` and aimed
        points ``(1, 2, 3)`` (errors come for all kept rows at once, at the end)."""
        self.frames.append(fr[0].copy())
        self.base.append(_IDENTITY if base is None else base[0].copy())
        self.iteration.append(it)
        self.stage.append(stage)
        self.attempt.append(att)
        self.z.append(None if zz is None else zz[0].copy())
        self.joint.append(int(joint))
        self.turn.append(np.nan if turn is None else complex(turn[0]))
        self.aim.append(_NO_AIM if aim is None else aim[0].copy())

    def recorder(self, it: int, att: int) -> _RowRecorder:
        """The :class:`~dqfabrik._context.Recorder` the stages of one iteration write to."""
        return _RowRecorder(self, it, att)

    def mark_answer(self) -> None:
        """The answer is the current (last) row."""
        self.answer = len(self.stage) - 1


@dataclass(frozen=True)
class _RowRecorder:
    """Stage rows (``trace=True``) or joint rows (``trace="joint"``) of one iteration."""

    rows: _TraceRows
    it: int
    att: int

    @property
    def joints(self) -> bool:
        return self.rows.joints

    def __call__(
        self, stage: str, fr: np.ndarray, zz: np.ndarray | None, base: np.ndarray | None = None
    ) -> None:
        if not self.rows.joints:
            self.rows.add(stage, fr, zz, base, it=self.it, att=self.att)

    def joint(
        self,
        stage: str,
        fr: np.ndarray,
        zz: np.ndarray | None,
        base: np.ndarray | None = None,
        *,
        joint: int,
        turn: np.ndarray | None = None,
        aim: np.ndarray | None = None,
    ) -> None:
        self.rows.add(
            stage, fr, zz, base, it=self.it, att=self.att, joint=joint, turn=turn, aim=aim
        )


@dataclass
class _State:
    """Per-target solver state, all arrays with a leading ``N``."""

    z: np.ndarray  # current half-angle pairs (N, dof)
    best_z: np.ndarray  # the answer so far, over all attempts
    best_score: np.ndarray
    attempt_best: np.ndarray  # best score of the current attempt (or of its refine phase)
    prev_score: np.ndarray  # score after the previous iteration
    stall: np.ndarray  # iterations without a 1% gain on attempt_best
    slow: np.ndarray  # consecutive iterations that gained less than 5%
    refining: np.ndarray  # bool: in the refine stage
    lam: np.ndarray  # refine damping (m)
    iters: np.ndarray
    attempts: np.ndarray
    done: np.ndarray


def _run(
    ctx: Context,
    method: str,
    targets: np.ndarray,
    q0: np.ndarray,
    max_iter: int,
    keys: np.ndarray,
    trace: bool | str,
    has_orientation: bool,
) -> tuple[BatchResult, Trace | None]:
    """Solve every target; ``keys (N,)`` seed each target's restarts (see :mod:`._random`);
    ``has_orientation`` False (position targets) reports orientation errors as 0."""
    chain = ctx.chain
    n_targets = len(targets)
    iterate = fabrik_iteration if method == "fabrik" else ccd_iteration
    sample_lo = np.where(np.isfinite(chain.lower), chain.lower, -np.pi)
    sample_hi = np.where(np.isfinite(chain.upper), chain.upper, np.pi)

    def score(frames: np.ndarray, tgt: np.ndarray) -> np.ndarray:
        p, s = pose_errors(frames[:, -1], tgt)
        out = p / ctx.tol
        if ctx.orientation:
            out = np.maximum(out, s / ctx.half_sin_tol)
        return out

    z = ctx.limits.clamp(z_from_angles(q0))
    frames = ctx.frames(z)
    sc = score(frames, targets)
    st = _State(
        z=z,
        best_z=z.copy(),
        best_score=sc.copy(),
        attempt_best=sc.copy(),
        prev_score=sc.copy(),
        stall=np.zeros(n_targets, dtype=np.int64),
        slow=np.zeros(n_targets, dtype=np.int64),
        refining=np.zeros(n_targets, dtype=bool),
        lam=np.full(n_targets, REFINE_DAMPING),
        iters=np.zeros(n_targets, dtype=np.int64),
        attempts=np.ones(n_targets, dtype=np.int64),
        done=sc <= 1.0,
    )
    # Gap in the paper (unreachable targets): a target farther from the first joint than the
    # sum of the link lengths is out of reach for every configuration. It gets one attempt
    # (the arm stretches toward it) instead of restarts that cannot help.
    shoulder = dq.translation(chain.offsets[0])
    far = np.linalg.norm(dq.translation(targets) - shoulder, axis=-1) > chain.reach + ctx.tol
    max_attempts = np.where(far, 1, MAX_ATTEMPTS)
    rows = _TraceRows(joints=trace == "joint") if trace else None
    if trace:
        rows.add("start", frames, z, it=0, att=0)

    while True:
        active = np.flatnonzero(~st.done & (st.iters < max_iter))
        if active.size == 0:
            break
        it_now, att_now = int(st.iters[active[0]]) + 1, int(st.attempts[active[0]]) - 1
        new_frames = np.empty((active.size, chain.dof + 1, 8))
        main = active[~st.refining[active]]
        polish = active[st.refining[active]]
        if main.size:
            zm = st.z[main]
            rec = rows.recorder(it_now, att_now) if trace else None
            new_frames[~st.refining[active]] = iterate(ctx, zm, targets[main], rec)
            st.z[main] = zm
        if polish.size:
            zp, fp, st.lam[polish] = dls_step(ctx, st.z[polish], targets[polish], st.lam[polish])
            st.z[polish] = zp
            new_frames[st.refining[active]] = fp
            if trace:
                rows.add("refine", fp, zp, it=it_now, att=att_now)
        st.iters[active] += 1
        better = _bookkeep(st, active, score(new_frames, targets[active]), ctx.refine)
        if trace and better[0]:
            rows.mark_answer()

        # Restart the attempts that stalled for good (refine, if on, has had its turn).
        stalled = active[(st.stall[active] >= PATIENCE) & ~st.done[active]]
        if stalled.size:
            fresh_start = stalled[
                (st.attempts[stalled] < max_attempts[stalled]) & (st.iters[stalled] < max_iter)
            ]
            st.done[np.setdiff1d(stalled, fresh_start)] = True
            if fresh_start.size:
                u = uniforms(keys[fresh_start], st.attempts[fresh_start] * chain.dof, chain.dof)
                q_new = sample_lo + (sample_hi - sample_lo) * u
                st.z[fresh_start] = ctx.limits.clamp(z_from_angles(q_new))
                fr = ctx.frames(st.z[fresh_start])
                sc_new = score(fr, targets[fresh_start])
                st.attempts[fresh_start] += 1
                st.refining[fresh_start] = False
                st.stall[fresh_start] = 0
                st.slow[fresh_start] = 0
                st.attempt_best[fresh_start] = sc_new
                st.prev_score[fresh_start] = sc_new
                if trace:
                    rows.add(
                        "restart",
                        fr,
                        st.z[fresh_start],
                        it=int(st.iters[0]),
                        att=int(st.attempts[0]) - 1,
                    )

    q = ctx.limits.angles(st.best_z, q0)
    frames = ctx.frames(st.best_z)
    pos, half_sin = pose_errors(frames[:, -1], targets)
    result = BatchResult(
        q=q,
        converged=score(frames, targets) <= 1.0,
        iterations=st.iters,
        position_error=pos,
        orientation_error=half_sine_to_angle(half_sin) * has_orientation,
        attempts=st.attempts,
        limited=ctx.limits.at_limit(st.best_z),
    )
    tr = _finish_trace(ctx, rows, targets[0], q0[0], has_orientation) if trace else None
    return result, tr


def _bookkeep(st: _State, active: np.ndarray, sc: np.ndarray, refine: bool) -> np.ndarray:
    """Update the answer, convergence, stall counters and the switch to refine; returns which
    of ``active`` improved on their answer."""
    better = sc < st.best_score[active]
    st.best_score[active] = np.where(better, sc, st.best_score[active])
    st.best_z[active[better]] = st.z[active[better]]
    st.done[active] = sc <= 1.0
    improved = sc < 0.99 * st.attempt_best[active]
    st.attempt_best[active] = np.minimum(st.attempt_best[active], sc)
    st.stall[active] = np.where(improved, 0, st.stall[active] + 1)
    st.slow[active] = np.where(sc > SLOW_RATIO * st.prev_score[active], st.slow[active] + 1, 0)
    st.prev_score[active] = sc
    if refine:
        # Hand over to refine once the main method is close or slowing down (it closes the
        # last part of the error by a constant factor per iteration), or has stalled.
        main = ~st.refining[active] & ~st.done[active]
        switch = main & (
            (sc < REFINE_NEAR) | (st.slow[active] >= SLOW_PATIENCE) | (st.stall[active] >= PATIENCE)
        )
        idx = active[switch]
        st.refining[idx] = True
        st.lam[idx] = REFINE_DAMPING
        st.stall[idx] = 0
        st.attempt_best[idx] = sc[switch]
    return better


def _finish_trace(
    ctx: Context, rows: _TraceRows, target: np.ndarray, near: np.ndarray, has_orientation: bool
) -> Trace:
    """Stack every row of every attempt; joint angles for all configuration rows in one call."""
    keep = range(len(rows.stage))
    qs = np.full((len(keep), ctx.dof), np.nan)
    config = [out for out, i in enumerate(keep) if rows.z[keep[out]] is not None]
    if config:
        zs = np.array([rows.z[keep[out]] for out in config])
        qs[config] = ctx.limits.angles(zs, near[None])
    frames = np.array([rows.frames[i] for i in keep])
    pos, half_sin = pose_errors(frames[:, -1], target)
    return Trace(
        frames=frames,
        base=np.array([rows.base[i] for i in keep]),
        iteration=np.array([rows.iteration[i] for i in keep], dtype=np.int64),
        stage=np.array([rows.stage[i] for i in keep]),
        attempt=np.array([rows.attempt[i] for i in keep], dtype=np.int64),
        position_error=pos,
        orientation_error=half_sine_to_angle(half_sin) * has_orientation,
        q=qs,
        answer=rows.answer,
        joint=np.array([rows.joint[i] for i in keep], dtype=np.int64),
        turn=_turn_angles(np.array([rows.turn[i] for i in keep], dtype=complex)),
        aim=np.array([rows.aim[i] for i in keep]).reshape(len(keep), 2, 3),
    )


def _turn_angles(pairs: np.ndarray) -> np.ndarray:
    """Joint turns (rad, in [-pi, pi]) from their half-angle pairs; NaN stays NaN."""
    pairs = np.where(pairs.real < 0, -pairs, pairs)
    with np.errstate(invalid="ignore"):
        return 2.0 * np.arctan2(pairs.imag, pairs.real)


def _solve(
    chain: Chain,
    targets: np.ndarray,
    *,
    batch: bool,
    q0: np.ndarray | None,
    trace: bool | str,
    seed: int,
    method: str,
    orientation: bool,
    limits: bool,
    tol: float,
    orientation_tol: float,
    max_iter: int | None,
    refine: bool,
    fold_orientation: bool,
    ccd_order: str = "tip-first",
    ccd_aim: str = "least-squares",
    jit: bool = True,
) -> tuple[BatchResult, Trace | None]:
    """Check every argument, then run: the one path behind solve and solve_batch.

    ``jit``: a batch may run on the compiled path (:mod:`dqfabrik._fast`) when it is ready;
    False keeps it on numpy (the reference, for tests)."""
    if not isinstance(chain, Chain):
        raise DQFabrikError(f"chain must be a dqfabrik.Chain, got {type(chain).__name__}")
    if not isinstance(method, str) or method not in METHODS:
        raise DQFabrikError(f"method must be one of {METHODS}, got {method!r}")
    tol = _positive("tol", tol)
    orientation_tol = _positive("orientation_tol", orientation_tol, top=np.pi)
    budget = DEFAULT_MAX_ITER[method] if max_iter is None else _integer("max_iter", max_iter)
    seed = _integer("seed", seed, top=2**64 - 1)
    if not isinstance(ccd_order, str) or ccd_order not in CCD_ORDERS:
        raise DQFabrikError(f"ccd_order must be one of {CCD_ORDERS}, got {ccd_order!r}")
    if not isinstance(ccd_aim, str) or ccd_aim not in CCD_AIMS:
        raise DQFabrikError(f"ccd_aim must be one of {CCD_AIMS}, got {ccd_aim!r}")
    if isinstance(trace, str):
        if trace not in TRACE_MODES:
            raise DQFabrikError(f"trace must be True, False, 'stage' or 'joint', got {trace!r}")
        trace_mode = "joint" if trace == "joint" else True
    else:
        trace_mode = _flag("trace", trace)
    flags = {
        name: _flag(name, value)
        for name, value in (
            ("orientation", orientation),
            ("limits", limits),
            ("refine", refine),
            ("fold_orientation", fold_orientation),
        )
    }
    tgt, has_ori, raw = _parse_targets(targets, batch=batch)
    ctx = context(
        chain,
        orientation=flags["orientation"] and has_ori,
        limits=flags["limits"],
        fold_orientation=flags["fold_orientation"],
        refine=flags["refine"],
        tol=tol,
        orientation_tol=orientation_tol,
        ccd_order=ccd_order,
        ccd_aim=ccd_aim,
    )
    q_start = _parse_q0(chain, q0, len(tgt), flags["limits"])
    # The kernels implement the default CCD (tip-first, least-squares aim) only.
    if batch and jit and ccd_order == CCD_ORDERS[0] and ccd_aim == CCD_AIMS[0]:
        key = (method, ctx.orientation, ctx.limits_on, ctx.fold_orientation, ctx.refine, tol,
               orientation_tol, budget)  # fmt: skip
        res = _fast.try_solve_batch(chain, key, raw, q_start, seed)
        if res is not None:
            return res, None
    _fast.last_path = "numpy"
    keys = target_keys(seed, raw)
    return _run(ctx, method, tgt, q_start, budget, keys, trace_mode, has_ori)


def _positive(name: str, value: object, top: float = np.inf) -> float:
    """``value`` as a float in ``(0, top]``, else a DQFabrikError naming ``name``."""
    ok = isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
    if ok and np.isfinite(value) and 0 < value <= top:
        return float(value)
    bound = "a positive number" if top == np.inf else f"a number in (0, {top:.6g}]"
    raise DQFabrikError(f"{name} must be {bound}, got {value!r}")


def _integer(name: str, value: object, top: int = 2**62) -> int:
    """``value`` as an int in ``[0, top]``, else a DQFabrikError naming ``name``."""
    if not isinstance(value, numbers.Integral) or isinstance(value, (bool, np.bool_)):
        raise DQFabrikError(f"{name} must be an integer, got {value!r}")
    if not 0 <= int(value) <= top:
        raise DQFabrikError(f"{name} must be an integer in [0, {top}], got {value!r}")
    return int(value)


def _flag(name: str, value: object) -> bool:
    """``value`` as a bool (a bool, or the integers 0 and 1), else a DQFabrikError."""
    if isinstance(value, (bool, np.bool_)) or (
        isinstance(value, numbers.Integral) and value in (0, 1)
    ):
        return bool(value)
    raise DQFabrikError(f"{name} must be True or False, got {value!r}")


_CONTEXTS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def context(chain: Chain, **options) -> Context:
    """The :class:`Context` of ``chain`` and ``options``, made once and reused."""
    per_chain = _CONTEXTS.setdefault(chain, {})
    key = tuple(sorted(options.items()))
    ctx = per_chain.get(key)
    if ctx is None:
        if len(per_chain) >= 64:  # a GUI sweeping a tolerance must not grow this forever
            per_chain.clear()
        ctx = per_chain[key] = Context.make(chain, **options)
    return ctx


def solve(
    chain: Chain,
    target: np.ndarray,
    *,
    method: str = "fabrik",
    q0: np.ndarray | None = None,
    orientation: bool = True,
    limits: bool = True,
    tol: float = 1e-3,
    orientation_tol: float = 1e-3,
    max_iter: int | None = None,
    trace: bool | str = False,
    seed: int = 0,
    refine: bool = True,
    fold_orientation: bool = True,
    ccd_order: str = "tip-first",
    ccd_aim: str = "least-squares",
) -> IKResult:
    """Joint angles that put ``chain``'s tip on ``target``.

    Args:
        chain: the arm.
        target: in the chain's base frame: a ``(4, 4)`` pose, an ``(8,)`` unit DQ, or a ``(3,)``
            position (position only).
        method: ``"fabrik"`` (DQ FABRIK) or ``"ccd"`` (DQ cyclic coordinate descent).
        q0: start configuration ``(dof,)`` in rad; default zeros moved inside the limits.
        orientation: control the orientation too (when the target has one).
        limits: keep every joint inside its limits.
        tol: position tolerance (m), > 0. orientation_tol: orientation tolerance (rad), in
            ``(0, pi]``.
        max_iter: iteration budget over all attempts (an integer >= 0); ``None``: 300.
        trace: also return every step (see :class:`~dqfabrik.result.Trace`): ``True`` (or
            ``"stage"``) one row per stage, ``"joint"`` one row per single joint's turn inside
            the stages (a CCD sweep's joints, FABRIK's forward, backward and orientation
            joints); both end in the same answer.
        seed: seeds the restarts (an integer >= 0); a target's restarts depend on ``seed``
            and the target only.
        refine: beyond the paper: polish with damped least squares when the method slows down
            or stalls (trace stage ``"refine"``).
        fold_orientation: beyond the paper (FABRIK): carry the target frame through both
            stages (``"forward-pose"``, ``"backward-pose"``), every joint taking part, before
            Algorithm 2; ``False``: the paper's position passes and Algorithm 2.
        ccd_order: CCD only: ``"tip-first"`` sweeps from the last joint to the first,
            ``"base-first"`` from the first to the last (see :mod:`dqfabrik.ccd`).
        ccd_aim: CCD only: ``"least-squares"`` aims the tip's position (and frame points
            with orientation) at once; ``"classic"`` aims the joint-to-tip line only (the
            wrist aims the tip frame's axes). The same without orientation control.

    Returns:
        An :class:`~dqfabrik.result.IKResult`.
    """
    # The compiled path answers when it is ready and takes every argument as given; otherwise
    # (including any option or mode it does not know) the numpy path below answers.
    if ccd_order == "tip-first" and ccd_aim == "least-squares":
        fast = _fast.try_solve(
            chain, target, method, q0, orientation, limits, tol, orientation_tol, max_iter,
            trace, seed, refine, fold_orientation,
        )  # fmt: skip
        if fast is not None:
            return fast
    if q0 is not None and np.ndim(q0) != 1:
        raise DQFabrikError(f"q0 must have shape ({chain.dof},), got shape {np.shape(q0)}")
    res, tr = _solve(
        chain, target, batch=False, q0=q0, trace=trace, seed=seed, method=method,
        orientation=orientation, limits=limits, tol=tol, orientation_tol=orientation_tol,
        max_iter=max_iter, refine=refine, fold_orientation=fold_orientation,
        ccd_order=ccd_order, ccd_aim=ccd_aim,
    )  # fmt: skip
    return replace(res[0], trace=tr)


def solve_batch(
    chain: Chain,
    targets: np.ndarray,
    *,
    method: str = "fabrik",
    q0: np.ndarray | None = None,
    orientation: bool = True,
    limits: bool = True,
    tol: float = 1e-3,
    orientation_tol: float = 1e-3,
    max_iter: int | None = None,
    seed: int = 0,
    refine: bool = True,
    fold_orientation: bool = True,
    ccd_order: str = "tip-first",
    ccd_aim: str = "least-squares",
) -> BatchResult:
    """:func:`solve` for ``N`` targets at once: each target's answer is its own ``solve``'s.

    ``targets`` is ``(N, 4, 4)``, ``(N, 8)`` or ``(N, 3)``; ``q0`` is ``(dof,)`` or
    ``(N, dof)``. Returns a :class:`~dqfabrik.result.BatchResult` (no trace). Runs the compiled
    kernels over the cores once they are ready (:func:`dqfabrik.warmup`), else numpy
    vectorised over targets.
    """
    res, _ = _solve(
        chain, targets, batch=True, q0=q0, trace=False, seed=seed, method=method,
        orientation=orientation, limits=limits, tol=tol, orientation_tol=orientation_tol,
        max_iter=max_iter, refine=refine, fold_orientation=fold_orientation,
        ccd_order=ccd_order, ccd_aim=ccd_aim,
    )  # fmt: skip
    return res

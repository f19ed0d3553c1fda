"""``solve`` and ``solve_batch``: check the call, run the kernel, shape the answer.

Everything numeric happens in :mod:`dqfabrik.kernel` (one implementation, compiled by numba or
run as plain Python with the same results); this module checks what the caller gave (types,
shapes, the start pose), turns the kernel's status codes into messages, and builds the
:class:`~dqfabrik.result.IKResult`, :class:`~dqfabrik.result.BatchResult` and
:class:`~dqfabrik.result.Trace`.
"""

from __future__ import annotations

import weakref

import numpy as np

from . import dq, kernel
from .chain import Chain
from .errors import DQFabrikError
from .kernel import targets as _targets
from .kernel.tables import MAX_ATTEMPTS, settings_for, tables_for
from .options import DEFAULT, Method, Options, Stage, check_seed
from .result import BatchResult, IKResult, Trace

__all__ = ["solve", "solve_batch"]

_MAX_SEED = 2**64 - 1
_MODES = {False: 0, True: 1}
STAGE_NAMES = np.array([s.value for s in Stage])
"""Trace stage names by the kernel's stage codes."""
TRACE_MODES = {False: 0, True: 1, "stage": 1, "joint": 2}
MAX_TRACE_ROWS = 2_000_000
_KINDS = "iuf"  # numpy dtype kinds a target or q0 may have: integers and reals
_REFUSED = {
    _targets.NOT_FINITE: "contains NaN or inf",
    _targets.NOT_RIGID: "a (4, 4) target must be a rigid transform (orthonormal rotation, "
    "determinant +1, last row 0 0 0 1)",
    _targets.NOT_UNIT: "an (8,) target must be a unit dual quaternion (|q_r| = 1, q_r . q_d = 0)",
    _targets.TOO_FAR: f"targets must lie within {_targets.MAX_DISTANCE:.0e} m of the base",
}


# ------------------------------------------------------------------------------- options

_OPTIONS: dict = {}


def _options(options: Options | None, overrides: dict) -> Options:
    """``options`` (default :data:`~dqfabrik.options.DEFAULT`) with ``overrides``; made once per
    distinct call (a drag solves with the same options hundreds of times)."""
    if options is None:
        options = DEFAULT
    elif not isinstance(options, Options):
        raise DQFabrikError(f"options must be a dqfabrik.Options, got {type(options).__name__}")
    if not overrides:
        return options
    # Keyed by the options' identity (the entry holds them, so no other object can take their
    # id) and the overrides with their types (True is not 1): no Python-level hash per call.
    try:
        key = (id(options), tuple(overrides.items()), tuple(map(type, overrides.values())))
        hit = _OPTIONS.get(key)
    except TypeError:
        return options.replace(**overrides)  # unhashable values: checked (and refused) there
    if hit is not None and hit[0] is options:
        return hit[1]
    if len(_OPTIONS) >= 256:  # a GUI sweeping a tolerance must not grow this forever
        _OPTIONS.clear()
    out = options.replace(**overrides)
    _OPTIONS[key] = (options, out)
    return out


_PER_CHAIN: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _per_chain(chain: Chain) -> dict:
    """What this module keeps per chain (tables and settings by options; the default start)."""
    out = _PER_CHAIN.get(chain)
    if out is None:
        out = _PER_CHAIN[chain] = {}
    return out


def _kernel_setup(chain: Chain, opt: Options, orientation: bool, trace: int) -> tuple:
    """The kernel's tables and settings for this call, made once and reused."""
    per_chain = _per_chain(chain)
    key = (opt.solver_key, orientation, trace)
    out = per_chain.get(key)
    if out is None:
        paper_passes = orientation and not opt.fold_orientation
        tb = tables_for(chain, opt.limits, paper_passes)
        st = settings_for(chain, opt, orientation, trace)
        if len(per_chain) >= 256:  # a GUI sweeping a tolerance must not grow this forever
            per_chain.clear()
        out = per_chain[key] = (tb, st)
    return out


# --------------------------------------------------------------------------------- input


def _raw_targets(targets: object, batch: bool) -> np.ndarray:
    """The targets as given, as C-contiguous float64 rows ``(N, m)``, ``m`` = 3, 8 or 16."""
    what = "targets" if batch else "target"
    try:
        arr = np.asarray(targets)
    except Exception as exc:  # noqa: BLE001 - ragged nested sequences and the like
        raise DQFabrikError(f"{what} must be an array of real numbers ({exc})") from None
    if arr.dtype.kind not in _KINDS:
        got = type(targets).__name__ if arr.dtype.kind == "O" else f"dtype {arr.dtype}"
        raise DQFabrikError(f"{what} must be an array of real numbers, got {got}")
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
    rows = arr.reshape(len(arr) if batch else 1, -1)
    return np.ascontiguousarray(rows, dtype=np.float64)


def _check_status(status: np.ndarray, raw: np.ndarray, what: str) -> None:
    """A :class:`DQFabrikError` saying why the kernel refused a target, if it did."""
    bad = np.flatnonzero(status != _targets.OK)
    if bad.size:
        first = int(bad[0])
        why = _REFUSED[int(status[first])]
        if status[first] == _targets.TOO_FAR:
            row = raw[first]
            t = row if len(row) == 3 else row[[3, 7, 11]] if len(row) == 16 else (
                dq.translation(row))  # fmt: skip
            why = f"a target {np.abs(t).max():.3g} m from the base is refused; {why}"
        where = (
            f" ({bad.size} of {len(status)}; the first is #{first})" if what == "targets" else ""
        )
        raise DQFabrikError(f"{what}: {why}{where}")


def _start(chain: Chain, q0: object, n: int, limits: bool, batch: bool) -> np.ndarray:
    """The start configurations ``(n, dof)`` (rad): ``q0`` checked, or the default."""
    if q0 is None:
        per_chain = _per_chain(chain)
        default = per_chain.get("default_q")
        if default is None:
            default = per_chain["default_q"] = chain.default_q()[None]
            per_chain["default_q1"] = default[0]  # solve()'s short way
        return default if n == 1 else np.repeat(default, n, axis=0)
    if (
        not batch
        and type(q0) is np.ndarray
        and q0.dtype == np.float64
        and q0.shape == (chain.dof,)
        and q0.flags.c_contiguous
    ):  # the common case (a drag's warm start), checked in one pass
        ok = (q0 >= chain.lower - 1e-9) & (q0 <= chain.upper + 1e-9) if limits else np.isfinite(q0)
        if ok.all():
            return q0[None]
    if np.asarray(q0).dtype.kind not in _KINDS:
        raise DQFabrikError(
            f"q0 must be an array of real numbers (rad), got {np.asarray(q0).dtype}"
        )
    q = chain.check_q(q0, "q0")
    if q.ndim == 1:
        q = np.broadcast_to(q, (n, chain.dof))
    if q.shape != (n, chain.dof) or (not batch and np.ndim(q0) != 1):
        shapes = f"({chain.dof},) or ({n}, {chain.dof})" if batch else f"({chain.dof},)"
        raise DQFabrikError(f"q0 must have shape {shapes}, got shape {np.shape(q0)}")
    if limits:
        outside = (q < chain.lower - 1e-9) | (q > chain.upper + 1e-9)
        if np.any(outside):
            j = int(np.argwhere(outside)[0, 1])
            raise DQFabrikError(
                f"q0 is outside the joint limits at joint '{chain.joint_names[j]}' "
                f"([{chain.lower[j]:.4g}, {chain.upper[j]:.4g}] rad); clip it with chain.clip(q0) "
                "or pass limits=False"
            )
    return np.ascontiguousarray(q, dtype=np.float64)


def _trace_mode(trace: object) -> int:
    if isinstance(trace, (bool, np.bool_)) or isinstance(trace, str):
        mode = TRACE_MODES.get(bool(trace) if isinstance(trace, np.bool_) else trace)
        if mode is not None:
            return mode
    raise DQFabrikError(f"trace must be True, False, 'stage' or 'joint', got {trace!r}")


def _trace_rows(tb, st, opt: Options, mode: int, dof: int) -> int:
    """How many rows a traced solve may write (every iteration of every attempt)."""
    if mode == 0:
        return 0
    if opt.method == Method.CCD.value:
        per_it = dof if mode == 2 else 1
    elif opt.method != Method.FABRIK.value:  # a Jacobian method: a row per step
        per_it = 1
    else:
        joints = int(tb.passes[:, 0].sum())
        per_pass = 2 * len(tb.passes) + (2 * joints if mode == 2 else 0)
        wrist = len(tb.wrist) if mode == 2 else 1
        per_it = per_pass + (wrist if st.orientation else 0)
    rows = 1 + opt.max_iter * max(per_it, 1) + MAX_ATTEMPTS
    if rows > MAX_TRACE_ROWS:
        raise DQFabrikError(
            f"a trace of this solve could need {rows} rows (max_iter={opt.max_iter}); "
            f"lower max_iter to trace it (at most {MAX_TRACE_ROWS} rows)"
        )
    return rows


# ---------------------------------------------------------------------------------- calls


def solve(
    chain: Chain,
    target: np.ndarray,
    options: Options | None = None,
    *,
    q0: np.ndarray | None = None,
    trace: bool | str = False,
    compiled: bool | None = None,
    **overrides: object,
) -> IKResult:
    """Joint angles that put ``chain``'s tip on ``target``.

    Args:
        chain: the arm.
        target: in the chain's base frame: a ``(4, 4)`` pose, an ``(8,)`` unit DQ, or a ``(3,)``
            position (position only). Metres.
        options: how to solve (:class:`~dqfabrik.options.Options`; default
            :data:`~dqfabrik.options.DEFAULT`, the paper's method is
            :data:`~dqfabrik.options.PAPER`).
        q0: start configuration ``(dof,)`` in rad; default zeros moved inside the limits.
        trace: also return every step (:class:`~dqfabrik.result.Trace`): ``True`` (or
            ``"stage"``) a row per stage, ``"joint"`` a row per single joint's turn inside the
            stages; both end in the same answer.
        compiled: ``None`` (default) runs the compiled kernel once it is ready, else the same
            code as plain Python (same answers); ``False`` plain Python; ``True`` compiled
            (waiting for the compile).
        **overrides: fields of ``options`` to change for this call (``method``,
            ``orientation``, ``limits``, ``tol`` (m), ``orientation_tol`` (rad),
            ``max_iter``, ``refine``, ``fold_orientation``, ``ccd_order``, ``ccd_aim``,
            ``seed``).

    Returns:
        An :class:`~dqfabrik.result.IKResult`.
    """
    if not isinstance(chain, Chain):
        raise DQFabrikError(f"chain must be a dqfabrik.Chain, got {type(chain).__name__}")
    # A seed varies from call to call (a benchmark, an experiment): it is no part of the
    # options that are made once and reused.
    seed = None
    if overrides and "seed" in overrides:
        seed = overrides.pop("seed")
        if type(seed) is not int or not 0 <= seed <= _MAX_SEED:
            seed = check_seed(seed)
    opt = _options(options, overrides)
    if seed is None:
        seed = opt.seed
    # The common call (a float64 array of a target's shape, a stage trace or none) takes the
    # short way: this function's own Python is what a solve costs beside the kernel's, most
    # of all when other work has just evicted it from the caches.
    mode = _MODES.get(trace) if type(trace) is bool else _trace_mode(trace)
    raw = None
    if type(target) is np.ndarray and target.dtype == np.float64 and target.flags.c_contiguous:
        if target.ndim == 1 and (target.shape[0] == 3 or target.shape[0] == 8):
            raw = target
        elif target.shape == (4, 4):
            raw = target.reshape(16)
    if raw is None:
        raw = _raw_targets(target, batch=False)[0]
    has_ori = raw.shape[0] != 3
    per_chain = _per_chain(chain)
    q_start = per_chain.get("default_q1") if q0 is None else None
    if q_start is None:
        q_start = _start(chain, q0, 1, opt.limits, batch=False)[0]
    # The kernel's tables and settings for these options, by their identity (the entry holds
    # them); else made or found by value (_kernel_setup).
    key = (id(opt), opt.orientation and has_ori, mode)
    setup = per_chain.get(key)
    if setup is not None and setup[0] is opt:
        tb, st = setup[1], setup[2]
    else:
        tb, st = _kernel_setup(chain, opt, opt.orientation and has_ori, mode)
        per_chain[key] = (opt, tb, st)
    rows = _trace_rows(tb, st, opt, mode, chain.dof) if mode else 0
    status, q, limited, stats, errs, tr, used = kernel.solve_one(
        tb, st, raw, q_start, seed, rows, compiled=compiled
    )
    if status != _targets.OK:
        _check_status(np.array([status]), raw[None], "target")
    it, attempts, converged, answer, n_rows = stats.tolist()
    pos, ori = errs.tolist()
    return IKResult(
        q,
        converged == 1,
        it,
        pos,
        ori,
        attempts,
        limited,
        _trace(tr, n_rows, answer) if mode else None,
        used,
    )


def _trace(tr: tuple, rows: int, answer: int) -> Trace:
    frames, base, ints, err, q, turn, aim, damping = tr
    return Trace(
        frames=frames[:rows].copy(),
        base=base[:rows].copy(),
        iteration=ints[:rows, 0].copy(),
        stage=STAGE_NAMES[ints[:rows, 1]],
        attempt=ints[:rows, 2].copy(),
        position_error=err[:rows, 0].copy(),
        orientation_error=err[:rows, 1].copy(),
        q=q[:rows].copy(),
        answer=answer,
        joint=ints[:rows, 3].copy(),
        turn=turn[:rows].copy(),
        aim=aim[:rows].copy(),
        damping=damping[:rows].copy(),
    )


def solve_batch(
    chain: Chain,
    targets: np.ndarray,
    options: Options | None = None,
    *,
    q0: np.ndarray | None = None,
    compiled: bool | None = None,
    **overrides: object,
) -> BatchResult:
    """:func:`solve` for ``N`` targets at once: each target's answer is its own ``solve``'s.

    ``targets`` is ``(N, 4, 4)``, ``(N, 8)`` or ``(N, 3)``; ``q0`` is ``(dof,)`` or
    ``(N, dof)``. Returns a :class:`~dqfabrik.result.BatchResult` (no trace). Compiled, the
    targets are shared among the cores.
    """
    if not isinstance(chain, Chain):
        raise DQFabrikError(f"chain must be a dqfabrik.Chain, got {type(chain).__name__}")
    seed = check_seed(overrides.pop("seed")) if "seed" in overrides else None
    opt = _options(options, overrides)
    seed = opt.seed if seed is None else seed
    raw = _raw_targets(targets, batch=True)
    has_ori = raw.shape[1] != 3
    q_start = _start(chain, q0, len(raw), opt.limits, batch=True)
    tb, st = _kernel_setup(chain, opt, opt.orientation and has_ori, 0)
    status, q, limited, stats, errs, used = kernel.solve_many(
        tb, st, raw, q_start, seed, compiled=compiled
    )
    _check_status(status, raw, "targets")
    return BatchResult(
        q=q,
        converged=stats[:, 2].astype(bool),
        iterations=stats[:, 0].copy(),
        position_error=errs[:, 0].copy(),
        orientation_error=errs[:, 1].copy(),
        attempts=stats[:, 1].copy(),
        limited=limited,
        compiled=used,
    )

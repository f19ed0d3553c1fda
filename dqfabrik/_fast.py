"""The compiled path behind ``solve`` and ``solve_batch``: packing, dispatch and warm-up.

numba is imported only here, lazily: never at ``import dqfabrik``. The first solve that could
use the compiled kernels (:mod:`dqfabrik._jit`) starts their compile (or cache load) in a
background thread and is answered by the numpy path, as is every solve until the kernels are
ready; no call waits for a compile. :func:`warmup` compiles now, blocking. ``DQFABRIK_JIT=0``
in the environment keeps everything on the numpy path.

The kernels cover everything ``solve`` and ``solve_batch`` do: both methods, position and full
pose, limits on or off, ``refine``, ``fold_orientation``, ``trace=True``. Any argument of
another type or value (and any option the kernels do not know) goes to the numpy path, which is
the reference and also the one that explains refused input.
"""

from __future__ import annotations

import contextlib
import math
import os
import threading
import weakref
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from ._context import Context
from ._kernels import AIM_REL
from .chain import Chain
from .result import BatchResult, IKResult, Trace

__all__ = ["STAGES", "last_path", "status", "try_solve", "try_solve_batch", "warmup"]

STAGES = np.array(
    [
        "start",
        "forward",
        "backward",
        "orientation",
        "forward-pose",
        "backward-pose",
        "sweep",
        "refine",
        "restart",
    ]
)
"""Trace stage names by the kernels' stage codes."""

MAX_TRACE_ROWS = 200_000  # a traced solve that could need more rows goes to the numpy path

_lock = threading.Lock()
_thread: threading.Thread | None = None
_jit = None  # the compiled module once ready
_status = "idle"  # idle, compiling, ready, failed
_error: BaseException | None = None
last_path: str | None = None
"""Which path answered the last ``solve``/``solve_batch``: ``"compiled"`` or ``"numpy"``."""


_numpy_only = 0  # > 0 inside numpy_only()


def enabled() -> bool:
    """False when ``DQFABRIK_JIT=0`` is set (numpy only)."""
    return os.environ.get("DQFABRIK_JIT", "1").strip() != "0"


@contextlib.contextmanager
def numpy_only() -> Iterator[None]:
    """Inside this block solves take the numpy path (the benchmark times both paths)."""
    global _numpy_only
    _numpy_only += 1
    try:
        yield
    finally:
        _numpy_only -= 1


def status() -> str:
    """``"disabled"``, ``"idle"`` (not started), ``"compiling"``, ``"ready"`` or ``"failed"``."""
    return "disabled" if not enabled() else _status


def _compile() -> None:
    global _jit, _status, _error
    try:
        from . import _jit as module  # explicit signatures: compiled or loaded from cache here

        _jit = module
        _status = "ready"
    except Exception as exc:  # numba missing or broken: stay on the numpy path
        _error = exc
        _status = "failed"


def _start() -> None:
    global _thread, _status
    with _lock:
        if _status != "idle":
            return
        _status = "compiling"
        _thread = threading.Thread(target=_compile, name="dqfabrik-compile", daemon=True)
        _thread.start()


def warmup(block: bool = True) -> bool:
    """Compile (or load from numba's cache) the compiled solver now.

    ``block=False`` starts it in the background and returns at once (the visualiser does this
    when it starts). Returns whether the compiled path is ready; always False with
    ``DQFABRIK_JIT=0``. Until it is ready, solves run on the numpy path with the same answers.
    """
    if not enabled():
        return False
    _start()
    if block and _thread is not None:
        _thread.join()
    return _status == "ready"


def _kernels():
    """The compiled module if ready; else start the background compile and return None."""
    if _status == "ready":
        return _jit if enabled() and not _numpy_only else None
    if _status == "idle" and enabled():
        _start()
    return None


# ----------------------------------------------------------------------------------- packing


@dataclass(frozen=True)
class Pack:
    """A (chain, options) pair as the kernels' arrays, made once and reused."""

    args: tuple  # axes, offsets, lim, samp, passes, wrist, fopt, iopt
    ctx: Context
    default_q: np.ndarray
    rows_per_iteration: int
    no_trace: tuple


def _pack(ctx: Context, method: int, max_iter: int) -> Pack:
    from .refine import ACCEPT_MARGIN, MIN_DAMPING, RESIDUAL_DAMPING
    from .solver import MAX_ATTEMPTS, PATIENCE, SLOW_PATIENCE

    chain = ctx.chain
    n = chain.dof
    lim = ctx.limits
    lim_arr = np.ascontiguousarray(
        np.stack(
            [
                lim.limited.astype(float),
                lim.mid.real,
                lim.mid.imag,
                lim.cos_half,
                lim.sin_half,
                lim.mid_angle,
                lim.lower,
                lim.upper,
            ],
            axis=1,
        )
    )
    samp = np.stack(
        [
            np.where(np.isfinite(chain.lower), chain.lower, -np.pi),
            np.where(np.isfinite(chain.upper), chain.upper, np.pi),
        ],
        axis=1,
    )
    passes = np.full((len(ctx.passes), n + 1), -1, dtype=np.int64)
    for p, joints in enumerate(ctx.passes):
        passes[p, 0] = len(joints)
        passes[p, 1 : 1 + len(joints)] = sorted(joints)
    shoulder = 2.0 * _qmul(chain.offsets[0, 4:], chain.offsets[0, :4] * [1, -1, -1, -1])[1:]
    fopt = np.array(
        [
            ctx.scale,
            ctx.tol,
            ctx.half_sin_tol,
            chain.reach,
            *shoulder,
            AIM_REL,
            MIN_DAMPING,
            RESIDUAL_DAMPING,
            ACCEPT_MARGIN,
        ],
        dtype=float,
    )
    iopt = np.array(
        [
            method,
            ctx.orientation,
            ctx.fold_orientation,
            ctx.refine,
            max_iter,
            MAX_ATTEMPTS,
            PATIENCE,
            SLOW_PATIENCE,
        ],
        dtype=np.int64,
    )
    assert fopt.shape == (11,) and iopt.shape == (8,)  # the kernels read them by index
    args = (
        np.array(chain.axes, dtype=float),
        np.array(chain.offsets, dtype=float),
        lim_arr,
        np.ascontiguousarray(samp),
        passes,
        np.array(ctx.wrist, dtype=np.int64),
        fopt,
        iopt,
    )
    if method == 1:
        per_it = 1
    else:
        per_it = 2 * len(ctx.passes) + (1 if ctx.orientation else 0)
    no_trace = (
        np.empty((0, n + 1, 8)),
        np.empty((0, 8)),
        np.empty((0, 3), dtype=np.int64),
        np.empty((0, 2)),
        np.empty((0, n)),
    )
    return Pack(args, ctx, chain.default_q(), max(per_it, 1), no_trace)


def _qmul(a, b):
    a0, a1, a2, a3 = a
    b0, b1, b2, b3 = b
    return np.array(
        [
            a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
            a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
            a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
            a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0,
        ]
    )


_PACKS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_MAX_PACKS = 64  # per chain; a GUI that sweeps a tolerance must not grow this forever


def pack_for(chain: Chain, key: tuple) -> Pack:
    """The :class:`Pack` of ``chain`` and ``key = (method, orientation, limits,
    fold_orientation, refine, tol, orientation_tol, max_iter)`` (orientation as solved)."""
    per_chain = _PACKS.get(chain)
    if per_chain is None:
        per_chain = _PACKS[chain] = {}
    pack = per_chain.get(key)
    if pack is None:
        from .solver import context

        method, orientation, limits, fold, refine, tol, otol, max_iter = key
        ctx = context(
            chain,
            orientation=orientation,
            limits=limits,
            fold_orientation=fold,
            refine=refine,
            tol=tol,
            orientation_tol=otol,
        )
        if len(per_chain) >= _MAX_PACKS:
            per_chain.clear()
        pack = per_chain[key] = _pack(ctx, method, max_iter)
    return pack


# ---------------------------------------------------------------------------------- dispatch

_METHOD = {"fabrik": 0, "ccd": 1}
_DEFAULT_MAX_ITER = 300
_SHAPES = ((3,), (8,), (4, 4))


def _real(x: object) -> bool:
    return isinstance(x, (float, int)) and not isinstance(x, bool)


_ENTRY: list = []
"""The compiled ``solve_one``'s entry point, once it has its one signature."""


def _solve_one(jit, args: tuple) -> int:
    """``jit.solve_one(*args)``. Every call passes the same argument types (one compiled
    signature serves all options), so after the first call the dispatcher's type matching is
    skipped: the entry point is called directly (measured: 4-5 us less per call with cold
    caches, a twentieth of an interleaved solve). Arguments of other types make the entry
    point raise TypeError before it runs; the dispatcher then answers."""
    if _ENTRY:
        try:
            return _ENTRY[0](*args)
        except TypeError:
            pass
    rows = jit.solve_one(*args)
    signatures = jit.solve_one.signatures
    if not _ENTRY and len(signatures) == 1:
        _ENTRY.append(jit.solve_one.overloads[signatures[0]].entry_point)
    return rows


def try_solve(
    chain, target, method, q0, orientation, limits, tol, orientation_tol, max_iter, trace,
    seed, refine, fold_orientation,
):  # fmt: skip
    """``solve`` on the compiled path, or None when it cannot answer (not compiled yet,
    disabled, or an argument of a type or value it does not take: the numpy path then answers
    or explains the error)."""
    global last_path
    jit = _kernels()
    if jit is None or type(chain) is not Chain:
        return None
    m = _METHOD.get(method) if isinstance(method, str) else None
    if m is None:
        return None
    if type(trace) is str and trace == "stage":
        trace = True  # the same as True; "joint" (a row per joint turn) is numpy only
    flags = (orientation, limits, refine, fold_orientation, trace)
    if not all(f is True or f is False for f in flags):
        return None  # np.bool_, other modes (e.g. trace="joint") and errors: numpy
    if not (_real(tol) and 0.0 < tol < math.inf):
        return None
    if not (_real(orientation_tol) and 0.0 < orientation_tol <= math.pi):
        return None
    if max_iter is None:
        max_iter = _DEFAULT_MAX_ITER
    elif type(max_iter) is not int or not 0 <= max_iter <= 2**62:
        return None
    if type(seed) is not int or not 0 <= seed < 2**64:
        return None
    arr = target if type(target) is np.ndarray else np.asarray(target)
    if arr.dtype != np.float64:
        if arr.dtype.kind not in "iu":
            return None
        arr = arr.astype(np.float64)
    if arr.shape not in _SHAPES:
        return None
    raw = arr.reshape(-1)
    if not (raw.flags.c_contiguous and raw.flags.writeable):
        raw = raw.copy()
    n = chain.dof
    if q0 is not None:
        q0 = q0 if type(q0) is np.ndarray else np.asarray(q0)
        if q0.shape != (n,) or q0.dtype.kind not in "iuf":
            return None
        if q0.dtype != np.float64 or not (q0.flags.c_contiguous and q0.flags.writeable):
            q0 = np.array(q0, dtype=np.float64)
    has_ori = raw.shape[0] != 3
    pack = pack_for(
        chain,
        (m, orientation and has_ori, limits, fold_orientation, refine, float(tol),
         float(orientation_tol), max_iter),
    )  # fmt: skip
    if trace:
        rows = 1 + max_iter * pack.rows_per_iteration + 32
        if rows > MAX_TRACE_ROWS:
            return None
        tr = (
            np.empty((rows, n + 1, 8)),
            np.empty((rows, 8)),
            np.empty((rows, 3), dtype=np.int64),
            np.empty((rows, 2)),
            np.empty((rows, n)),
        )
    else:
        tr = pack.no_trace
    q = np.empty(n)
    limited = np.empty(n, dtype=np.bool_)
    stats = np.empty(4, dtype=np.int64)
    errs = np.empty(2)
    start = pack.default_q if q0 is None else q0
    rows = _solve_one(
        jit, (*pack.args, raw, start, np.uint64(seed), trace, tr, q, limited, stats, errs)
    )
    if rows < 0:
        return None  # refused input: the numpy path raises the error that says why
    trace_out = None
    if trace:
        ints = tr[2][:rows]
        trace_out = Trace(
            frames=tr[0][:rows].copy(),
            base=tr[1][:rows].copy(),
            iteration=ints[:, 0].copy(),
            stage=STAGES[ints[:, 1]],
            attempt=ints[:, 2].copy(),
            position_error=tr[3][:rows, 0].copy(),
            orientation_error=tr[3][:rows, 1].copy(),
            q=tr[4][:rows].copy(),
            answer=int(stats[3]),
        )
    last_path = "compiled"
    return IKResult(
        q=q,
        converged=bool(stats[2]),
        iterations=int(stats[0]),
        position_error=float(errs[0]),
        orientation_error=float(errs[1]),
        attempts=int(stats[1]),
        limited=limited,
        trace=trace_out,
    )


def try_solve_batch(
    chain: Chain,
    key: tuple,
    raw: np.ndarray,
    q_start: np.ndarray,
    seed: int,
) -> BatchResult | None:
    """``solve_batch`` on the compiled path over checked input, or None (not compiled yet,
    disabled). ``key``: as for :func:`pack_for` with the method's name; ``raw (N, m)``: the
    targets as given; ``q_start (N, dof)``."""
    global last_path
    jit = _kernels()
    if jit is None or key[-1] > 2**62:
        return None
    pack = pack_for(chain, (_METHOD[key[0]], *key[1:]))
    raw = np.ascontiguousarray(raw, dtype=np.float64)
    if not raw.flags.writeable:
        raw = raw.copy()
    q_start = np.ascontiguousarray(q_start, dtype=np.float64)
    if not q_start.flags.writeable:
        q_start = q_start.copy()
    n_targets, n = len(raw), chain.dof
    q = np.empty((n_targets, n))
    limited = np.empty((n_targets, n), dtype=np.bool_)
    stats = np.empty((n_targets, 4), dtype=np.int64)
    errs = np.empty((n_targets, 2))
    # Threads only where each gets a few chunks of work: a thread with none still holds up the
    # batch at the end of the parallel loop until the OS schedules it (ms on a busy machine).
    import numba

    before = numba.get_num_threads()
    chunks = -(-n_targets // jit.CHUNK)
    numba.set_num_threads(max(1, min(before, chunks // 4)))
    try:
        bad = jit.solve_many(*pack.args, raw, q_start, np.uint64(seed), q, limited, stats, errs)
    finally:
        numba.set_num_threads(before)
    if bad:
        return None
    last_path = "compiled"
    return BatchResult(
        q=q,
        converged=stats[:, 2].astype(bool),
        iterations=stats[:, 0].copy(),
        position_error=errs[:, 0].copy(),
        orientation_error=errs[:, 1].copy(),
        attempts=stats[:, 1].copy(),
        limited=limited,
    )

"""Why a target was not met: each reason established by the check it names. No viser import.

:func:`diagnose` runs after a lesson solve that did not converge (on the solve worker, not on
the draw path) and says only what it measured:

* **Out of reach**: the target is farther from the first joint than the arm's full stretch.
* **How the error behaved** in the first attempt (from the start pose), over its final
  iterations (:func:`error_pattern`): it *oscillates* when it goes up and down (the change
  reverses in at least a quarter of the steps), it *grows*, it *creeps* when it keeps falling
  slowly, it *stalls* when it no longer changes.
* **Beyond the paper converges**: in the paper's method, the same target from the same start
  pose is solved again with the two stages beyond the paper (refine and the folded passes);
  when that converges, the reason says in how many iterations, and the panel offers the switch.
* **An orientation that looks unattainable** is said only when the position was met and the
  refine stage, from the same start and from :data:`EXTRA_STARTS` seeded random poses inside
  the limits, never met the orientation either.
* **Joints at their limits** and **the budget ran out** are read off the answer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import dqfabrik
from dqfabrik import dq

__all__ = ["Diagnosis", "EXTRA_STARTS", "attempt_errors", "diagnose", "error_pattern"]

EXTRA_STARTS = 4
"""Random start poses tried (besides the lesson's) before calling an orientation unattainable."""
TAIL = 30
"""The final iterations of the first attempt whose errors :func:`error_pattern` reads."""
RISES = 0.25
"""Oscillating: the error's change reverses its sign in at least this share of the steps."""
STILL = 1e-9
"""Stalled: the error moved less than this share of itself over the tail."""


@dataclass(frozen=True)
class Diagnosis:
    """Why a lesson solve did not meet its target.

    Attributes:
        text: the reason, one or two sentences ("" when the target was met).
        pattern: ``"oscillates"``, ``"grows"``, ``"creeps"``, ``"stalls"`` or ``""`` (see
            :func:`error_pattern`).
        beyond_iterations: the iterations Beyond the paper needs from the same start, when the
            paper's method failed and Beyond the paper converged (else ``None``).
        starts_tried: how many starts the refine stage was tried from (0: not tried).
    """

    text: str = ""
    pattern: str = ""
    beyond_iterations: int | None = None
    starts_tried: int = 0


def attempt_errors(trace: dqfabrik.Trace, attempt: int) -> tuple[np.ndarray, np.ndarray]:
    """Position (mm) and orientation (degrees) errors after each iteration of ``attempt``
    (its start included: the first value is the error of the attempt's start pose)."""
    attached = ~np.isnan(trace.q).any(axis=1)
    rows = np.flatnonzero(attached & (trace.attempt == attempt))
    if rows.size == 0:
        return np.zeros(0), np.zeros(0)
    its = trace.iteration[rows]
    ends = rows[np.append(its[1:] != its[:-1], True)]
    return trace.position_error[ends] * 1e3, np.degrees(trace.orientation_error[ends])


def _times(k: int) -> str:
    return "once" if k == 1 else f"{k} times"


def error_pattern(values: np.ndarray, unit: str = " mm") -> tuple[str, str]:
    """How ``values`` (an error after each iteration, the start first) behaved over its final
    changes (the last :data:`TAIL`, at most the second half of the attempt): ``(pattern,
    phrase)``. Pattern ``"oscillates"`` (up and down: at least :data:`RISES` of the changes
    go up, as many go down, and their sign reverses as often), ``"grows"`` (up overall),
    ``"stalls"`` (no change), ``"creeps"`` (down overall, slowly) or ``""`` (fewer than 3
    values); the phrase states the numbers it was decided on."""
    values = np.asarray(values, dtype=float)
    n = min(TAIL, (len(values) - 1) // 2)
    if n < 2:
        return "", ""
    tail = values[-(n + 1) :]
    diff = np.diff(tail)
    ups, downs = int(np.sum(diff > 0)), int(np.sum(diff < 0))
    signs = np.sign(diff[diff != 0])
    flips = int(np.sum(signs[1:] != signs[:-1]))
    lo, hi = float(tail.min()), float(tail.max())
    first, last = float(tail[0]), float(tail[-1])
    least = max(RISES * n, 2)
    if ups >= least and downs >= least and flips >= least:
        return "oscillates", (
            f"oscillates: over its last {n} iterations it went up {_times(ups)} and down "
            f"{_times(downs)}, reversing {_times(flips)}, between {lo:.3g} and {hi:.3g}{unit}"
        )
    if abs(last - first) <= STILL * max(abs(first), 1e-300):
        return "stalls", f"stalls at {last:.3g}{unit} over its last {n} iterations"
    if last > first:
        return "grows", f"grows from {first:.3g} to {last:.3g}{unit} over its last {n} iterations"
    rate = 100.0 * (1.0 - float(tail[-1] / tail[-2])) if tail[-2] > 0 else 0.0
    return "creeps", (
        f"creeps down from {first:.3g} to {last:.3g}{unit} over its last {n} iterations "
        f"({rate:.2g} % in the last one)"
    )


def _attempt_story(result, options) -> tuple[str, str]:
    """``(pattern, sentence)``: how the error of the first attempt (from the start pose)
    behaved, naming the error that was furthest from its tolerance at the attempt's end."""
    trace = result.trace
    pos, ori = attempt_errors(trace, 0)
    if pos.size < 3:
        return "", ""
    use_ori = options.orientation and ori[-1] / math.degrees(options.orientation_tol) > pos[-1] / (
        options.tol * 1e3
    )
    values, unit, what = (ori, "°", "orientation") if use_ori else (pos, " mm", "position")
    pattern, phrase = error_pattern(values, unit)
    if not phrase:
        return "", ""
    if use_ori and pattern == "grows":  # the position pass pulls the orientation away
        n = min(TAIL, (len(pos) - 1) // 2)
        if pos[-1] < pos[-1 - n]:
            phrase += f" while the position error falls from {pos[-1 - n]:.3g} to {pos[-1]:.3g} mm"
    end = "before the solver restarted" if result.attempts > 1 else "until the budget ran out"
    return pattern, f"From the start pose the {what} error {phrase}, {end}."


def _random_starts(chain: dqfabrik.Chain, n: int) -> np.ndarray:
    """``n`` seeded start poses inside the limits (the same ones every time)."""
    rng = np.random.default_rng(0)
    lo = np.maximum(chain.lower, -np.pi)
    hi = np.minimum(chain.upper, np.pi)
    return rng.uniform(lo, hi, size=(n, chain.dof))


def diagnose(
    chain: dqfabrik.Chain,
    result: dqfabrik.IKResult,
    target: np.ndarray,
    q0: np.ndarray,
    options: dqfabrik.Options,
    compiled: bool | None = None,
) -> Diagnosis:
    """Why ``result`` (a traced solve of ``target`` from ``q0`` with ``options``) did not meet
    the target; an empty :class:`Diagnosis` when it did. See the module docstring."""
    if result.converged:
        return Diagnosis()
    target = np.asarray(target, dtype=float)
    home = dq.translation(chain.offsets[0])
    dist = float(np.linalg.norm(target[:3, 3] - home))
    if dist > chain.reach + options.tol:
        return Diagnosis(
            f"Out of reach: the target is {dist:.3f} m from the first joint, and the arm reaches "
            f"{chain.reach:.3f} m at full stretch (grey sphere)."
        )
    spent = (
        f"The budget of {options.max_iter} iterations ran out"
        if result.iterations >= options.max_iter
        else f"The solver gave up after {result.iterations} iterations"
    )
    tries = f" in {result.attempts} attempts" if result.attempts > 1 else ""
    text = spent + tries + "."
    pattern = ""
    if result.trace is not None:
        pattern, story = _attempt_story(result, options)
        if story:
            text += " " + story
    pinned = [chain.joint_names[j] for j in np.flatnonzero(result.limited)]
    if pinned:
        text += " At the end, joints at their limits: " + ", ".join(pinned) + "."
    method = options.method
    # Beyond the paper (refine, the folded passes) changes FABRIK and CCD only.
    jacobian = method not in ("fabrik", "ccd")
    beyond = options.replace(refine=True, fold_orientation=True)
    solve = dict(method=method, compiled=compiled)
    helper = "with the same method" if jacobian else "with the refine stage"
    if options.paper and not jacobian:
        other = dqfabrik.solve(chain, target, beyond, q0=q0, **solve)
        if other.converged:
            text += (
                f" With Beyond the paper (refine and the folded passes) the same target from the "
                f"same start converges in {other.iterations} iterations."
            )
            return Diagnosis(text, pattern, beyond_iterations=other.iterations)
    position_met = result.position_error <= options.tol
    if not (position_met and options.orientation):
        return Diagnosis(text, pattern)
    # The position is met and the orientation is not: is it attainable here at all?
    starts = np.concatenate(
        [np.asarray(q0, dtype=float)[None], _random_starts(chain, EXTRA_STARTS)]
    )
    best = math.inf
    for k, q in enumerate(starts):
        other = dqfabrik.solve(chain, target, beyond, q0=q, **solve)
        best = min(best, other.orientation_error)
        if other.converged:
            which = "the same start" if k == 0 else f"random start {k} of {EXTRA_STARTS}"
            text += (
                f" The orientation is attainable: {helper} from {which} the target "
                f"is met in {other.iterations} iterations."
            )
            return Diagnosis(text, pattern, starts_tried=k + 1)
    text += (
        f" The position is met, but {helper} from {len(starts)} starts (this one "
        f"and {EXTRA_STARTS} random ones) the orientation was never met (at best "
        f"{math.degrees(best):.2f}° off): it looks unattainable at this position."
    )
    return Diagnosis(text, pattern, starts_tried=len(starts))

"""The closed-form solutions beside the iterative ones: what the lesson draws and says. No
viser import.

The paper names the "Geometrical approach (Paden-Kahan subproblems)" beside the iterative
methods. Where the arm has a shoulder point and a spherical wrist (PUMA 560),
:func:`dqfabrik.closed_form.closed_form` gives every solution of a pose target; the lesson
draws them as faint arms and says which one each iterative method ended at and how far from
it the method started. Other arms get the reason they have none.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import dqfabrik
from dqfabrik.closed_form import closed_form, closed_form_reason

from .traceview import METHOD_LABELS

__all__ = ["CLOSED_COLOR", "SAME_DEG", "Closed", "closed_solutions", "closed_text", "nearest"]

CLOSED_COLOR = (120, 120, 130)
"""RGB of the faint closed-form arms."""
SAME_DEG = 0.5
"""An answer within this of a solution in every joint (degrees) is that solution."""


@dataclass(frozen=True)
class Closed:
    """The closed-form solutions of the lesson's target (rad, base frame).

    Attributes:
        q: ``(K, dof)`` the solutions inside the limits (all of them with the limits off),
            numbered 1..K in this order on screen.
        total: how many there are with the limits ignored.
        reason: why the arm or the target has none in closed form ("" when it has them).
        elbows: ``(K, 3)`` where each solution's number is drawn (its third joint).
        limits: the limits were applied.
    """

    q: np.ndarray
    total: int
    reason: str
    elbows: np.ndarray
    limits: bool = True


def closed_solutions(
    chain: dqfabrik.Chain, target: np.ndarray, orientation: bool, limits: bool
) -> Closed:
    """Every closed-form solution of ``target (4, 4)`` on ``chain``, or why there is none."""
    none = np.zeros((0, chain.dof))
    reason = closed_form_reason(chain)
    if reason is not None:
        return Closed(none, 0, f"This arm has no closed form here: {reason}.", np.zeros((0, 3)))
    if not orientation:
        return Closed(
            none,
            0,
            "A closed form solves a whole pose: switch orientation on to see its solutions.",
            np.zeros((0, 3)),
        )
    every = closed_form(chain, target, limits=False)
    q = closed_form(chain, target, limits=True) if limits else every
    if len(every) == 0:
        return Closed(none, 0, "The target has no closed-form solution: it is out of reach.",
                      np.zeros((0, 3)))  # fmt: skip
    if len(q) == 0:
        return Closed(
            none, len(every),
            f"Its {len(every)} closed-form solutions all break a joint limit.", np.zeros((0, 3)),
        )  # fmt: skip
    elbows = dqfabrik.dq.translation(chain.frames(q)[:, min(2, chain.dof - 1)])
    return Closed(q, len(every), "", elbows, limits)


def _wrapped(a: np.ndarray) -> np.ndarray:
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def nearest(closed: Closed, q: np.ndarray) -> tuple[int, float]:
    """The solution nearest ``q`` (index, and its largest joint difference in rad, angles
    taken modulo a turn)."""
    diff = np.abs(_wrapped(closed.q - np.asarray(q)[None])).max(axis=1)
    i = int(np.argmin(diff))
    return i, float(diff[i])


def closed_text(closed: Closed, answers: dict[str, tuple[np.ndarray, np.ndarray, bool]]) -> str:
    """The panel's paragraph (markdown, ``**bold**`` only). ``answers``: per arm key, its start
    ``q0``, its answer ``q`` (rad) and whether it converged."""
    if closed.reason:
        return f"**Closed form:** {closed.reason}"
    k = len(closed.q)
    if not closed.limits:
        inside = "the limits off"
    elif k == closed.total:
        inside = "all inside the limits" if k > 1 else "inside the limits"
    else:
        inside = f"{k} inside the limits"
    text = (
        f"**Closed form** (Paden-Kahan subproblems: a shoulder point and a spherical wrist): "
        f"{closed.total} solution{'s' if closed.total != 1 else ''} of this pose, {inside}, "
        f"drawn as faint arms numbered at the elbow."
    )
    for key, (q0, q, converged) in answers.items():
        i, d = nearest(closed, q)
        j, d0 = nearest(closed, q0)
        start_d = math.degrees(np.abs(_wrapped(closed.q[i] - q0)).max())
        label = METHOD_LABELS.get(key, key)
        if converged and math.degrees(d) <= SAME_DEG:
            text += f" {label} converged to solution {i + 1}"
        elif converged:
            text += (
                f" {label} met the target at none of them (a joint {math.degrees(d):.1f}° from "
                f"the nearest, solution {i + 1})"
            )
        else:
            text += (
                f" {label} did not meet the target; it ended nearest solution {i + 1} (a joint "
                f"{math.degrees(d):.1f}° away)"
            )
        text += f", which is {start_d:.1f}° (the largest joint's turn) from its start"
        text += (
            ": the nearest to the start."
            if j == i
            else f"; the nearest to the start is solution {j + 1} ({math.degrees(d0):.1f}°)."
        )
    return text

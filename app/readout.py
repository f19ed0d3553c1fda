"""The result table: one column per method, in the method's colour. No viser.

Rows: converged, iterations (over all attempts), attempts, time, position and orientation
error, joints at a limit. Plain HTML (the panel shows it with ``add_html``), so that the
column headers can carry the methods' colours.
"""

from __future__ import annotations

import html
import math

import numpy as np

import dqfabrik

from .lesson import Solved
from .traceview import METHOD_COLORS, METHOD_LABELS, beside, css

__all__ = ["compile_line", "joint_bars_html", "readout_html"]


def readout_html(
    solved: dict[str, Solved],
    chain: dqfabrik.Chain,
    orientation: bool,
    tol: float = 0.0,
    orientation_tol: float = 0.0,
) -> str:
    """An HTML table of ``solved`` (arm key -> answer), in the order of ``solved`` (the
    lesson's arms: FABRIK before CCD, the paper's form before beyond the paper). ``tol``,
    ``orientation_tol`` (m, rad): the errors get the decimals that tell them from these."""
    methods = list(solved)
    if not methods:
        return ""

    def limits(s: Solved) -> str:
        hit = [str(j + 1) for j in range(chain.dof) if s.result.limited[j]]
        return "none" if not hit else "joints " + ", ".join(hit)

    def position(s: Solved) -> str:
        return f"{beside(s.result.position_error * 1e3, tol * 1e3, 2)} mm"

    def orient(s: Solved) -> str:
        deg = math.degrees(s.result.orientation_error)
        return f"{beside(deg, math.degrees(orientation_tol), 2)}°"

    rows = [
        ("converged", lambda s: "yes" if s.result.converged else "<b>no</b>"),
        ("iterations", lambda s: str(s.result.iterations)),
        ("attempts", lambda s: str(s.result.attempts)),
        ("time", lambda s: f"{s.ms:.2g} ms" if s.ms < 10 else f"{s.ms:.0f} ms"),
        ("position err.", position),
    ]
    if orientation:
        rows.append(("orient. err.", orient))
    rows.append(("at a limit", limits))
    cell = 'style="padding:1px 8px;text-align:right"'
    head = "".join(
        f'<th {cell}><span style="color:{css(METHOD_COLORS[m])}">'
        f"{html.escape(METHOD_LABELS[m])}</span></th>"
        for m in methods
    )
    body = "".join(
        f'<tr><td style="padding:1px 8px">{name}</td>'
        + "".join(f"<td {cell}>{fn(solved[m])}</td>" for m in methods)
        + "</tr>"
        for name, fn in rows
    )
    return (
        f'<table style="font-size:0.85em;border-collapse:collapse"><tr><th></th>{head}</tr>'
        f"{body}</table>"
    )


def joint_bars_html(chain: dqfabrik.Chain, q: np.ndarray) -> str:
    """Each joint's angle against its limits: a bar from lower to upper limit with a marker
    at the angle (red at a limit); continuous joints over -180..180 degrees."""
    rows = []
    for j, name in enumerate(chain.joint_names):
        lo, hi = float(chain.lower[j]), float(chain.upper[j])
        if not (math.isfinite(lo) and math.isfinite(hi)):
            lo, hi = -math.pi, math.pi
        a = float(q[j])
        frac = 0.0 if hi <= lo else min(max((a - lo) / (hi - lo), 0.0), 1.0)
        at_limit = abs(a - lo) < 1e-6 or abs(a - hi) < 1e-6
        colour = "#d62728" if at_limit else "#1f77b4"
        bar = (
            '<div style="position:relative;height:8px;background:#e6e6ea;border-radius:4px;'
            'min-width:90px">'
            f'<div style="position:absolute;left:calc({100 * frac:.1f}% - 4px);top:-2px;'
            f'width:8px;height:12px;border-radius:3px;background:{colour}"></div></div>'
        )
        rows.append(
            f'<tr><td style="padding:0 6px">{html.escape(name)}</td>'
            f'<td style="padding:0 4px;font-size:0.8em">{math.degrees(lo):.0f}°</td>'
            f'<td style="width:100%">{bar}</td>'
            f'<td style="padding:0 4px;font-size:0.8em">{math.degrees(hi):.0f}°</td>'
            f'<td style="padding:0 6px;text-align:right;color:{colour}">'
            f"{math.degrees(a):+.1f}°</td>"
            "</tr>"
        )
    return (
        '<table style="font-size:0.8em;border-collapse:collapse;width:100%">'
        + "".join(rows)
        + "</table>"
    )


def compile_line(status: dict, solved: dict[str, Solved]) -> str:
    """While the fast (compiled) solver is not ready, what the last lesson solve cost and on
    which path it ran: markdown, "" once the solves run compiled. ``status`` is
    :func:`dqfabrik.compile_status`'s answer when the solve was drawn."""
    state = status.get("state")
    if not solved or all(s.result.compiled for s in solved.values()):
        return ""
    ms = sum(s.ms for s in solved.values())
    cost = f"{ms:.0f} ms" if ms >= 10 else f"{ms:.2g} ms"
    plain = f"the last solve ran as plain Python and took {cost} (same answers, slower)"
    if state == "compiling":
        return (
            f"*The fast solver was compiling when this solve was drawn "
            f"({float(status.get('elapsed', 0.0)):.0f} s in); {plain}.*"
        )
    if state == "ready":
        return f"*The fast solver is ready now; {plain}.*"
    if state == "disabled":
        return f"*The fast solver is switched off (DQFABRIK_JIT=0); {plain}.*"
    why = f" ({status['error']})" if status.get("error") else ""
    return f"*The fast solver is not available{why}; {plain}.*"

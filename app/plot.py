"""The error plot's data and series: error against iteration, in mm and degrees. No viser.

One x column counts iterations over all attempts, for both methods (0 is the start). Each
method that ran has a position curve (mm, solid), when orientation is controlled an
orientation curve (degrees, dashed), and its joint travel per iteration (the sum of every
joint's turn in the iteration, degrees, dotted: the paper's "smooth poses" claim), all on one
log axis; the step on screen has a marker;
refine's iterations are a bar along the top in the method's colour and restarts a dot at the
top. Helper series (markers, refine bars) carry the class ``dqf-aux`` so that the page's
legend can hide them (their values are NaN almost everywhere).

A sample that does not exist is NaN: the iterations after a method's last one (compare mode:
the shorter method), joint travel at an attempt's first iteration, a marker's other
iterations. The y axis (:data:`Y_SCALE`) must draw nothing for NaN: uPlot's log distribution
(``distr: 3``) clamps every value that is not positive, NaN included, to a tenth of the axis'
minimum, so that a finished method's curve plunged off the bottom as if its error had reached
zero. The arcsinh distribution (``distr: 4``) passes NaN through (no point, no line), and with a
linear threshold a hundred times below the axis' floor it is a log axis over
:data:`Y_RANGE` to within 1e-5 of a decade.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dqfabrik.options import Stage

from .traceview import METHOD_COLORS, METHOD_LABELS, TraceView, css

__all__ = ["AUX_CLASS", "PlotData", "Y_RANGE", "Y_SCALE", "build_plot", "per_iteration"]

Y_RANGE = (1e-3, 1e4)
"""The y axis (log): errors below 0.001 mm or 0.001 degrees are drawn at the floor."""
Y_ASINH = Y_RANGE[0] / 100
"""The arcsinh axis' linear threshold: log spacing to within 1e-5 of a decade above the floor."""
Y_SCALE = {"distr": 4, "asinh": Y_ASINH, "auto": False, "range": Y_RANGE}
"""The y scale (uPlot): log-like, and a NaN sample draws nothing (see the module docstring)."""
AUX_CLASS = "dqf-aux"
RESTART_Y = 2e3
REFINE_Y = (5e3, 3.2e3)
"""Where the refine bars run along the top: the first method's, the second's below it."""


@dataclass(frozen=True)
class PlotData:
    """What the uPlot element shows: ``columns[0]`` is x, then one column per entry of
    ``series[1:]``; ``series`` and ``bands`` are uPlot options as plain dicts."""

    columns: tuple[np.ndarray, ...]
    series: tuple[dict, ...]
    bands: tuple[dict, ...]
    x_max: float

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(str(s.get("label", "")) for s in self.series)

    def column(self, label: str) -> np.ndarray:
        """The data of the series labelled ``label``."""
        return self.columns[self.labels.index(label)]


def per_iteration(view: TraceView) -> dict[str, np.ndarray]:
    """Per iteration ``0..N`` of ``view``: the tip's position error (mm) and orientation error
    (degrees) after it, whether refine ran in it, and whether a restart followed it.

    An iteration's value is its last configuration row (a forward stage's tip sits on the
    target by construction and a restart row begins the next attempt, so neither counts).
    """
    n = int(view.iteration.max()) + 1 if len(view) else 1
    pos = np.full(n, np.nan)
    ori = np.full(n, np.nan)
    refine = np.zeros(n, dtype=bool)
    restart = np.zeros(n, dtype=bool)
    q = np.full((n, view.q.shape[1]), np.nan)
    attempt = np.full(n, -1)
    for k in range(len(view)):
        it = int(view.iteration[k])
        stage = str(view.stage[k])
        if stage == Stage.RESTART.value:
            restart[it] = True
            continue
        if stage == Stage.REFINE.value:
            refine[it] = True
        if view.attached[k]:
            pos[it] = view.position_error[k] * 1e3
            ori[it] = np.degrees(view.orientation_error[k])
            q[it] = view.q[k]
            attempt[it] = view.attempt[k]
    # Joint travel of each iteration (the paper's "smooth poses" claim): sum_j |dq_j| from the
    # previous iteration's configuration in the same attempt, in degrees.
    step = np.abs((np.diff(q, axis=0) + np.pi) % (2 * np.pi) - np.pi)
    travel = np.full(n, np.nan)
    same = attempt[1:] == attempt[:-1]
    travel[1:] = np.where(same, np.degrees(step.sum(axis=1)), np.nan)
    return {"pos": pos, "ori": ori, "refine": refine, "restart": restart, "travel": travel}


def _floor(v: np.ndarray) -> np.ndarray:
    return np.where(np.isnan(v), np.nan, np.maximum(v, Y_RANGE[0]))


def build_plot(views: dict[str, TraceView], marks: dict[str, int], orientation: bool) -> PlotData:
    """The plot for ``views`` (method -> trace view), with a marker at iteration
    ``marks[method]`` of each method; ``orientation`` adds the dashed degree curves."""
    per = {m: per_iteration(v) for m, v in views.items()}
    n = max((len(p["pos"]) for p in per.values()), default=2)
    x = np.arange(max(n, 2), dtype=float)
    cols: list[np.ndarray] = [x]
    series: list[dict] = [{"label": "iteration"}]
    bands: list[dict] = []

    def pad(v: np.ndarray, fill: float = np.nan) -> np.ndarray:
        out = np.full(x.shape, fill, dtype=float)
        out[: len(v)] = v
        return out

    for m, p in per.items():
        colour = METHOD_COLORS[m]
        cols.append(_floor(pad(p["pos"])))
        series.append(
            {"label": f"{METHOD_LABELS[m]} position (mm)", "stroke": css(colour), "width": 2.5}
        )
        if orientation:
            cols.append(_floor(pad(p["ori"])))
            series.append(
                {
                    "label": f"{METHOD_LABELS[m]} orientation (°)",
                    "stroke": css(colour),
                    "width": 1.5,
                    "dash": (6.0, 4.0),
                }
            )
        cols.append(_floor(pad(p["travel"])))
        series.append(
            {
                "label": f"{METHOD_LABELS[m]} joint travel (°)",
                "stroke": css(colour, 0.6),
                "width": 1.5,
                "dash": (2.0, 3.0),
            }
        )
    for m, p in per.items():
        colour = METHOD_COLORS[m]
        k = marks.get(m)
        marker = np.full(x.shape, np.nan)
        if k is not None and len(p["pos"]):
            k = int(min(max(k, 0), len(p["pos"]) - 1))
            value = p["pos"][k] if not np.isnan(p["pos"][k]) else np.nanmin(p["pos"][: k + 1])
            marker[k] = max(float(value), Y_RANGE[0])
        cols.append(marker)
        series.append(
            {
                "label": f"{METHOD_LABELS[m]} step shown",
                "class": AUX_CLASS,
                "stroke": "#000000",
                "width": 0,
                "points": {"show": True, "size": 11, "fill": "#ffb000", "stroke": "#000000"},
            }
        )
        if p["refine"].any():
            # A bar along the top from the iteration refine took over from to its last one.
            # (A shaded band, or a filled area, is closed by uPlot at the last sample of the
            # x axis: NaN is no gap to it, so the shading ran off in a slant to the right.)
            on = pad(p["refine"].astype(float), 0.0) > 0
            span = on | np.append(on[1:], False)
            cols.append(np.where(span, REFINE_Y[min(list(per).index(m), 1)], np.nan))
            series.append(
                {
                    "label": f"{METHOD_LABELS[m]} refine",
                    "class": AUX_CLASS,
                    "stroke": css(colour, 0.55),
                    "width": 7,
                    "cap": "butt",
                    "points": {"show": False},
                }
            )
        if p["restart"].any():
            cols.append(np.where(pad(p["restart"].astype(float), 0.0) > 0, RESTART_Y, np.nan))
            series.append(
                {
                    "label": f"{METHOD_LABELS[m]} restart",
                    "class": AUX_CLASS,
                    "stroke": css(colour),
                    "width": 0,
                    "points": {"show": True, "size": 12, "fill": css(colour), "stroke": "#000000"},
                }
            )
    return PlotData(tuple(cols), tuple(series), tuple(bands), float(x[-1]))

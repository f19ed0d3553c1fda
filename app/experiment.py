"""The live experiment of one tab: run control, Table 1, histograms, colours, picking. No viser.

The panel (:mod:`app.experiment_panel`) solves ``N`` reachable targets of the loaded robot with
both methods in the lesson's current settings, from the lesson's initial pose (as the paper's
experiments start), with :func:`dqfabrik.bench.experiment.run_experiment` (the code
``dqfabrik bench experiment`` uses). This module holds what that panel decides, so that it is
tested without a browser:

* :class:`ExperimentRunner`: one run at a time on its own thread (never the session's solve
  worker, so dragging is never queued behind a run), progress at most every
  :data:`PROGRESS_PERIOD` seconds, cancel, and a reset for a new robot that silences the old
  run's callbacks;
* :func:`check_n`, :func:`check_index`: the panel's numbers checked on the server;
* :func:`table_html`, :func:`histogram_columns`, :func:`colours`, :func:`colour_key_html`: what
  the panel and the scene show;
* :func:`pick`, :func:`target_pose`, :func:`nearest_to_ray`: which target to load into the
  lesson, and its pose.

Choice (speed against exactness): the app runs with ``exact=False``, keeping the batch solver's
answers for the targets that restarted instead of solving each of them alone again. On 1,000
puma560 targets in the lesson's default settings (half of the solves restart) the exact run took
0.32-0.45 s against 0.13 s compiled, and 96 s against 58 s as plain Python (what answers while
the compile runs; a run goes on compiled once it is ready: ``PLAIN_CHUNK`` in
:mod:`dqfabrik.bench.experiment`), on a 2-core machine with nothing else running, 2026-12-18;
the answers of targets that did not restart are the same either way.

While a compiled run of 50,000 puma560 targets went on (6.8 s), a 20-move drag on puma560 was
followed move by move: median 3.6 ms and p90 5.4 ms against 2.8-3.0 and 3.3 ms without a run,
the release's lesson 14 ms against 7-8 ms. The run shares the CPU (the compiled kernel releases
the GIL); it does not queue the drag. A run as plain Python competes with the server for the
GIL: beside a run of 300 targets the same drag's median was 42 ms (p90 58 ms), its release
93 ms. That happens only while the compile runs (about 48 s, once after an install).
"""

from __future__ import annotations

import html
import math
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import dqfabrik
from dqfabrik.bench.experiment import Experiment, run_experiment, write_csv
from dqfabrik.bench.experiments import PAPER_TABLE1
from dqfabrik.options import FIELDS

from .lesson import Settings
from .traceview import LESSON_METHODS, METHOD_COLORS, METHOD_LABELS, METHODS

__all__ = [
    "COLOUR_BY",
    "KINDS",
    "N_RANGE",
    "PICKS",
    "ExperimentRunner",
    "check_index",
    "check_n",
    "colour_key_html",
    "colours",
    "csv_bytes",
    "experiment_options",
    "histogram_columns",
    "nearest_to_ray",
    "pick",
    "replay_note",
    "run_differences",
    "run_start",
    "table_html",
    "target_pose",
]

N_RANGE = (10, 50_000)
"""How many targets a run may have."""
KINDS = ("auto", "random", "rings")
"""Target kinds: rings on a SCARA-style arm else random (auto), FK of random joints, Table 1's
rings (SCARA only)."""
CHUNK = 250
"""Targets per batch call: a cancel or a progress report waits at most one chunk, about 0.03 s
on puma560 compiled (1,000 targets, both methods: 0.13 s); while plain Python answers, the
chunks are smaller (``PLAIN_CHUNK``, about 0.6 s)."""
PROGRESS_PERIOD = 0.2
"""At most five progress reports a second."""
COLOUR_BY = ("iterations", "fewer")
"""Colour the targets by the lesson's method's iterations, or by which method needed fewer."""
PICKS = ("slowest-fabrik", "slowest-ccd", "difference")
"""Targets worth loading: the one FABRIK or CCD needed most iterations for, and the one where
they differ most."""
KIND_NOTES = {"rings": "Table 1 ring", "random": "random-joint FK"}
TIE_COLOR = (150, 150, 150)
RAMP = ((253, 231, 37), (94, 201, 98), (33, 145, 140), (59, 82, 139), (68, 1, 84))
"""Few iterations (yellow) to many (dark violet): a viridis-like ramp read in grey as well."""
ITERATION_PERCENTILE = 95.0
"""The ramp's top is this percentile of the iterations (at least min + 1); above, saturated."""


# ------------------------------------------------------------------------- checks


def check_n(value: object) -> int:
    """A run's target count from an untrusted panel value (raises ``ValueError``)."""
    return _whole(value, *N_RANGE, "targets")


def check_index(exp: Experiment, value: object) -> int:
    """A target number ``0..N-1`` of ``exp`` from an untrusted panel value."""
    return _whole(value, 0, len(exp) - 1, "")


def _whole(value: object, lo: int, hi: int, unit: str) -> int:
    if isinstance(value, bool):
        raise ValueError(f"{value!r} is not a number")
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"{value!r} is not a number") from None
    tail = f" {unit}" if unit else ""
    if not math.isfinite(number) or not lo <= number <= hi:
        raise ValueError(f"must lie between {lo:,} and {hi:,}{tail}")
    if number != int(number):
        raise ValueError("must be a whole number")
    return int(number)


def experiment_options(settings: Settings, q0: np.ndarray) -> dict:
    """``run_experiment``'s solver settings for a lesson's ``settings`` (both methods), started
    at ``q0 (dof,)`` rad."""
    return dict(settings.solve_kwargs(), q0=np.asarray(q0, dtype=float).copy())


# --------------------------------------------------------------------- run control


class ExperimentRunner:
    """Runs one experiment at a time on a daemon thread.

    ``on_progress(done, total, seconds)`` is called at most every :data:`PROGRESS_PERIOD` s
    (and at the end of each run); ``on_done(experiment, error)`` once per run, with the
    (possibly cancelled, partial) :class:`Experiment` or ``None`` and an error message. Both
    run on the runner's thread and never for a run that :meth:`reset` superseded. ``clock``
    (seconds) times the run and its progress reports (a test gives one that it advances).
    """

    def __init__(
        self,
        on_progress: Callable[[int, int, float], None] | None = None,
        on_done: Callable[[Experiment | None, str], None] | None = None,
        chunk: int = CHUNK,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        self.on_progress = on_progress
        self.on_done = on_done
        self.chunk = int(chunk)
        self.clock = clock
        self.result: Experiment | None = None
        self.error = ""
        self._lock = threading.Lock()
        self._run = 0
        self._cancel = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def running(self) -> bool:
        t = self._thread
        return t is not None and t.is_alive()

    def start(
        self,
        chain: dqfabrik.Chain,
        n: int,
        kind: str,
        settings: Settings,
        q0: np.ndarray,
        *,
        seed: int = 0,
        robot: str | None = None,
        methods: tuple[str, ...] = METHODS,
    ) -> int:
        """Start a run of ``n`` targets of ``kind`` with ``methods`` (FABRIK and CCD first; a
        running one is superseded); returns the run's number."""
        if tuple(methods[:2]) != METHODS or not set(methods) <= set(LESSON_METHODS):
            raise ValueError("an experiment runs FABRIK and CCD, then any other methods")
        n = check_n(n)
        if kind not in KINDS:
            raise ValueError(f"targets must be one of {', '.join(KINDS)}")
        opts = experiment_options(settings, q0)
        with self._lock:
            self._cancel.set()  # an older run stops at its next chunk, silently
            self._run += 1
            run = self._run
            self._cancel = cancel = threading.Event()
            self.result, self.error = None, ""
            self._thread = threading.Thread(
                target=self._work,
                args=(run, cancel, chain, n, kind, opts, seed, robot, tuple(methods)),
                name=f"dqfabrik-experiment-{run}",
                daemon=True,
            )
            self._thread.start()
        return run

    def cancel(self) -> None:
        """Stop the run at its next chunk; its targets so far are still reported."""
        self._cancel.set()

    def reset(self) -> None:
        """Forget the result and stop the run without reporting it (a new robot)."""
        with self._lock:
            self._cancel.set()
            self._run += 1
            self.result, self.error = None, ""

    def wait(self, timeout: float = 60.0) -> bool:
        """Block until no run is going; ``False`` on timeout."""
        t = self._thread
        if t is not None:
            t.join(timeout)
        return not self.running

    def _current(self, run: int) -> bool:
        return run == self._run

    def _work(self, run, cancel, chain, n, kind, opts, seed, robot, methods) -> None:
        t0 = self.clock()
        last = [-math.inf]

        def progress(done: int, total: int) -> None:
            now = self.clock()
            if self._current(run) and self.on_progress is not None:
                if now - last[0] >= PROGRESS_PERIOD or done >= total:
                    last[0] = now
                    self.on_progress(done, total, now - t0)

        exp, error = None, ""
        try:
            exp = run_experiment(
                chain, n, settings=opts, methods=methods, seed=seed, targets=kind,
                robot=robot, chunk=self.chunk, exact=False, progress=progress, cancel=cancel,
            )  # fmt: skip
            if len(exp) == 0:
                exp, error = None, "Cancelled before the first targets were solved."
        except dqfabrik.DQFabrikError as exc:
            error = str(exc)
        with self._lock:
            if not self._current(run):
                return
            self.result, self.error = exp, error
        if self.on_done is not None:
            self.on_done(exp, error)


# --------------------------------------------------------------------- what to show


def _fmt_ms(seconds: np.ndarray) -> str:
    return f"{1e3 * float(np.mean(seconds)):.3f}"


def table_html(exp: Experiment) -> str:
    """Table 1 of ``exp`` as HTML: per method mean iterations, success, mean time per target;
    beside the paper's figures when the targets are Table 1's rings (the SCARA)."""
    paper = exp.kind == "rings"
    head = ["", "mean it.", "median it.", "success", "ms/target"]
    if paper:
        head += ["paper it."]
    rows = []
    for m in exp.runs:  # FABRIK and CCD, then any Jacobian method the run had
        run = exp.runs[m]
        r, g, b = METHOD_COLORS[m]
        cells = [
            f'<b style="color:rgb({r},{g},{b})">{METHOD_LABELS[m]}</b>',
            f"{float(np.mean(run.iterations)):.2f}",
            f"{float(np.median(run.iterations)):g}",
            f"{100 * float(np.mean(run.converged)):.1f}%",
            _fmt_ms(run.seconds),
        ]
        if paper:
            p = PAPER_TABLE1.get(m)
            cells += [f"{p['mean_iterations']:.2f}" if p else "–"]
        rows.append(cells)
    style = "padding:1px 5px;text-align:right;border-bottom:1px solid #ddd"
    th = "".join(f'<th style="{style}">{h}</th>' for h in head)
    body = "".join(
        "<tr>" + "".join(f'<td style="{style}">{c}</td>' for c in row) + "</tr>" for row in rows
    )
    fewer = exp.fewer()
    counts = {w: int(np.sum(fewer == w)) for w in ("fabrik", "ccd", "tie")}
    s = exp.settings
    beyond = "beyond the paper" if s.get("refine") else "the paper's methods"
    note = (
        f"{len(exp):,} {KIND_NOTES.get(exp.kind, exp.kind)} targets on {html.escape(exp.robot)}"
        + (f" (cancelled at {len(exp):,} of {exp.n_requested:,})" if exp.cancelled else "")
        + f"; {beyond}, tolerance {1e3 * float(s.get('tol', 0)):g} mm"
        + (
            f" and {math.degrees(float(s.get('orientation_tol', 0))):g}°"
            if exp.poses is not None
            else " (positions)"
        )
        + f", at most {s.get('max_iter')} iterations, limits {'on' if s.get('limits') else 'off'}"
        + f", from the initial pose; {exp.wall_seconds:.1f} s in all. Fewer iterations: FABRIK "
        f"{counts['fabrik']:,}, CCD {counts['ccd']:,}, tie {counts['tie']:,}."
    )
    if paper:
        note += (
            " Paper (Table 1): 7,200 targets, tolerance 0.01, 62.16 / 66.03 ms per target in "
            "MATLAB on an i5 (not comparable with these times)."
        )
    return (
        '<div id="dqf-experiment-table" style="font-size:0.85em">'
        f'<table style="border-collapse:collapse;width:100%"><tr>{th}</tr>{body}</table>'
        f'<div style="margin-top:4px;line-height:1.35">{note}</div></div>'
    )


def histogram_columns(exp: Experiment) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(x, fabrik, ccd)`` for a step-line plot of iterations: each bin of
    :meth:`Experiment.histograms` is a flat segment at the share of targets per iteration
    count (%), so that the wide bins above 40 iterations are not drawn too tall."""
    h = exp.histograms()
    edges = np.asarray(h["edges"], dtype=float)
    width = np.diff(edges)
    eps = 1e-3 * float(width.min())
    x = np.stack([edges[:-1], edges[1:] - eps], axis=1).ravel()
    cols = []
    for m in METHODS:
        share = 100.0 * np.asarray(h[m], dtype=float) / max(len(exp), 1) / width
        cols.append(np.repeat(share, 2))
    return x, cols[0], cols[1]


def _iteration_scale(iterations: np.ndarray) -> tuple[int, int]:
    lo = int(iterations.min())
    hi = max(int(np.ceil(np.percentile(iterations, ITERATION_PERCENTILE))), lo + 1)
    return lo, hi


def colours(exp: Experiment, by: str, method: str) -> np.ndarray:
    """``(N, 3)`` uint8 colours of the targets: ``by="iterations"`` on the ramp of ``method``'s
    iterations (see :data:`RAMP`), ``by="fewer"``: blue FABRIK, red CCD, grey tie."""
    if by == "fewer":
        fewer = exp.fewer()
        out = np.empty((len(exp), 3), dtype=np.uint8)
        out[:] = TIE_COLOR
        for m in METHODS:
            out[fewer == m] = METHOD_COLORS[m]
        return out
    if by != "iterations":
        raise ValueError(f"colour by must be one of {', '.join(COLOUR_BY)}")
    it = exp.runs[method].iterations.astype(float)
    lo, hi = _iteration_scale(exp.runs[method].iterations)
    t = np.clip((it - lo) / (hi - lo), 0.0, 1.0)
    return _ramp(t)


def _ramp(t: np.ndarray) -> np.ndarray:
    stops = np.linspace(0.0, 1.0, len(RAMP))
    rgb = np.array(RAMP, dtype=float)
    return np.stack([np.interp(t, stops, rgb[:, c]) for c in range(3)], axis=-1).astype(np.uint8)


def colour_key_html(exp: Experiment, by: str, method: str) -> str:
    """What the cloud's colours mean."""
    box = "display:inline-block;width:0.9em;height:0.9em;vertical-align:middle;margin:0 0.3em"
    if by == "fewer":
        counts = {w: int(np.sum(exp.fewer() == w)) for w in ("fabrik", "ccd", "tie")}
        parts = [
            f'<span style="{box};background:rgb{METHOD_COLORS[m]}"></span>'
            f"{METHOD_LABELS[m]} needed fewer ({counts[m]:,})"
            for m in METHODS
        ]
        parts.append(
            f'<span style="{box};background:rgb{TIE_COLOR}"></span>tie ({counts["tie"]:,})'
        )
        return '<div style="font-size:0.85em">' + " ".join(parts) + "</div>"
    lo, hi = _iteration_scale(exp.runs[method].iterations)
    stops = ", ".join(f"rgb{c}" for c in RAMP)
    return (
        '<div style="font-size:0.85em">'
        f"{METHOD_LABELS[method]} iterations (the lesson's method): {lo} "
        f'<span style="display:inline-block;width:7em;height:0.8em;vertical-align:middle;'
        f'background:linear-gradient(to right, {stops})"></span> ≥ {hi}</div>'
    )


# ------------------------------------------------------------------------ picking


def pick(exp: Experiment, which: str) -> int:
    """The target ``which`` names (see :data:`PICKS`): the first of the slowest, or of the
    biggest FABRIK-CCD difference in iterations."""
    f = exp.runs["fabrik"].iterations
    c = exp.runs["ccd"].iterations
    if which == "slowest-fabrik":
        return int(np.argmax(f))
    if which == "slowest-ccd":
        return int(np.argmax(c))
    if which == "difference":
        return int(np.argmax(np.abs(f - c)))
    raise ValueError(f"pick must be one of {', '.join(PICKS)}")


def target_pose(exp: Experiment, i: int, current: np.ndarray) -> np.ndarray:
    """The ``(4, 4)`` pose of target ``i``: its stored pose, or (position-only targets such as
    the rings) its position with the rotation of the ``current (4, 4)`` lesson target."""
    if exp.poses is not None:
        return np.array(exp.poses[i], dtype=float)
    pose = np.array(current, dtype=float)
    pose[:3, 3] = exp.positions[i]
    return pose


def describe_target(exp: Experiment, i: int) -> str:
    """One line on target ``i``: where it is and what each method needed in the run."""
    p = exp.positions[i]
    parts = []
    for m in exp.runs:
        run = exp.runs[m]
        ok = "" if run.converged[i] else ", not converged"
        parts.append(f"{METHOD_LABELS[m]} {int(run.iterations[i])} it{ok}")
    return (
        f"Target #{i} at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m, "
        f"{float(exp.distance_from_base[i]):.3f} m from the first axis; in the run: "
        + ", ".join(parts)
        + "."
    )


RUN_START_LABEL = "the experiment run's start pose (the initial pose)"
"""Step 0's name for the start pose of a target loaded from a run."""


def run_start(exp: Experiment) -> np.ndarray:
    """The start pose ``(dof,)`` (rad) every target of ``exp`` was solved from."""
    return np.array(exp.settings["q0"], dtype=float)


def _shown(name: str, value: object) -> str:
    field = FIELDS.get(name)
    if field is not None:
        unit = "" if field.unit == "iterations" else f" {field.unit}"
        return f"{field.label.lower()} {field.shown(value):.4g}{unit}"
    if isinstance(value, bool):
        return f"{name.replace('_', ' ')} {'on' if value else 'off'}"
    return f"{name.replace('_', ' ')} {value}"


def run_differences(exp: Experiment, settings: Settings, i: int | None = None) -> list[str]:
    """What differs between how ``exp`` solved its targets (target ``i``'s when given) and
    how the lesson would solve one now with ``settings`` from :func:`run_start`: one phrase
    per difference ("tolerance 2 mm (the run: 1 mm)"); empty when the lesson solves the target
    exactly as the run did (the same options, start pose and seed)."""
    now = experiment_options(settings, run_start(exp))
    run = dict(exp.settings)
    out = []
    for name in sorted(set(now) | set(run)):
        if name == "q0":
            continue
        a, b = now.get(name), run.get(name)
        if a != b:
            out.append(f"{_shown(name, a)} (the run: {_shown(name, b)})")
    if exp.exact and i is not None and int(max(r.attempts[i] for r in exp.runs.values())) > 1:
        out.append(f"restarts seeded 0 (the run seeded this target's restarts {i})")
    return out


def replay_note(exp: Experiment, settings: Settings, i: int) -> str:
    """The panel's sentence on how a loaded target is solved against how the run solved it."""
    diffs = run_differences(exp, settings, i)
    if not diffs:
        return (
            "Loaded into the lesson from the run's start pose (the initial pose) with the run's "
            "settings and seed: the lesson's solve is the run's."
        )
    return (
        "Loaded into the lesson from the run's start pose (the initial pose), but the lesson's "
        "settings differ from the run's: " + "; ".join(diffs) + ". Its numbers can differ."
    )


def nearest_to_ray(
    positions: np.ndarray, origin: np.ndarray, direction: np.ndarray, within: float
) -> int | None:
    """The index of the point of ``positions (N, 3)`` nearest the ray ``origin + t direction``
    (``t > 0``), if it lies within ``within`` metres of it; else ``None``."""
    d = np.asarray(direction, dtype=float)
    norm = float(np.linalg.norm(d))
    if len(positions) == 0 or not np.isfinite(norm) or norm == 0.0:
        return None
    d = d / norm
    rel = np.asarray(positions, dtype=float) - np.asarray(origin, dtype=float)
    t = np.maximum(rel @ d, 0.0)
    dist = np.linalg.norm(rel - t[:, None] * d, axis=1)
    k = int(np.argmin(dist))
    return k if dist[k] <= within else None


def csv_bytes(exp: Experiment) -> bytes:
    """``exp`` as the CSV :func:`~dqfabrik.bench.experiment.write_csv` writes."""
    with tempfile.TemporaryDirectory() as tmp:
        return write_csv(exp, Path(tmp) / "experiment.csv").read_bytes()

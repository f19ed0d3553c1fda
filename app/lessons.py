"""Saved lessons: a lesson's robot, target, start pose, settings and step as JSON, and the
paper's situations built in. No viser import.

A lecturer prepares a class by saving lessons to files and loading them back; a file that
comes from a browser is untrusted, so :func:`check` accepts only the fields below, of the
right types and sizes, before anything reaches the lesson. Version 2 keeps the solver's options
in dqfabrik's own vocabulary (:meth:`dqfabrik.Options.to_dict`) and the app's fields beside
them::

    {"dqfabrik_lesson": 2, "title": str, "note": str, "robot": str,
     "target": 4x4 numbers (base frame, m), "start_q": dof numbers (rad),
     "options": {"method", "orientation", "limits", "tol" (m), "orientation_tol" (rad),
                 "max_iter", "refine", "fold_orientation", "ccd_order", "ccd_aim", "seed"},
     "app": {"compare": bool, "compare_with": method, "compare_third": "" | method,
             "paper_vs_beyond": bool, "points": bool,
             "closed": bool, "start": "arm" | "initial", "granularity": ...},
     "step": int, "demo": "" | "circle-10" | "circle-30"}

The app's "Beyond the paper" is ``refine`` and ``fold_orientation`` together, so a file must
have both on or both off; the app solves with ``ccd_aim`` least-squares and ``seed`` 0 only.
Version 1 files (``"settings"`` in the app's own fields, ``beyond`` for the two stages) still
open. Numbers are written as Python writes floats (the shortest text that reads back as the
same float), so that a reopened lesson solves exactly the saved problem.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import fields

import numpy as np

import dqfabrik
from dqfabrik.options import FIELDS, NAMES, Options

from .lesson import CCD_ORDERS, GRANULARITIES, START_CHOICES, Lesson, Settings
from .traceview import LESSON_METHODS

__all__ = [
    "MAX_BYTES", "VERSION", "builtin_lessons", "check", "dumps", "file_slug", "loads", "snapshot",
]  # fmt: skip

VERSION = 2
VERSIONS = (1, 2)
MAX_BYTES = 64_000
"""A lesson file is a few hundred bytes; anything larger is refused unread."""
DEMOS = ("", "circle-10", "circle-30")
_CHOICES = {"method": LESSON_METHODS, "start": START_CHOICES, "granularity": GRANULARITIES,
            "ccd_order": CCD_ORDERS, "compare_with": LESSON_METHODS,
            "compare_third": ("",) + LESSON_METHODS}  # fmt: skip
APP_FIELDS = ("compare", "compare_with", "compare_third", "paper_vs_beyond", "points", "closed",
              "start", "granularity")  # fmt: skip
"""The lesson's own fields beside the solver's options (version 2's ``"app"``)."""
_APP_FIXED = {"ccd_aim": "least-squares", "seed": 0}
"""Options the app does not offer: a file must have these values."""


def file_slug(text: str) -> str:
    """``text`` (a lesson's title, a robot's name) as part of a file name: lower case, letters
    and digits, runs of anything else as one ``-``."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "lesson"


def snapshot(lesson: Lesson, robot: str, title: str = "", note: str = "") -> dict:
    """The lesson on screen as a saved-lesson dict (version 2): the start pose it solves from,
    its options in dqfabrik's vocabulary, the app's fields and the step."""
    settings = lesson.settings
    return {
        "dqfabrik_lesson": VERSION,
        "title": title,
        "note": note,
        "robot": robot,
        "target": np.asarray(lesson.target, dtype=float).tolist(),
        "start_q": np.asarray(lesson.start_q(), dtype=float).tolist(),
        "options": settings.options().to_dict(),
        "app": {name: getattr(settings, name) for name in APP_FIELDS},
        "step": int(lesson.step),
        "demo": "",
    }


def dumps(data: dict) -> str:
    return json.dumps(data, indent=1)


def loads(text: str | bytes, robots: tuple[str, ...] | None = None) -> dict:
    """Parse and :func:`check` a lesson file's contents (``robots`` as for :func:`check`)."""
    if len(text) > MAX_BYTES:
        raise ValueError(f"a lesson file is at most {MAX_BYTES} bytes, this one is {len(text)}")
    try:
        data = json.loads(text)
    except (ValueError, UnicodeDecodeError) as exc:
        raise ValueError(f"not a lesson file (JSON: {exc})") from None
    return check(data, robots)


def _numbers(value: object, shape: tuple[int, ...], what: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be numbers") from None
    if arr.shape != shape or not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be {shape} finite numbers, got shape {arr.shape}")
    return arr


def _v1_settings(settings: object) -> dict:
    """A version-1 ``"settings"`` object (the app's fields, SI units) checked field by field."""
    if not isinstance(settings, dict):
        raise ValueError("settings must be an object")
    known = {f.name for f in fields(Settings)}
    clean = {}
    for key, value in settings.items():
        if key not in known:
            raise ValueError(f"unknown setting {key!r}")
        default = getattr(Settings(), key)
        if key in _CHOICES:
            if value not in _CHOICES[key]:
                raise ValueError(f"setting {key} must be one of {', '.join(_CHOICES[key])}")
        elif isinstance(default, bool):
            if not isinstance(value, bool):
                raise ValueError(f"setting {key} must be true or false")
        else:
            clean[key] = _number(key, value)
            continue
        clean[key] = value
    return clean


def _number(key: str, value: object) -> float | int:
    """A numeric option (SI units) inside the panel's range (:data:`dqfabrik.options.FIELDS`)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"setting {key} must be a number")
    field = FIELDS[key]  # the panel's range, in the panel's units
    try:
        field.si(field.shown(value) if not field.integer else value)
    except ValueError as exc:
        raise ValueError(f"setting {key} ({field.label.lower()}) {exc}") from None
    # The value itself, not its round trip through the panel's unit: a reopened lesson solves
    # with exactly the saved tolerance.
    return int(value) if field.integer else float(value)


def _v2_settings(options: object, app: object) -> dict:
    """Version 2's ``"options"`` (dqfabrik's vocabulary) and ``"app"`` as the lesson's
    :class:`~app.lesson.Settings` fields (``beyond`` derived from refine and fold_orientation)."""
    if not isinstance(options, dict):
        raise ValueError("options must be an object")
    unknown = sorted(set(options) - set(NAMES))
    if unknown:
        raise ValueError(f"unknown option {unknown[0]!r}")
    numbers = {k: _number(k, v) for k, v in options.items() if k in FIELDS}
    try:
        opt = Options.from_dict({**options, **numbers})
    except dqfabrik.DQFabrikError as exc:
        raise ValueError(f"options: {exc}") from None
    if opt.refine != opt.fold_orientation:
        raise ValueError(
            "options refine and fold_orientation must be both true (Beyond the paper) or both "
            "false (the paper's method): the app switches them together"
        )
    for key, value in _APP_FIXED.items():
        if getattr(opt, key) != value:
            raise ValueError(f"option {key} must be {value!r} (the app offers no other)")
    if not isinstance(app, dict):
        raise ValueError("app must be an object")
    unknown = sorted(set(app) - set(APP_FIELDS))
    if unknown:
        raise ValueError(f"unknown app field {unknown[0]!r}")
    clean = _v1_settings(app)
    if clean.get("compare") and clean.get("paper_vs_beyond"):
        raise ValueError("app fields compare and paper_vs_beyond cannot both be true")
    if clean.get("paper_vs_beyond") and opt.method not in ("fabrik", "ccd"):
        raise ValueError("app field paper_vs_beyond needs the method fabrik or ccd")
    if clean.get("points") and (opt.method != "fabrik" or clean.get("compare")
                                or clean.get("paper_vs_beyond")):  # fmt: skip
        raise ValueError("app field points needs the method fabrik and no comparison")
    for name in ("method", "orientation", "limits", "tol", "orientation_tol", "max_iter",
                 "ccd_order"):  # fmt: skip
        clean[name] = getattr(opt, name)
    clean["beyond"] = opt.refine
    return clean


def check(data: object, robots: tuple[str, ...] | None = None) -> dict:
    """A validated copy of a saved lesson, version 1 or 2 (``ValueError`` naming the bad field
    otherwise). Its ``"settings"`` are :class:`~app.lesson.Settings` fields.

    ``robots``: the robot names the app can show (default: the shipped ones).
    """
    version = data.get("dqfabrik_lesson") if isinstance(data, dict) else None
    if isinstance(version, bool) or version not in VERSIONS:
        raise ValueError('not a dqfabrik lesson (no "dqfabrik_lesson": 1 or 2)')
    robots = robots or tuple(dqfabrik.robots.names())
    robot = data.get("robot")
    if robot not in robots:
        raise ValueError(f"robot {robot!r} is not one of {', '.join(robots)}")
    target = _numbers(data.get("target"), (4, 4), "target")
    rot = target[:3, :3]
    if np.abs(rot @ rot.T - np.eye(3)).max() > 1e-6 or np.abs(target[3] - [0, 0, 0, 1]).max():
        raise ValueError("target must be a rigid (4, 4) pose")
    if np.linalg.norm(target[:3, 3]) > 100.0:
        raise ValueError("target is more than 100 m from the base")
    q = data.get("start_q")
    start_q = None if q is None else _numbers(q, (np.size(q),), "start_q")
    if version == 1:
        clean = _v1_settings(data.get("settings", {}))
    else:
        if "settings" in data:
            raise ValueError('a version 2 lesson has "options" and "app", not "settings"')
        clean = _v2_settings(data.get("options", {}), data.get("app", {}))
    step = data.get("step", 0)
    if isinstance(step, bool) or not isinstance(step, int) or step < 0:
        raise ValueError("step must be a whole number >= 0")
    demo = data.get("demo", "")
    if demo not in DEMOS:
        raise ValueError(f"demo must be one of {DEMOS}")
    text = {k: data.get(k, "") for k in ("title", "note")}
    for key, value in text.items():
        if not isinstance(value, str) or len(value) > 2000:
            raise ValueError(f"{key} must be text of at most 2000 characters")
    return {
        "dqfabrik_lesson": VERSION,
        **text,
        "robot": robot,
        "target": target,
        "start_q": start_q,
        "settings": clean,
        "step": step,
        "demo": demo,
    }


def _pose(position, rotation=None) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, 3] = position
    if rotation is not None:
        pose[:3, :3] = rotation
    return pose


def _turned_tip(chain: dqfabrik.Chain) -> np.ndarray:
    """The paper's Figure 7 target as the bench builds it: the start tip frame turned 90
    degrees about the base z axis, moved 0.15 m sideways and 0.15 m down."""
    from dqfabrik.bench.experiments import model_target

    return model_target(chain)


def builtin_lessons() -> dict[str, dict]:
    """The paper's situations, ready to open (title -> checked lesson)."""
    scara = dqfabrik.robots.load("scara")
    z = float(scara.fk(scara.default_q())[2, 3])
    paper = {"beyond": False, "start": "initial", "orientation": False, "tol": 0.01}
    out = {}

    def add(title, robot, target, settings, note, demo="", step=0):
        fields = Settings(**settings)  # the lesson's defaults, with these changes
        out[title] = check(
            {
                "dqfabrik_lesson": VERSION,
                "title": title,
                "note": note,
                "robot": robot,
                "target": np.asarray(target).tolist(),
                "options": fields.options().to_dict(),
                "app": {name: getattr(fields, name) for name in APP_FIELDS},
                "step": step,
                "demo": demo,
            }
        )

    add(
        "Fig. 4-5: one SCARA target, FABRIK vs CCD",
        "scara",
        _pose((-0.25, 0.25 * math.sqrt(3.0), z)),
        {**paper, "compare": True},
        "The paper's Figures 4 and 5: the error against iteration (the plot) and the pose of "
        "each iteration (the ghosts), both methods from zeros, tolerance 10 mm. FABRIK meets "
        "this target in fewer iterations than CCD: step through both side by side.",
    )
    add(
        "Fig. 5: a far SCARA target, where CCD is slow",
        "scara",
        _pose((0.68 * math.cos(math.radians(60)), 0.68 * math.sin(math.radians(60)), z)),
        {**paper, "compare": True},
        "Near full stretch (0.68 of the arm's 0.70 m) from the stretched start: CCD needs more "
        "than twice as many iterations as FABRIK here; in the plot, each of CCD's last sweeps "
        "gains less than 2 mm.",
    )
    add(
        "Near the base, where FABRIK is slow (Table 1)",
        "scara",
        _pose((0.09, 0.09, z)),
        {**paper, "compare": True, "tol": 0.001},
        "The paper saw FABRIK need more iterations near the base, and so does this target: "
        "FABRIK needs several times CCD's iterations. Watch how far each forward stage carries "
        "the base off its place (the thin orange line) before the backward stage brings it "
        "back.",
    )
    add(
        "SCARA target behind the base: limits pin both joints",
        "scara",
        _pose((0.25 * math.cos(math.radians(165)), 0.25 * math.sin(math.radians(165)), z)),
        {**paper, "tol": 0.001},
        "Behind the base the short way round is past the joint limits (+-170 deg): in the "
        "first attempt both joints end pinned at a limit and the error stops changing, so the "
        "solver restarts from a random pose and meets the target. Step to the restart and look "
        "at the joint bars.",
    )
    circle = {**paper, "compare": True}
    add(
        "Fig. 6: circle, points 10 deg apart",
        "scara",
        _pose((0.45, 0.2, z)),
        circle,
        "The paper's Figure 6: the target follows a circle; at each point each method starts "
        "from its previous answer. With points this close both methods meet every point; the "
        "line under Run circle counts each method's iterations per point, and at the end says "
        "which needed fewer.",
        demo="circle-10",
    )
    add(
        "Fig. 6: circle, points 30 deg apart",
        "scara",
        _pose((0.45, 0.2, z)),
        circle,
        "Points 30 degrees apart. The paper found FABRIK better than CCD here; the line under "
        "Run circle says what this app computes, point by point, and at the end which method "
        "needed fewer iterations per point. The steps show the first leg, from zeros to the "
        "circle.",
        demo="circle-30",
    )
    figure7 = {"beyond": False, "start": "initial", "orientation": True}
    intro = "The paper's Figure 7: the start tip frame turned 90 degrees about z, moved aside "
    notes = {
        "kuka_kr_z5": intro + "and down, on the KUKA whose joint 5 turns about z. The paper's "
        "method meets it in fewer iterations than on the KUKA whose joint 5 turns about y (the "
        "next lesson). In every iteration Algorithm 2 turns the wrist after the position "
        "passes: step through and watch the orientation rows.",
        "kuka_kr_y5": intro + "and down, on the KUKA whose joint 5 turns about y. The same "
        "target takes more iterations here than with joint 5 about z (the previous lesson).",
        "puma560": intro + "and down, on the PUMA. In the paper's method the first attempt "
        "puts the tip on the target, but the orientation error stops short of the 0.1 degree "
        "tolerance and stops changing (a stall), so the solver restarts from a random pose and "
        "converges; in the answer the wrist is almost straight (joint 5 within 1 degree of 0, "
        "a wrist singularity). Tick 'Beyond the paper': refine meets it without a restart.",
    }
    for robot, what in (
        ("kuka_kr_z5", "KUKA with joint 5 about z"),
        ("kuka_kr_y5", "KUKA with joint 5 about y"),
        ("puma560", "PUMA: the wrist singularity"),
    ):
        chain = dqfabrik.robots.load(robot)
        add(f"Fig. 7: {what}", robot, _turned_tip(chain), figure7, notes[robot])
    return out

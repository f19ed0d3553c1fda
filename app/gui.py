"""The control panel of one client: one function per folder, each returning its handles.

The functions only build widgets; :mod:`app.session` attaches the callbacks and
:mod:`app.lesson` decides what they mean. Units on the panel: mm and degrees.
"""

from __future__ import annotations

import html
import math
import re
from dataclasses import dataclass

import numpy as np
import viser

from dqfabrik.options import Stage

from .closedview import CLOSED_COLOR
from .fields import HINT
from .lesson import Settings, default_differences
from .plot import AUX_CLASS, Y_SCALE
from .pointview import POINT_COLOR
from .traceview import (
    LESSON_METHODS,
    METHOD_COLORS,
    METHOD_LABELS,
    STAGE_COLORS,
    STAGE_TITLES,
    css,
)

__all__ = [
    "CircleControls",
    "LessonControls",
    "ResultControls",
    "SetupControls",
    "SolverControls",
    "StepControls",
    "TargetControls",
    "circle_folder",
    "lesson_folder",
    "result_folder",
    "setup_folder",
    "solver_folder",
    "step_folder",
    "target_folder",
]

START_LABELS = {"arm": "the arm's pose (continuity)", "initial": "the initial pose (paper)"}
GRANULARITY_LABELS = {"iteration": "iteration", "stage": "stage", "joint": "joint turn"}
CCD_ORDER_LABELS = {"tip-first": "from the tip (paper)", "base-first": "from the base"}
PRESET_LABELS = {"near": "Near base", "mid": "Mid", "far": "Far", "unreachable": "Unreachable"}

INSTRUCTIONS = (
    "**Drag the gizmo** at the arm's tip: arrows move the target, rings turn it. While you "
    "drag, the arm follows. When you let go, the solver runs from the pose the drag began "
    "at: step through every iteration under *Iterations*, or press Play."
)

# The legend's helper series (markers, band edges) would only ever show NaN: hide them.
PAGE_CSS = f"<style>.u-legend .{AUX_CLASS} {{ display: none !important; }}</style>"


def _swatch(rgb: tuple[int, int, int], text: str, shape: str = "border-radius:2px") -> str:
    return (
        f'<span style="display:inline-block;width:0.9em;height:0.9em;background:{css(rgb)};'
        f'{shape};margin:0 0.3em 0 0.6em;vertical-align:middle"></span>{text}'
    )


def colour_key() -> str:
    """HTML: what the colours in the scene and the plot mean."""
    stages = "".join(
        _swatch(STAGE_COLORS[s], STAGE_TITLES[s]) for s in STAGE_COLORS if s != Stage.START.value
    )
    methods = "".join(_swatch(METHOD_COLORS[m], METHOD_LABELS[m]) for m in LESSON_METHODS)
    methods += _swatch(POINT_COLOR, "point FABRIK") + _swatch(CLOSED_COLOR, "closed form")
    marks = _swatch((255, 200, 0), "joint that turned most", "border-radius:50%") + _swatch(
        (255, 176, 0), "step shown (plot)", "border-radius:50%"
    )
    return (
        f'{PAGE_CSS}<div style="font-size:0.85em;line-height:1.7">'
        f"<b>Stages</b>{stages}<br><b>Methods</b>{methods} (compare: the other arms stand to "
        f"the right of the chosen method's, in the order chosen)<br>{marks}</div>"
    )


PROJECTOR_CSS = "<style>html { font-size: 21px !important; }</style>"
"""Mantine sizes everything in rem: a larger root font scales the whole panel for a room."""

CAPTION_ID = "dqf-caption"
"""The DOM id of projector mode's caption (in its step panel)."""
STEP_BAR = ("◀ Prev", "Play / Pause", "Next ▶")
"""Projector mode's step bar, one row (:data:`app.projector.KEYS` press the same buttons)."""
PROJECTOR_KEYS = "N or Page Down: next step, B or Page Up: back, P: play or pause"
STEP_PANEL_WIDTH = 820
"""Pixels: the step panel and the control panel (384 px, at the right) side by side fit in a
window 1,280 px wide."""


@dataclass
class ProjectorControls:
    panel: viser.PanelHandle
    caption: viser.GuiHtmlHandle
    bar: viser.GuiButtonGroupHandle


def projector_panel(gui: viser.GuiApi) -> ProjectorControls:
    """Projector mode's own window at the bottom left of the 3D view: the step's caption and a
    step bar, shown while projector mode is on. It stays when the control panel is collapsed
    (its own header minimises it)."""
    panel = gui.add_panel(visible=False)
    with panel.add_tab("Step", viser.Icon.PRESENTATION):
        caption = gui.add_html("")
        bar = gui.add_button_group("Steps", STEP_BAR, hint=f"Keys: {PROJECTOR_KEYS}")
    panel.float(x=16, y=-16, width=STEP_PANEL_WIDTH)
    return ProjectorControls(panel, caption, bar)


def caption_html(text: str) -> str:
    """The caption (plain text, lines split by newlines) as HTML under :data:`CAPTION_ID`,
    with projector mode's larger text: the step window keeps it while the control panel is
    collapsed (viser unmounts a collapsed panel's content, its style element too)."""
    return (
        f'{PROJECTOR_CSS}<div id="{CAPTION_ID}" style="white-space:pre-line;font-size:1.05em;'
        f'line-height:1.4;padding:0 0.6em">{html.escape(text)}</div>'
    )


@dataclass
class LessonControls:
    instructions: viser.GuiMarkdownHandle
    key: viser.GuiHtmlHandle
    status: viser.GuiMarkdownHandle
    beyond: viser.GuiButtonHandle
    side_by_side: viser.GuiButtonHandle
    projector: viser.GuiCheckboxHandle
    style: viser.GuiHtmlHandle


def beyond_label(offer: dict[str, int]) -> str:
    """The one-click button's label: what Beyond the paper would take, per method."""
    its = ", ".join(f"{METHOD_LABELS[m]} {n} it" for m, n in offer.items())
    return f"Switch on Beyond the paper ({its})"


def lesson_folder(gui: viser.GuiApi) -> LessonControls:
    """What to do, the colour key, why a target was not met, and the projector switch."""
    with gui.add_folder("Lesson"):
        instructions = gui.add_markdown(INSTRUCTIONS)
        key = gui.add_html(colour_key())
        status = gui.add_markdown("")
        beyond = gui.add_button(
            "Switch on Beyond the paper",
            icon=viser.Icon.BULB,
            visible=False,
            hint="Re-run this target from the same start with the refine stage and the folded "
            "passes (the panel's Beyond the paper)",
        )
        side_by_side = gui.add_button(
            "Show both side by side",
            icon=viser.Icon.COLUMNS,
            visible=False,
            hint="The paper's method and Beyond the paper on this target from the same start, "
            "side by side, stepped together (the panel's Compare paper and beyond)",
        )
        projector = gui.add_checkbox(
            "Projector",
            False,
            hint="Large text, and the step with a step bar in a window of its own at the bottom "
            f"left (keys: {PROJECTOR_KEYS}); the control panel collapses with a click on its "
            "header",
        )
        style = gui.add_html("")
    return LessonControls(instructions, key, status, beyond, side_by_side, projector, style)


STEP_ID = "dqf-step"
"""The DOM id of the step sentence (the browser tests read it there)."""


def _inline(text: str) -> str:
    """A sentence's markdown (``**bold**``, ``*italics*``) as escaped HTML."""
    body = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", html.escape(text))
    return re.sub(r"\*(.+?)\*", r"<i>\1</i>", body)


def step_html(text: str) -> str:
    """The step sentence (markdown with ``**bold**`` only) as HTML under :data:`STEP_ID`."""
    return f'<div id="{STEP_ID}" style="font-size:0.9em;line-height:1.45">{_inline(text)}</div>'


NO_THIRD = "none"
"""The third arm's choice for no third arm."""

CLOSED_ID = "dqf-closed"
"""The HTML id of the closed-form paragraph (browser tests read it)."""


def closed_html(text: str) -> str:
    """The closed-form paragraph (markdown, ``**bold**`` only) under :data:`CLOSED_ID`."""
    if not text:
        return ""
    return (
        f'<div id="{CLOSED_ID}" style="font-size:0.9em;line-height:1.45;border-left:3px solid '
        f'{css(CLOSED_COLOR)};padding-left:6px">{_inline(text)}</div>'
    )


POINTS_ID = "dqf-points"
"""The HTML id of point FABRIK's paragraph and table (browser tests read it)."""


def points_html(text: str, rows: list[list[str]]) -> str:
    """Point FABRIK's paragraph (markdown, ``**bold**`` only) and its per-joint table under
    :data:`POINTS_ID`; empty when point FABRIK is off."""
    if not text:
        return ""
    cell = 'style="padding:1px 6px;text-align:right"'
    head = "".join(
        f"<th {cell}>{h}</th>"
        for h in ("joint", "link turn", "its axis off the joint's", "past the limit")
    )
    lines = "".join(
        "<tr>" + "".join(f"<td {cell}>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows
    )
    return (
        f'<div id="{POINTS_ID}" style="font-size:0.9em;line-height:1.45;border-left:3px solid '
        f'{css(POINT_COLOR)};padding-left:6px">{_inline(text)}'
        f'<table style="font-size:0.95em;margin-top:4px"><tr>{head}</tr>{lines}</table>'
        '<div style="opacity:0.75">Degrees; –: the link has no length or does not turn.</div>'
        "</div>"
    )


@dataclass
class StepControls:
    step: viser.GuiSliderHandle
    prev: viser.GuiButtonHandle
    play: viser.GuiButtonHandle
    next: viser.GuiButtonHandle
    text: viser.GuiHtmlHandle
    granularity: viser.GuiDropdownHandle
    speed: viser.GuiSliderHandle
    ghosts: viser.GuiCheckboxHandle
    count: viser.GuiSliderHandle
    points: viser.GuiHtmlHandle
    closed: viser.GuiHtmlHandle


def step_folder(gui: viser.GuiApi) -> StepControls:
    """The step slider (a stage per step; an iteration per step when comparing), prev, play,
    next, what the step does, and the ghosts of earlier iterations."""
    with gui.add_folder("Iterations"):
        step = gui.add_slider("Step", min=0, max=1, step=1, initial_value=0)
        prev = gui.add_button("Prev", icon=viser.Icon.PLAYER_TRACK_PREV)
        play = gui.add_button("Play", icon=viser.Icon.PLAYER_PLAY)
        nxt = gui.add_button("Next", icon=viser.Icon.PLAYER_TRACK_NEXT)
        text = gui.add_html(step_html(""))
        points = gui.add_html("", visible=False)
        closed = gui.add_html("", visible=False)
        granularity = gui.add_dropdown(
            "Step by",
            tuple(GRANULARITY_LABELS.values()),
            initial_value=GRANULARITY_LABELS["stage"],
            hint="A whole iteration, a stage (forward, backward, orientation, a CCD sweep), "
            "or one joint's turn",
        )
        speed = gui.add_slider("Play (steps/s)", min=0.5, max=20.0, step=0.5, initial_value=3.0)
        ghosts = gui.add_checkbox("Show ghosts", True, hint="Earlier iterations, fading out")
        count = gui.add_slider("Ghosts (max)", min=1, max=20, step=1, initial_value=6)
    return StepControls(
        step, prev, play, nxt, text, granularity, speed, ghosts, count, points, closed
    )


@dataclass
class ResultControls:
    readout: viser.GuiHtmlHandle
    plot: viser.GuiUplotHandle
    plot_key: viser.GuiMarkdownHandle
    compiling: viser.GuiMarkdownHandle


def plot_axes() -> tuple[dict, dict]:
    """x: whole iterations; y: error on a log axis, titled with its units."""
    whole = (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000)
    decades = tuple(10.0**k for k in range(-3, 5))
    return (
        {"label": "iteration", "incrs": whole},
        {
            "label": "error (mm, °) · joint travel (°)",
            "size": 52,
            "splits": decades,
            "values": ("0.001", "0.01", "0.1", "1", "10", "100", "1000", "10⁴"),
        },
    )


def plot_scales(x_max: float) -> dict[str, dict]:
    """x: iterations 0 to ``x_max``; y: the error axis (log-like; NaN samples draw nothing)."""
    return {
        "x": {"time": False, "auto": False, "range": (0.0, max(float(x_max), 1.0))},
        "y": dict(Y_SCALE),
    }


def result_folder(gui: viser.GuiApi) -> ResultControls:
    """The result table (one colour per method) and the error curves."""
    with gui.add_folder("Result"):
        compiling = gui.add_markdown("", visible=False)
        readout = gui.add_html("")
        plot = gui.add_uplot(
            data=(np.array([0.0, 1.0]), np.full(2, np.nan)),
            series=({"label": "iteration"}, {"label": "position (mm)"}),
            scales=plot_scales(1.0),
            axes=plot_axes(),
            title="Error after each iteration",
            aspect=1.2,
            padding=(14, 18, 0, 4),
        )
        plot_key = gui.add_markdown(
            "Dotted: each iteration's joint travel (every joint's turn added up, degrees). "
            "Bar along the top: refine's iterations (beyond the paper); a dot at the top in the "
            "method's colour: a restart; yellow dot: the step shown. Thin line in the scene: "
            "the tip's path."
        )
    return ResultControls(readout, plot, plot_key, compiling)


@dataclass
class SetupControls:
    robot: viser.GuiDropdownHandle
    info: viser.GuiMarkdownHandle
    method: viser.GuiDropdownHandle
    compare: viser.GuiCheckboxHandle
    compare_with: viser.GuiDropdownHandle
    compare_third: viser.GuiDropdownHandle
    paper_vs_beyond: viser.GuiCheckboxHandle
    points: viser.GuiCheckboxHandle
    closed: viser.GuiCheckboxHandle
    beyond: viser.GuiCheckboxHandle
    message: viser.GuiMarkdownHandle


def setup_folder(
    gui: viser.GuiApi, labels: list[str], initial: str, settings: Settings
) -> SetupControls:
    """Robot, method, compare mode and the switch to the beyond-the-paper stages."""
    with gui.add_folder("Robot and method"):
        robot = gui.add_dropdown("Robot", tuple(labels), initial_value=initial)
        info = gui.add_markdown("")
        method = gui.add_dropdown(
            "Method",
            tuple(METHOD_LABELS[m] for m in LESSON_METHODS),
            initial_value=METHOD_LABELS[settings.method],
        )
        compare = gui.add_checkbox(
            "Compare methods",
            settings.compare,
            hint="The method and one or two others from the same start pose, side by side, "
            "stepped together by iteration",
        )
        compare_with = gui.add_dropdown(
            "Compare with",
            tuple(METHOD_LABELS[m] for m in LESSON_METHODS),
            initial_value=METHOD_LABELS[settings.compare_with],
            hint="The second arm, beside the first",
        )
        compare_third = gui.add_dropdown(
            "Third arm",
            (NO_THIRD,) + tuple(METHOD_LABELS[m] for m in LESSON_METHODS),
            initial_value=METHOD_LABELS.get(settings.compare_third, NO_THIRD),
            hint="A third method beside the other two, or none",
        )
        paper_vs_beyond = gui.add_checkbox(
            "Compare paper and beyond",
            settings.paper_vs_beyond,
            hint="The chosen method as the paper gives it and with Beyond the paper's stages, "
            "from the same start pose, side by side, stepped together",
        )
        points = gui.add_checkbox(
            "Point FABRIK beside",
            settings.points,
            hint="Original FABRIK (joint positions as points, no joint axes) drawn over DQ "
            "FABRIK's arm from the same start, stepped together: why the paper needed the "
            "axis-aware form",
        )
        closed = gui.add_checkbox(
            "Closed-form solutions",
            settings.closed,
            hint="Every solution of the target pose by Paden-Kahan subproblems, where the arm "
            "has a shoulder point and a spherical wrist (PUMA 560), drawn as faint arms",
        )
        beyond = gui.add_checkbox(
            "Beyond the paper",
            settings.beyond,
            hint="FABRIK carries the target's whole frame through both stages, and a refine "
            "stage (damped least squares) closes the last part; off: the paper's method",
        )
        message = gui.add_markdown("", visible=False)  # why a choice above was refused
    return SetupControls(
        robot, info, method, compare, compare_with, compare_third, paper_vs_beyond, points,
        closed, beyond, message,
    )  # fmt: skip


@dataclass
class TargetControls:
    position: viser.GuiVector3Handle
    rpy: viser.GuiVector3Handle
    message: viser.GuiMarkdownHandle
    snap: viser.GuiButtonHandle
    presets: dict[str, viser.GuiButtonHandle]
    form: viser.GuiFormHandle


def target_folder(gui: viser.GuiApi) -> TargetControls:
    """Typed target pose (kept in sync with the gizmo), snap and preset buttons. The pose
    fields sit in a form of their own: Enter or leaving them commits them (:mod:`app.fields`)."""
    with gui.add_folder("Target"):
        with gui.add_form(None) as form:
            position = gui.add_vector3("Position (m)", (0.0, 0.0, 0.0), step=0.001, hint=HINT)
            rpy = gui.add_vector3(
                "Roll/pitch/yaw (°)", (0.0, 0.0, 0.0), step=0.1,
                hint=f"URDF convention: Rz Ry Rx. {HINT}",
            )  # fmt: skip
            message = gui.add_markdown("", visible=False)
        snap = gui.add_button("Snap to end effector", icon=viser.Icon.TARGET)
        presets = {key: gui.add_button(label) for key, label in PRESET_LABELS.items()}
    return TargetControls(position, rpy, message, snap, presets, form)


@dataclass
class SolverControls:
    start: viser.GuiDropdownHandle
    tol_mm: viser.GuiNumberHandle
    orientation_tol_deg: viser.GuiNumberHandle
    max_iter: viser.GuiNumberHandle
    limits: viser.GuiCheckboxHandle
    orientation: viser.GuiCheckboxHandle
    ccd_order: viser.GuiDropdownHandle
    messages: dict[str, viser.GuiMarkdownHandle]
    forms: dict[str, viser.GuiFormHandle]


def solver_folder(gui: viser.GuiApi, settings: Settings) -> SolverControls:
    """Start pose, tolerances, budget and the switches; a message line under each number.
    Each number sits in a form of its own with its message: Enter or leaving the field commits
    it (:mod:`app.fields`)."""
    messages, forms = {}, {}
    with gui.add_folder("Solver settings"):
        start = gui.add_dropdown(
            "Start from", tuple(START_LABELS.values()), initial_value=START_LABELS[settings.start]
        )
        with gui.add_form(None) as forms["tol_mm"]:
            tol_mm = gui.add_number("Tolerance (mm)", settings.tol * 1e3, step=0.01, hint=HINT)
            messages["tol_mm"] = gui.add_markdown("", visible=False)
        with gui.add_form(None) as forms["orientation_tol_deg"]:
            ori = gui.add_number(
                "Orient. tol. (°)", round(math.degrees(settings.orientation_tol), 4), step=0.01,
                hint=HINT,
            )  # fmt: skip
            messages["orientation_tol_deg"] = gui.add_markdown("", visible=False)
        with gui.add_form(None) as forms["max_iter"]:
            max_iter = gui.add_number("Max iterations", settings.max_iter, step=1, hint=HINT)
            messages["max_iter"] = gui.add_markdown("", visible=False)
        limits = gui.add_checkbox("Joint limits", settings.limits)
        orientation = gui.add_checkbox("Orientation control", settings.orientation)
        messages["orientation"] = gui.add_markdown("", visible=False)
        ccd_order = gui.add_dropdown(
            "CCD sweep",
            tuple(CCD_ORDER_LABELS.values()),
            initial_value=CCD_ORDER_LABELS[settings.ccd_order],
            hint="The order CCD turns the joints in each sweep",
        )
        differences = default_differences()
        if differences:
            gui.add_markdown(f"<small>{differences}</small>")
    return SolverControls(
        start, tol_mm, ori, max_iter, limits, orientation, ccd_order, messages, forms
    )


@dataclass
class CircleControls:
    spacing: viser.GuiDropdownHandle
    run: viser.GuiButtonHandle
    clear: viser.GuiButtonHandle
    status: viser.GuiMarkdownHandle


SPACINGS = {"10°": 10.0, "30°": 30.0}


def circle_folder(gui: viser.GuiApi) -> CircleControls:
    """The paper's Figure 6: the target follows a circle, both methods leave a trail."""
    with gui.add_folder("Circle demo (Fig. 6)", expand_by_default=False):
        spacing = gui.add_dropdown("Points apart", tuple(SPACINGS), initial_value="30°")
        run = gui.add_button("Run circle", icon=viser.Icon.PLAYER_PLAY)
        clear = gui.add_button("Clear trails", icon=viser.Icon.TRASH)
        status = gui.add_markdown(
            "The target steps round a circle the arm can follow (positions only, as in the "
            "paper's Figure 6). FABRIK (blue trail) and CCD (red trail) both start from the "
            "arm's pose, then each from its own previous answer; the trails follow the tip "
            "through every iteration."
        )
    return CircleControls(spacing, run, clear, status)


@dataclass
class LessonsControls:
    choice: viser.GuiDropdownHandle
    open: viser.GuiButtonHandle
    note: viser.GuiMarkdownHandle
    save: viser.GuiButtonHandle
    upload: viser.GuiUploadButtonHandle
    export: viser.GuiButtonHandle
    export_meshes: viser.GuiButtonHandle
    picture: viser.GuiButtonHandle
    plot_picture: viser.GuiButtonHandle


EXPORT_MESHES = "Export with meshes (HTML)"
"""The button that exports the lesson with its robot's mesh files (shown for such robots)."""


def lessons_folder(gui: viser.GuiApi, titles: list[str]) -> LessonsControls:
    """The paper's situations to open, and saving / opening a lesson as a file."""
    with gui.add_folder("Lessons (the paper's situations)", expand_by_default=False):
        choice = gui.add_dropdown("Situation", tuple(titles), initial_value=titles[0])
        open_ = gui.add_button("Open this situation", icon=viser.Icon.SCHOOL)
        note = gui.add_markdown("")
        save = gui.add_button(
            "Save this lesson", icon=viser.Icon.DOWNLOAD,
            hint="Robot, target, start pose, settings and step, as a JSON file",
        )  # fmt: skip
        upload = gui.add_upload_button(
            "Open a lesson file", icon=viser.Icon.UPLOAD, mime_type="application/json"
        )
        export = gui.add_button(
            "Export this lesson (HTML)", icon=viser.Icon.FILE_EXPORT,
            hint="One page that plays this lesson's steps from disk, with no server and no "
            "network (python -m app export); a robot's meshes drawn as their bounding boxes",
        )  # fmt: skip
        export_meshes = gui.add_button(
            EXPORT_MESHES, icon=viser.Icon.FILE_EXPORT, visible=False,
            hint="The same page with this robot's mesh files in it: larger, and whoever has "
            "the file has the meshes (python -m app export --meshes)",
        )  # fmt: skip
        picture = gui.add_button(
            "Picture of the 3D view (PNG)", icon=viser.Icon.PHOTO,
            hint="The scene as this tab shows it now, 1280x720, for a slide",
        )  # fmt: skip
        plot_picture = gui.add_button(
            "Picture of the error plot (PNG)", icon=viser.Icon.CHART_LINE,
            hint="The error curves of this lesson, for a slide (needs matplotlib)",
        )  # fmt: skip
    return LessonsControls(
        choice, open_, note, save, upload, export, export_meshes, picture, plot_picture
    )


@dataclass
class JointControls:
    folder: viser.GuiFolderHandle
    bars: viser.GuiHtmlHandle
    sliders: list[viser.GuiSliderHandle]
    use_start: viser.GuiButtonHandle | None
    use_target: viser.GuiButtonHandle | None


def joints_folder(gui: viser.GuiApi) -> JointControls:
    """Each joint's angle against its limits for the step shown; teach sliders come with the
    robot (:func:`teach_controls`)."""
    folder = gui.add_folder("Joints (teach)")
    with folder:
        bars = gui.add_html("")
    return JointControls(folder, bars, [], None, None)


def teach_controls(gui: viser.GuiApi, joints: JointControls, chain) -> None:
    """(Re)build the teach sliders of ``chain`` (degrees, within each joint's limits) and the
    buttons that use the taught pose."""
    for handle in [*joints.sliders, joints.use_start, joints.use_target]:
        if handle is not None:
            handle.remove()
    sliders = []
    with joints.folder:
        for j, name in enumerate(chain.joint_names):
            lo, hi = float(chain.lower[j]), float(chain.upper[j])
            if not (math.isfinite(lo) and math.isfinite(hi)):
                lo, hi = -math.pi, math.pi
            q0 = float(chain.clip(chain.default_q())[j])
            sliders.append(
                gui.add_slider(
                    name, min=round(math.degrees(lo), 1), max=round(math.degrees(hi), 1),
                    step=0.5, initial_value=round(math.degrees(q0), 1),
                )
            )  # fmt: skip
        joints.use_start = gui.add_button("Use as start pose", icon=viser.Icon.PLAYER_PLAY)
        joints.use_target = gui.add_button("Use as target", icon=viser.Icon.TARGET)
    joints.sliders = sliders

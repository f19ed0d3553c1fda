"""The control panel of one client: one function per folder, each returning its handles.

The functions only build widgets; :mod:`app.session` attaches the callbacks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser
import viser.uplot

from .runner import ERROR_FLOOR, METHOD_COLORS, METHOD_LABELS, METHODS, Settings

__all__ = [
    "CircleControls",
    "ResultControls",
    "SetupControls",
    "SolverControls",
    "StepControls",
    "TargetControls",
    "circle_folder",
    "result_folder",
    "read_settings",
    "solver_folder",
    "step_folder",
    "setup_folder",
    "target_folder",
]

START_LABELS = {True: "previous solution (continuity)", False: "initial pose (paper)"}
PRESETS = ("Near base", "Far", "Unreachable")
STEP_BUTTONS = ("◀ Prev", "Play", "Next ▶")
PLOT_FLOOR = float(np.log10(ERROR_FLOOR))


def _css(rgb: tuple[int, int, int]) -> str:
    return "#{:02x}{:02x}{:02x}".format(*rgb)


@dataclass
class SetupControls:
    robot: viser.GuiDropdownHandle
    info: viser.GuiMarkdownHandle
    method: viser.GuiDropdownHandle
    compare: viser.GuiCheckboxHandle


def setup_folder(
    gui: viser.GuiApi, labels: list[str], initial: str, settings: Settings
) -> SetupControls:
    """Robot choice (the shipped ones and a ``--robot`` file), method and compare mode."""
    with gui.add_folder("Robot and method"):
        robot = gui.add_dropdown("Robot", tuple(labels), initial_value=initial)
        info = gui.add_markdown("")
        method = gui.add_dropdown(
            "Method",
            tuple(METHOD_LABELS[m] for m in METHODS),
            initial_value=METHOD_LABELS[settings.method],
        )
        compare = gui.add_checkbox(
            "Compare FABRIK + CCD",
            settings.compare,
            hint="Solve with both; the other method is overlaid in red",
        )
    return SetupControls(robot, info, method, compare)


@dataclass
class TargetControls:
    position: viser.GuiVector3Handle
    rpy: viser.GuiVector3Handle
    snap: viser.GuiButtonHandle
    presets: viser.GuiButtonGroupHandle


def target_folder(gui: viser.GuiApi) -> TargetControls:
    """Typed target pose (kept in sync with the gizmo), snap and preset buttons."""
    with gui.add_folder("Target"):
        position = gui.add_vector3("Position (m)", (0.0, 0.0, 0.0), step=0.001)
        rpy = gui.add_vector3(
            "Roll/pitch/yaw (°)", (0.0, 0.0, 0.0), step=0.1, hint="URDF convention: Rz Ry Rx"
        )
        snap = gui.add_button("Snap to end effector", icon=viser.Icon.TARGET)
        presets = gui.add_button_group("Presets", PRESETS)
    return TargetControls(position, rpy, snap, presets)


@dataclass
class SolverControls:
    start: viser.GuiDropdownHandle
    tol_mm: viser.GuiNumberHandle
    tol_mrad: viser.GuiNumberHandle
    max_iter: viser.GuiNumberHandle
    limits: viser.GuiCheckboxHandle
    orientation: viser.GuiCheckboxHandle
    paper_only: viser.GuiCheckboxHandle


def read_settings(setup: SetupControls, solver: SolverControls) -> Settings:
    """The panel's values as :class:`~app.runner.Settings`."""
    method = next(m for m in METHODS if METHOD_LABELS[m] == setup.method.value)
    return Settings(
        method=method,
        compare=bool(setup.compare.value),
        tol=float(solver.tol_mm.value) * 1e-3,
        orientation_tol=float(solver.tol_mrad.value) * 1e-3,
        max_iter=int(solver.max_iter.value),
        limits=bool(solver.limits.value),
        orientation=bool(solver.orientation.value),
        paper_only=bool(solver.paper_only.value),
        continuity=solver.start.value == START_LABELS[True],
    )


def solver_folder(gui: viser.GuiApi, settings: Settings) -> SolverControls:
    """Start pose, tolerances, budget and the switches."""
    with gui.add_folder("Solver settings"):
        start = gui.add_dropdown(
            "Start from",
            tuple(START_LABELS.values()),
            initial_value=START_LABELS[settings.continuity],
        )
        tol_mm = gui.add_number("Tolerance (mm)", settings.tol * 1e3, min=1e-3, step=0.01)
        tol_mrad = gui.add_number(
            "Orient. tol (mrad)", settings.orientation_tol * 1e3, min=1e-3, step=0.01
        )
        max_iter = gui.add_number("Max iterations", settings.max_iter, min=1, max=5000, step=1)
        limits = gui.add_checkbox("Joint limits", settings.limits)
        orientation = gui.add_checkbox("Orientation control", settings.orientation)
        paper_only = gui.add_checkbox(
            "Paper only",
            settings.paper_only,
            hint="refine=False, fold_orientation=False: the paper's method as written",
        )
    return SolverControls(start, tol_mm, tol_mrad, max_iter, limits, orientation, paper_only)


@dataclass
class StepControls:
    step: viser.GuiSliderHandle
    buttons: viser.GuiButtonGroupHandle
    text: viser.GuiMarkdownHandle
    ghosts: viser.GuiCheckboxHandle
    count: viser.GuiSliderHandle


def step_folder(gui: viser.GuiApi) -> StepControls:
    """The step slider (one trace row per step), prev/play/next, what the step does, ghosts."""
    with gui.add_folder("Iterations"):
        step = gui.add_slider("Step", min=0, max=1, step=1, initial_value=0)
        buttons = gui.add_button_group("Steps", STEP_BUTTONS)
        text = gui.add_markdown("")
        ghosts = gui.add_checkbox("Show ghosts", True)
        count = gui.add_slider("Ghosts (max)", min=1, max=40, step=1, initial_value=12)
    return StepControls(step, buttons, text, ghosts, count)


def plot_scales(x_max: float) -> dict[str, viser.uplot.Scale]:
    """The error plot's axes: iterations ``0..x_max``; log10 errors from the floor to 10."""
    return {
        "x": viser.uplot.Scale(time=False, auto=False, range=(0.0, float(x_max))),
        # Fixed: uPlot's auto range does not skip NaN gaps on a linear axis.
        "y": viser.uplot.Scale(auto=False, range=(PLOT_FLOOR, 1.0)),
    }


@dataclass
class ResultControls:
    readout: viser.GuiMarkdownHandle
    plot: viser.GuiUplotHandle


def result_folder(gui: viser.GuiApi) -> ResultControls:
    """Per-method readout and the error curves (log scale) against iteration."""
    with gui.add_folder("Result"):
        readout = gui.add_markdown("")
        series = [viser.uplot.Series(label="iteration")]
        for m in METHODS:
            colour = _css(METHOD_COLORS[m])
            series.append(
                viser.uplot.Series(
                    label=f"{METHOD_LABELS[m]} pos", stroke=colour, width=2, spanGaps=True
                )
            )
            series.append(
                viser.uplot.Series(
                    label=f"{METHOD_LABELS[m]} ori",
                    stroke=colour,
                    width=1.5,
                    dash=(6.0, 4.0),
                    spanGaps=True,
                )
            )
        series.append(
            viser.uplot.Series(
                label="step",
                stroke="#ffb000",
                width=0,
                points={"show": True, "size": 9, "fill": "#ffb000", "stroke": "#000000"},
            )
        )
        empty = tuple(np.array([0.0, 1.0]) for _ in range(len(series)))
        plot = gui.add_uplot(
            data=tuple(np.full(2, np.nan) if i else e for i, e in enumerate(empty)),
            series=tuple(series),
            scales=plot_scales(1.0),
            title="log10 error vs iteration (-3 = 1 mm, 1 mrad)",
            aspect=1.3,
        )
    return ResultControls(readout, plot)


@dataclass
class CircleControls:
    spacing: viser.GuiDropdownHandle
    radius: viser.GuiNumberHandle
    run: viser.GuiButtonHandle
    clear: viser.GuiButtonHandle
    status: viser.GuiMarkdownHandle


def circle_folder(gui: viser.GuiApi, radius: float) -> CircleControls:
    """The paper's Figure 6: the target follows a circle, both methods leave a trail."""
    with gui.add_folder("Circle demo (Fig. 6)", expand_by_default=False):
        spacing = gui.add_dropdown("Points apart", ("10°", "30°"), initial_value="30°")
        radius_h = gui.add_number("Radius (m)", round(radius, 3), min=0.01, max=2.0, step=0.01)
        run = gui.add_button("Run circle", icon=viser.Icon.PLAYER_PLAY)
        clear = gui.add_button("Clear trails", icon=viser.Icon.TRASH)
        status = gui.add_markdown(
            "FABRIK (blue) and CCD (red) each start from their previous answer; the trails "
            "follow the tip through every iteration."
        )
    return CircleControls(spacing, radius_h, run, clear, status)

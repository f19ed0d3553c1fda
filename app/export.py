"""A lesson out of the server: one self-contained HTML page that plays its convergence.

The lesson is opened in a session of its own on a viser server that listens on 127.0.0.1 and
that no browser ever joins; viser's scene recording (``ViserServer.get_scene_serializer``)
takes the scene as the lesson draws it, step after step, with a pause between steps
(``insert_sleep``), and ``StateSerializer.as_html`` wraps the recording with viser's own client
into one page that plays it from disk: the arm (both arms in a comparison), the ghosts and
the stage colours, the target and the reach sphere, and the step's sentence as a caption in
the scene. Nothing in the page is fetched; the panel is no part of a recording.

What the file holds is the scene's messages: the robot's geometry once, then per step the
joint poses, ghosts and skeletons that changed, and the caption; the number of steps sets the
size (``steps="iterations"`` keeps one per iteration). A shipped robot's links are primitives.
A lesson on a URDF of the lecturer's own names it by its label (``robot``, a
:class:`~app.robot.RobotSpec` from :func:`~app.robot.spec_from_arg`, says which file): its links
drawn from mesh files are drawn as the meshes' bounding boxes, unless ``meshes=True`` embeds
the meshes (the summary then says what they add to the file). No path of the lecturer's machine
goes into the page: scene nodes are named after links, and a mesh keeps neither its file's
name nor what the file says of itself (:func:`app.robot.load_urdf_with_meshes`).
"""

from __future__ import annotations

import contextlib
import dataclasses
import html as html_module
import io
import re
import textwrap
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import viser

from .lessons import builtin_lessons, file_slug, loads
from .robot import RobotSpec, load_robot, shipped_specs, spec_from_arg
from .session import PICTURE_SIZE, Session

__all__ = [
    "NotebookView",
    "Recording",
    "STEP_CHOICES",
    "lesson_from",
    "lesson_robot",
    "main",
    "make_lesson",
    "page_note",
    "record",
    "save_picture",
    "save_plot",
    "show",
]

STEP_CHOICES = ("all", "iterations")
"""What the recording plays: every step of the lesson's slider, or one step per iteration."""


@dataclass(frozen=True)
class Recording:
    """An exported lesson: the page, and what it holds."""

    html: str
    title: str
    steps: int
    seconds: float
    step: int = 0  # the first step it shows
    mesh_links: tuple[str, ...] = ()  # links of the robot drawn from mesh files
    meshes: bool = False  # those meshes embedded (else their bounding boxes)
    size_without_meshes: int = 0  # with meshes embedded: the same page with the boxes

    @property
    def size(self) -> int:
        """The page's size in bytes."""
        return len(self.html.encode())

    @property
    def mesh_bytes(self) -> int:
        """What the embedded meshes add to the page (bytes; 0 when none are embedded): its
        size less that of the same page with the meshes' bounding boxes instead."""
        return self.size - self.size_without_meshes if self.meshes and self.mesh_links else 0

    def mesh_note(self, include: str = "--meshes") -> str:
        """What became of the robot's meshes; ``include`` names the way to embed them."""
        n = len(self.mesh_links)
        if not n:
            return "no meshes: every link drawn is a primitive (a box, cylinder or sphere)"
        links = "1 link" if n == 1 else f"{n} links"
        if not self.meshes:
            boxes = "the bounding box of its mesh" if n == 1 else "their meshes' bounding boxes"
            return f"meshes left out, {links} drawn as {boxes} ({include} embeds them)"
        return (
            f"the meshes of {links} embedded, {self.mesh_bytes / 1e6:.2f} MB of the file "
            f"({self.mesh_bytes:,} bytes more than without them)"
        )

    def summary(self) -> str:
        """One line for the terminal: what was written."""
        return (
            f"{self.title or 'lesson'}: {self.steps} steps, {self.seconds:.1f} s of playback, "
            f"{self.size / 1e6:.2f} MB; {self.mesh_note()}"
        )


def page_note(name: str, rec: Recording) -> str:
    """What the page says once it has sent the exported lesson ``rec`` as the file ``name``."""
    from .gui import EXPORT_MESHES

    return (
        f"*Exported {name}: {rec.steps} steps, {rec.size / 1e6:.2f} MB; "
        f"{rec.mesh_note(include=repr(EXPORT_MESHES))}. It plays from disk in a browser, with "
        "no server.*"
    )


def make_lesson(
    robot: str | RobotSpec,
    target: object,
    *,
    start_q: object = None,
    title: str = "",
    note: str = "",
    step: int = 0,
    **settings: object,
) -> dict:
    """A checked lesson built in Python, no server: a shipped ``robot``'s name (or the
    :class:`~app.robot.RobotSpec` of a URDF, :func:`~app.robot.spec_from_arg`), a ``(4, 4)``
    ``target`` pose in its base frame (m), the start pose ``start_q`` (rad; default the
    robot's initial pose) and :class:`~app.lesson.Settings` fields (SI units: ``tol`` in m,
    ``orientation_tol`` in rad), checked as a lesson file is."""
    import numpy as np

    import dqfabrik

    from .lesson import Settings
    from .lessons import APP_FIELDS, VERSION, check

    fields = Settings(**settings)
    spec = robot if isinstance(robot, RobotSpec) else None
    label = spec.label if spec is not None else robot
    if start_q is None:
        if spec is not None:
            start_q = load_robot(spec).chain.default_q()
        elif robot in dqfabrik.robots.names():
            start_q = dqfabrik.robots.load(robot).default_q()
        else:
            start_q = []
    return check(
        {
            "dqfabrik_lesson": VERSION,
            "title": title,
            "note": note,
            "robot": label,
            "target": np.asarray(target, dtype=float).tolist(),
            "start_q": None if start_q is None else np.asarray(start_q, dtype=float).tolist(),
            "options": fields.options().to_dict(),
            "app": {name: getattr(fields, name) for name in APP_FIELDS},
            "step": step,
            "demo": "",
        },
        None if spec is None else (spec.label,),
    )


def save_plot(saved: dict, path: str | Path, robot: RobotSpec | None = None) -> Path:
    """The lesson's error plot as a picture for slides (``.png`` or ``.svg``, by the name):
    each method's position error (mm, solid) and orientation error (degrees, dashed) after
    each iteration, on a log axis, as the page's plot shows them. Solved here, no server.
    ``robot``: the lesson's robot when it is no shipped one (see :func:`record`)."""
    try:
        import matplotlib
    except ImportError:
        raise ValueError(
            "the plot needs matplotlib, which the base install leaves out: pip install -e "
            "'.[bench]'"
        ) from None
    import numpy as np

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .lesson import Lesson, run_job
    from .plot import per_iteration
    from .traceview import METHOD_COLORS, METHOD_LABELS

    path = Path(path)
    if path.suffix.lower() not in (".png", ".svg"):
        raise ValueError(f"a plot is written as .png or .svg, not {path.suffix or 'no suffix'}")
    lesson = Lesson(load_robot(lesson_robot(saved, robot)).chain)
    job = lesson.restore(saved)
    lesson.accept(job, run_job(lesson.chain, job))
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=150)
    for key, view in lesson.views.items():
        p = per_iteration(view)
        colour = tuple(c / 255 for c in METHOD_COLORS[key])
        x = range(len(p["pos"]))
        ax.semilogy(x, p["pos"], color=colour, lw=2, label=f"{METHOD_LABELS[key]} position (mm)")
        if lesson.settings.orientation:
            ax.semilogy(x, p["ori"], color=colour, lw=1.5, ls="--",
                        label=f"{METHOD_LABELS[key]} orientation (°)")  # fmt: skip
        for i, k in enumerate(np.flatnonzero(p["restart"])):  # a new attempt starts after k
            ax.axvline(k + 0.5, color=colour, lw=1, ls=":",
                       label=f"{METHOD_LABELS[key]} restart" if i == 0 else None)  # fmt: skip
    ax.set_xlabel("iteration")
    ax.set_ylabel("error (mm, °)")
    ax.set_title(saved.get("title") or "Error after each iteration")
    ax.grid(True, which="major", alpha=0.4)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def lesson_from(name: str, robot: RobotSpec | None = None) -> dict:
    """A checked lesson: the title of a built-in lesson, or the path of a saved lesson file
    on a shipped robot or, given its spec, on ``robot``."""
    builtins = builtin_lessons()
    if name in builtins:
        return builtins[name]
    path = Path(name)
    if not path.is_file():
        raise ValueError(
            f"{name!r} is neither a built-in lesson (python -m app export --list) nor a file"
        )
    robots = None if robot is None else (*(s.label for s in shipped_specs()), robot.label)
    try:
        return loads(path.read_bytes(), robots)
    except ValueError as exc:
        if robot is None and str(exc).startswith("robot "):  # not a shipped robot
            raise ValueError(f"{exc}: {OWN_URDF}") from None
        raise


OWN_URDF = "a lesson on a URDF of your own is exported with that URDF (--robot PATH)"
"""How the command line is told which URDF a lesson is on."""


def lesson_robot(saved: dict, robot: RobotSpec | None = None) -> RobotSpec:
    """The spec of the robot the lesson ``saved`` is on: ``robot`` (a URDF's, whose label the
    lesson names), else the shipped robot of that name; ``ValueError`` if neither."""
    name = saved["robot"]
    if robot is not None and robot.label == name:
        return robot
    shipped = {s.label: s for s in shipped_specs()}
    if name in shipped and robot is None:
        return shipped[name]
    given = f", the URDF given is {robot.label!r} (its file's name)" if robot else ""
    raise ValueError(f"the lesson is on the robot {name!r}{given}: {OWN_URDF}")


def record(
    saved: dict,
    *,
    step_seconds: float = 0.8,
    steps: str = "all",
    dark: bool = False,
    at_step: int | None = None,
    robot: RobotSpec | None = None,
    meshes: bool = False,
) -> Recording:
    """Play the checked lesson ``saved`` (:func:`lesson_from`, :func:`app.lessons.loads`)
    into a self-contained HTML page (see the module). ``at_step``: only that step of the
    slider (clamped), a still picture. ``robot``: the lesson's robot when it is no shipped
    one (:func:`lesson_robot`); ``meshes``: embed its mesh files' triangles (else each mesh
    is drawn as its bounding box), and measure what they add by recording once without."""
    if steps not in STEP_CHOICES:
        raise ValueError(f"steps must be one of {', '.join(STEP_CHOICES)}, got {steps!r}")
    if not 0.05 <= step_seconds <= 60:
        raise ValueError(f"step_seconds must be in [0.05, 60], got {step_seconds}")
    spec = _drawn_robot(saved, robot, meshes)
    play = dict(step_seconds=step_seconds, steps=steps, dark=dark, at_step=at_step)
    rec = _record(saved, spec, **play)
    if rec.meshes and rec.mesh_links:
        without = _record(saved, dataclasses.replace(spec, meshes=False), **play)
        rec = dataclasses.replace(rec, size_without_meshes=without.size)
    return rec


def _drawn_robot(saved: dict, robot: RobotSpec | None, meshes: bool) -> RobotSpec:
    """The spec the lesson's robot is drawn from, its meshes embedded or not."""
    spec = lesson_robot(saved, robot)
    if spec.shipped:  # no mesh files: the spec the app loads (and has cached)
        return spec
    return dataclasses.replace(spec, meshes=meshes)


def _record(
    saved: dict,
    spec: RobotSpec,
    *,
    step_seconds: float,
    steps: str,
    dark: bool,
    at_step: int | None,
) -> Recording:
    """The recording of :func:`record` on the robot ``spec`` (its ``meshes`` as given)."""
    with contextlib.redirect_stdout(io.StringIO()):  # viser's banner: no server to visit
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    session = None
    try:
        server.scene.set_up_direction("+z")
        server.scene.configure_default_lights(cast_shadow=False)
        session = Session(server, [spec], spec, threaded=False)
        session.wait_ready()
        session.open_lesson(saved)
        session.drain()
        lesson = session.lesson
        shown = _steps(lesson, steps)
        if at_step is not None:
            shown = [min(max(int(at_step), 0), lesson.last_step())]
        caption = server.scene.add_label(
            "/caption",
            "",
            position=_caption_position(lesson),
            font_screen_scale=1.1,
            anchor="top-center",
        )
        serializer = server.get_scene_serializer()
        for k in shown:
            with session.lock:
                lesson.set_step(k)
                session._draw()
                caption.text = "\n".join(textwrap.wrap(plain_text(lesson.display().text), 72))
            serializer.insert_sleep(step_seconds)
        html = serializer.as_html(dark_mode=dark)
        mesh_links = session.robot.mesh_links
    finally:
        if session is not None:
            session.close()
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()
    return Recording(
        html,
        saved.get("title", ""),
        len(shown),
        step_seconds * len(shown),
        shown[0],
        mesh_links=mesh_links,
        meshes=spec.meshes,
    )


CHROMIUM = Path("/usr/bin/chromium")
"""The browser that draws a picture of the 3D view (Debian's chromium; else playwright's)."""


def save_picture(
    saved: dict,
    path: str | Path,
    *,
    step: int | None = None,
    size: tuple[int, int] = PICTURE_SIZE,
    dark: bool = False,
    robot: RobotSpec | None = None,
    meshes: bool = False,
) -> tuple[Path, int]:
    """A PNG of the lesson's 3D view at ``step`` (default the lesson's own step; clamped) for
    slides: the still recording of that step, drawn by headless chromium from disk with every
    request outside the file refused (``robot`` and ``meshes`` as for :func:`record`).
    Returns the file and the step drawn. Needs playwright and a chromium (``apt-get install
    chromium``)."""
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ValueError(
            f"a picture of the 3D view is written as .png, not {path.suffix or 'none'}"
        )
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        raise ValueError(
            "a picture of the 3D view needs playwright (pip install playwright) and chromium "
            "(apt-get install chromium)"
        ) from None
    k = saved.get("step", 0) if step is None else step
    spec = _drawn_robot(saved, robot, meshes)  # (no second recording to size the meshes)
    rec = _record(saved, spec, step_seconds=0.8, steps="all", dark=dark, at_step=k)
    # Playwright's sync API refuses to run where an asyncio loop runs (a notebook, a test that
    # already drives a browser): the drawing gets a thread of its own (its errors come back).
    with ThreadPoolExecutor(1, thread_name_prefix="dqfabrik-picture") as pool:
        png = pool.submit(_draw_still, rec.html, size, sync_playwright).result()
    path.write_bytes(png)
    return path, rec.step


def _draw_still(page_html: str, size: tuple[int, int], sync_playwright) -> bytes:
    """A PNG of the canvas of ``page_html`` once it stops changing (see :func:`save_picture`)."""
    import tempfile
    import time

    with tempfile.TemporaryDirectory() as tmp:
        page_file = Path(tmp) / "still.html"
        page_file.write_text(page_html, encoding="utf-8")
        with sync_playwright() as p:
            kwargs = {"executable_path": str(CHROMIUM)} if CHROMIUM.exists() else {}
            try:
                browser = p.chromium.launch(headless=True, args=["--no-sandbox"], **kwargs)
            except Exception as exc:  # noqa: BLE001 - no browser to draw with: say so
                raise ValueError(
                    f"no chromium to draw the picture with ({type(exc).__name__}): apt-get "
                    "install chromium"
                ) from None
            try:
                context = browser.new_context(viewport={"width": size[0], "height": size[1]})
                context.route(
                    "**/*",
                    lambda r: (
                        r.continue_()
                        if r.request.url.startswith(("file://", "data:", "blob:"))
                        else r.abort()
                    ),
                )
                page = context.new_page()
                page.goto(page_file.as_uri())
                # viser's notices (software WebGL in a headless browser) are no part of a slide.
                page.add_style_tag(content="[class*='Notification'] { display: none !important; }")
                canvas = page.locator("canvas").first
                canvas.wait_for(timeout=90_000)
                # The player's bar takes the bottom of the page: grow the page by its height so
                # that the canvas is the picture's size.
                box = canvas.bounding_box()
                if box and box["height"] < size[1]:
                    extra = size[1] - int(box["height"]) + 1
                    page.set_viewport_size({"width": size[0], "height": size[1] + extra})
                    box = canvas.bounding_box()
                x0, y0 = (box["x"], box["y"]) if box else (0.0, 0.0)
                clip = {"x": x0, "y": y0, "width": size[0], "height": size[1]}
                # A still page: drawn once its pictures stop changing (meshes, then shadows).
                last, end = b"", time.monotonic() + 60.0
                while time.monotonic() < end:
                    time.sleep(0.5)
                    shot = page.screenshot(clip=clip)
                    if shot == last:
                        break
                    last = shot
                return last
            finally:
                browser.close()


@dataclass(frozen=True)
class NotebookView:
    """A recording that Jupyter shows inline (any notebook that renders ``_repr_html_``)."""

    recording: Recording
    height: int = 500

    def _repr_html_(self) -> str:
        page = html_module.escape(self.recording.html, quote=True)
        return (
            f'<iframe srcdoc="{page}" width="100%" height="{int(self.height)}" '
            'style="border:none"></iframe>'
        )


def show(saved: dict, height: int = 500, **kwargs) -> NotebookView:
    """The recording of ``saved`` for a notebook cell: the cell's last line displays it
    inline; ``kwargs`` as for :func:`record`."""
    return NotebookView(record(saved, **kwargs), height)


def main(argv: list[str] | None = None) -> int:
    """``python -m app export``: write a lesson as one HTML page; ``--list`` names the
    built-in lessons."""
    import argparse

    from dqfabrik import DQFabrikError

    from .options import package_dirs

    parser = argparse.ArgumentParser(
        prog="python -m app export",
        description="Write a lesson (a built-in lesson's title or a saved lesson file) as one "
        "self-contained HTML page that plays its convergence from disk, with no server.",
    )
    parser.add_argument("lesson", nargs="?", help="a built-in lesson's title, or a lesson file")
    parser.add_argument("-o", "--output", help="the HTML file (default: from the title)")
    parser.add_argument("--list", action="store_true", help="name the built-in lessons")
    parser.add_argument("--step-seconds", type=float, default=0.8, help="seconds per step")
    parser.add_argument("--steps", choices=STEP_CHOICES, default="all",
                        help="every step of the slider, or one per iteration")  # fmt: skip
    parser.add_argument("--dark", action="store_true", help="dark colours")
    parser.add_argument("--robot", metavar="URDF",
                        help="the URDF file of a lesson on a robot of your own (as given to "
                        "python -m app --robot)")  # fmt: skip
    parser.add_argument("--tip-link", help="with --robot: as given to python -m app")
    parser.add_argument("--base-link", help="with --robot: as given to python -m app")
    parser.add_argument("--package-dir", action="append", default=[], metavar="NAME=PATH",
                        help="with --robot: as given to python -m app (repeatable)")  # fmt: skip
    parser.add_argument("--meshes", action="store_true",
                        help="embed the robot's mesh files (default: each drawn as its "
                        "bounding box)")  # fmt: skip
    parser.add_argument("--plot", metavar="PATH",
                        help="also write the error plot as a picture (.png or .svg)")  # fmt: skip
    parser.add_argument("--picture", metavar="PATH",
                        help="also write the 3D view at --at-step as a PNG (chromium)")  # fmt: skip
    parser.add_argument("--at-step", type=int, default=None, metavar="K",
                        help="the step of --picture (default: the lesson's own step)")  # fmt: skip
    args = parser.parse_args(argv)
    if args.list:
        for title in builtin_lessons():
            print(title)
        return 0
    if not args.lesson:
        parser.error("name a lesson (or --list)")
    if args.robot is None and (args.tip_link or args.base_link or args.package_dir):
        parser.error("--tip-link, --base-link and --package-dir go with --robot URDF")
    robot = None
    try:
        if args.robot is not None:
            packages = package_dirs(args.package_dir)
            robot = spec_from_arg(args.robot, args.tip_link, args.base_link, packages)
            load_robot(robot)  # a URDF that cannot be shown: said now, in one line
        saved = lesson_from(args.lesson, robot)
        rec = record(saved, step_seconds=args.step_seconds, steps=args.steps, dark=args.dark,
                     robot=robot, meshes=args.meshes)  # fmt: skip
    except (ValueError, DQFabrikError) as exc:
        parser.error(str(exc))
    out = Path(args.output or (file_slug(rec.title or Path(args.lesson).stem) + ".html"))
    out.write_text(rec.html, encoding="utf-8")
    print(f"wrote {out}: {rec.summary()}")
    if args.plot:
        try:
            print(f"wrote {save_plot(saved, args.plot, robot)}: the error plot")
        except ValueError as exc:
            parser.error(str(exc))
    if args.picture:
        try:
            out, k = save_picture(saved, args.picture, step=args.at_step, dark=args.dark,
                                  robot=robot, meshes=args.meshes)  # fmt: skip
        except ValueError as exc:
            parser.error(str(exc))
        print(f"wrote {out}: the 3D view at step {k}")
    return 0


def _steps(lesson, steps: str) -> list[int]:
    last = lesson.last_step()
    if steps == "all" or lesson.settings.comparing:  # compare mode steps by iteration already
        return list(range(last + 1))
    view = next(iter(lesson.views.values()))
    out, seen = [], set()
    for k in range(last + 1):  # the last row of each iteration
        it = (int(view.attempt[k]), int(view.iteration[k]))
        if k == last or (int(view.attempt[k + 1]), int(view.iteration[k + 1])) != it:
            if it not in seen:
                out.append(k)
                seen.add(it)
    return out


def _caption_position(lesson) -> tuple[float, float, float]:
    """Where the caption hangs (its top centre): below the reach of a planar arm seen from
    above, under the base of a spatial one, clear of the arm in the lesson's camera."""
    x, y, z = (float(v) for v in lesson.home)
    if lesson.planar is not None:
        return (x, y - 1.05 * lesson.chain.reach, z)
    return (x, y, z - 0.1 * lesson.chain.reach)


def plain_text(markdown: str) -> str:
    """The step's sentence without its markdown (bold, italics, code)."""
    text = re.sub(r"\*\*(.+?)\*\*", r"\1", markdown)
    text = re.sub(r"(?<!\w)\*(.+?)\*(?!\w)", r"\1", text)
    return text.replace("`", "")

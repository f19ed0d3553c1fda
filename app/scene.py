"""The 3D scene of one client: the arms, their ghosts and step skeletons, reach, trails.

Each class owns a few scene nodes under one name and knows how to redraw them from arrays
that :mod:`app.traceview` computed; none of them solves anything. ``target`` is a
``viser.ClientHandle`` (one browser tab) or the ``viser.ViserServer`` (all tabs; used by the
latency script).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser
from viser.extras import ViserUrdf

from dqfabrik import dq
from dqfabrik.dq import rotation as dqfabrik_rotation
from dqfabrik.dq import translation as dqfabrik_translation

from .closedview import CLOSED_COLOR, Closed
from .pointview import POINT_COLOR
from .poses import pose_parts
from .robot import Robot, load_urdf_with_meshes
from .traceview import METHOD_COLORS, METHOD_LABELS, STAGE_COLORS, TraceView, ramp, stage_kind

__all__ = [
    "ArmLayers",
    "GhostLayer",
    "ReachLayer",
    "RobotLayer",
    "StepLayer",
    "TrailLayer",
    "add_environment",
    "CameraView",
    "arm_points",
    "camera_pose",
    "frame_points",
    "project",
]

Target = viser.ViserServer | viser.ClientHandle

AIM_FROM = (0, 190, 230)
"""Cyan: the point a joint turned (where it was before the turn), in a joint-level step."""
AIM_TO = (220, 0, 160)
"""Magenta: where that joint aimed it."""
GHOST_RAMPS = {
    "fabrik": ((214, 222, 236), (70, 110, 170)),
    "ccd": ((238, 214, 214), (170, 60, 60)),
    "fabrik+paper": ((214, 222, 236), (70, 110, 170)),
    "ccd+paper": ((238, 214, 214), (170, 60, 60)),
    "fabrik+beyond": ((214, 236, 214), (40, 130, 40)),
    "ccd+beyond": ((240, 218, 232), (170, 70, 140)),
    "dls": ((232, 232, 206), (140, 140, 20)),
    "pseudo-inverse": ((230, 218, 214), (110, 64, 55)),
    "jacobian-transpose": ((210, 218, 232), (23, 60, 110)),
}
"""Ghost colours per method, oldest to newest."""
GHOST_OPACITY = (0.12, 0.5)
"""Ghost opacity, oldest to newest: old iterations fade so that the arm stays readable."""
GHOST_SCALES = (1.006, 1.05)
"""Ghost meshes are drawn slightly larger than the links, the newest least, the oldest most:
a link that only turns about its own axis of symmetry (a base column) would otherwise give
every ghost the same surface as the robot and each other, and they would z-fight."""
OVERLAY_SCALE = 1.002
"""The compare overlay robot is drawn this much larger, for the same reason (2 mm at 1 m)."""


CAMERA_FOV = 75.0
"""viser's vertical field of view (degrees)."""
PANEL_SHARE = 0.33
"""The share of the canvas's width the control panel covers, at its right (24 em of a 1280 px
window, with its margin): the framed points must lie left of it."""
FRAME_MARGIN = 0.12
"""Framed points keep this share of the visible half-width and half-height from its edges."""
GIZMO_ROOM = 0.35
"""Around each framed target, room for its gizmo and a drag along an arrow (robot sizes; the
gizmo's arrows are 0.22 of the robot's size)."""


@dataclass(frozen=True)
class CameraView:
    """A camera pose: where it is, what it looks at, and the world's up direction the camera
    keeps (the viewer orbits about it)."""

    position: np.ndarray
    look_at: np.ndarray
    up: np.ndarray


def view_direction(top: bool) -> tuple[np.ndarray, np.ndarray]:
    """``(from look-at to camera, up)`` unit vectors: front-right and above, or straight down
    with +y up on screen (a planar arm)."""
    if top:
        return np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])
    view = np.array([0.56, -0.66, 0.38])
    return view / np.linalg.norm(view), np.array([0.0, 0.0, 1.0])


def project(points: np.ndarray, cam: CameraView, aspect: float, fov: float = CAMERA_FOV):
    """``(N, 2)`` normalised screen coordinates (-1..1 across the canvas, y up) of ``points``
    seen by ``cam`` (perspective, vertical field of view ``fov`` degrees), and ``(N,)``
    depths."""
    back = cam.position - cam.look_at
    back = back / np.linalg.norm(back)
    right = np.cross(cam.up, back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    rel = np.asarray(points, dtype=float) - cam.position
    depth = -(rel @ back)
    t = np.tan(np.radians(fov) / 2)
    x = (rel @ right) / (depth * t * aspect)
    y = (rel @ up) / (depth * t)
    return np.stack([x, y], axis=1), depth


def frame_points(
    points: np.ndarray, top: bool = False, aspect: float = 16 / 9, fov: float = CAMERA_FOV
) -> CameraView:
    """The camera that shows every point of ``points (N, 3)`` in the part of the canvas the
    panel leaves free (left of :data:`PANEL_SHARE`), within :data:`FRAME_MARGIN` of its edges,
    from :func:`view_direction`'s side, as close as it can."""
    pts = np.asarray(points, dtype=float)
    back, world_up = view_direction(top)
    right = np.cross(world_up, back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    # The free part of the canvas, in normalised x: from -1 to 1 - 2 * PANEL_SHARE.
    x_lo, x_hi = -1.0, 1.0 - 2.0 * PANEL_SHARE
    half_w = 0.5 * (x_hi - x_lo) * (1 - FRAME_MARGIN)
    half_h = 1.0 - FRAME_MARGIN
    x_mid = 0.5 * (x_lo + x_hi)
    t = np.tan(np.radians(fov) / 2)
    size = max(float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0))), 0.2)

    def fits(d: float) -> CameraView | None:
        look = centre.copy()
        for _ in range(8):  # centre the points' screen box in the free part
            cam = CameraView(look + d * back, look, world_up)
            xy, depth = project(pts, cam, aspect, fov)
            if np.any(depth <= 1e-6):
                return None
            dx = x_mid - 0.5 * (xy[:, 0].min() + xy[:, 0].max())
            dy = -0.5 * (xy[:, 1].min() + xy[:, 1].max())
            look = look - right * dx * d * t * aspect - up * dy * d * t
        cam = CameraView(look + d * back, look, world_up)
        xy, depth = project(pts, cam, aspect, fov)
        ok = np.all(depth > 0) and np.all(np.abs(xy[:, 0] - x_mid) <= half_w)
        return cam if ok and np.all(np.abs(xy[:, 1]) <= half_h) else None

    lo, hi = 0.05 * size, 50.0 * size
    best = fits(hi)
    for _ in range(40):  # the nearest distance that fits
        mid = 0.5 * (lo + hi)
        cam = fits(mid)
        if cam is None:
            lo = mid
        else:
            hi, best = mid, cam
    return best if best is not None else CameraView(centre + 3 * size * back, centre, world_up)


def arm_points(
    robot: Robot, targets: list[np.ndarray] | None = None, plane: np.ndarray | None = None
) -> np.ndarray:
    """What a view of ``robot`` must show: its base, its joints at the initial pose and the
    ``targets`` (4, 4) with room for their gizmo (:data:`GIZMO_ROOM`); for a planar arm
    (``plane``: its joints' common axis) the whole circle it can reach, since any
    configuration it passes through lies inside it."""
    chain = robot.chain
    joints = dqfabrik_translation(chain.frames(chain.default_q()))
    points = [np.zeros((1, 3)), joints]
    room = GIZMO_ROOM * robot.size * np.concatenate([np.eye(3), -np.eye(3)])
    points += [np.asarray(t)[:3, 3] + room for t in targets or []]
    if plane is not None:
        n = np.asarray(plane, dtype=float) / np.linalg.norm(plane)
        a = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
        a /= np.linalg.norm(a)
        b = np.cross(n, a)
        ang = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
        centre = joints[0]
        ring = centre + chain.reach * (np.cos(ang)[:, None] * a + np.sin(ang)[:, None] * b)
        points.append(ring)
    return np.concatenate(points)


def camera_pose(
    robot: Robot, targets: list[np.ndarray] | None = None, top: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """``(position, look_at)`` of a camera that frames ``robot`` and ``targets`` (see
    :func:`frame_points`), left of the control panel. ``top``: look down from above."""
    cam = frame_points(arm_points(robot, targets), top)
    return cam.position, cam.look_at


def add_environment(target: Target, robot: Robot) -> list[viser.SceneNodeHandle]:
    """A ground grid sized to the robot and the base frame's axes."""
    size = robot.size
    cell = 0.1 if size < 2.5 else 0.5
    grid = target.scene.add_grid(
        "/grid",
        width=3 * size,
        height=3 * size,
        cell_size=cell,
        section_size=5 * cell,
        cell_color=(215, 215, 215),
        section_color=(170, 170, 170),
        plane_color=(250, 250, 250),
        plane_opacity=0.6,
    )
    base = target.scene.add_frame(
        "/base_frame", axes_length=0.25 * size, axes_radius=0.006 * size, origin_radius=0.012 * size
    )
    return [grid, base]


class _Layer:
    """Scene nodes under one ``root`` node: shown, hidden and removed together."""

    root: viser.SceneNodeHandle

    @property
    def visible(self) -> bool:
        return self.root.visible

    @visible.setter
    def visible(self, value: bool) -> None:
        self.root.visible = bool(value)

    def remove(self) -> None:
        self.root.remove()  # takes the nodes under it along


class RobotLayer(_Layer):
    """A robot's real visual geometry (``ViserUrdf``) under the frame ``name``, posed by ``q``.

    ``color``: ``None`` for the URDF's own materials, or ``(r, g, b, a)`` in 0..1 for a flat,
    translucent copy (the other method in compare mode).
    """

    def __init__(
        self,
        target: Target,
        robot: Robot,
        name: str = "/robot",
        color: tuple[float, float, float, float] | None = None,
    ) -> None:
        self.robot = robot
        self.root = target.scene.add_frame(name, show_axes=False)
        self.urdf = ViserUrdf(
            target,
            load_urdf_with_meshes(robot.spec),
            root_node_name=name,
            mesh_color_override=color,
            scale=1.0 if color is None else OVERLAY_SCALE,
        )
        if color is not None:
            # A flat copy need not draw the base link (it never moves and would tint the real
            # robot's base). ViserUrdf keeps its mesh handles in `_meshes`; the root link's sit
            # directly under `<name>/visual`.
            depth = f"{name}/visual".count("/") + 1
            for mesh in getattr(self.urdf, "_meshes", []):
                if mesh.name.count("/") == depth:
                    mesh.visible = False
        self.q = robot.chain.default_q()
        self.urdf.update_cfg(self.robot.cfg(self.q))
        self._poser = FramePoser.of(self.urdf)

    def update(self, q: np.ndarray) -> None:
        """Pose the robot at chain angles ``q (dof,)``."""
        self.q = np.array(q, dtype=float)
        if self._poser is not None:
            self._poser.pose(self.robot.cfg(self.q))
        else:
            self.urdf.update_cfg(self.robot.cfg(self.q))

    def show_moving(self, visible: bool) -> None:
        """Show or hide every link that moves (the base link stays): ViserUrdf nests each
        link's frame under its parent's, so hiding the root link's child frames does it."""
        depth = self.root.name.count("/") + 2  # <name>/visual/<child of the root link>
        for frame in getattr(self.urdf, "_joint_frames", []):
            if frame.name.count("/") == depth:
                frame.visible = bool(visible)


class FramePoser:
    """Poses a ``ViserUrdf``'s joint frames from its configuration vector, as its
    ``update_cfg`` does, with the work of a move only: each moving joint's frame is its fixed
    origin times the joint's motion, a quaternion product (revolute) or a shift along the axis
    (prismatic), and only what changed is set. ``update_cfg`` runs yourdfpy's forward
    kinematics of the whole tree and converts every frame's matrix back to a quaternion: on
    ur5 it was two thirds of what a drag's move cost the server (1.9 of 2.9 ms).

    Made with :meth:`of`, which gives ``None`` (keep ``update_cfg``) for what this does not
    cover: mimic joints, other joint types, or a ``ViserUrdf`` without the frames it keeps.
    """

    def __init__(self, frames: list, kinds: list[str], index: np.ndarray, origin_wxyz: np.ndarray,
                 origin_xyz: np.ndarray, axes: np.ndarray, scale: float) -> None:  # fmt: skip
        self.frames, self.kinds, self.index = frames, kinds, index
        self.origin_wxyz, self.origin_xyz, self.axes = origin_wxyz, origin_xyz, axes
        self.scale = scale
        # A prismatic joint's axis in its parent's frame: the origin's rotation of the axis.
        self._slide = np.einsum("nij,nj->ni", dq.quat_to_matrix(origin_wxyz), axes)
        self._shown: list[tuple | None] = [None] * len(frames)

    @classmethod
    def of(cls, urdf: ViserUrdf) -> FramePoser | None:
        """The poser of ``urdf``'s frames, or ``None`` where only ``update_cfg`` will do."""
        joints = getattr(urdf, "_joint_map_values", None)
        frames = getattr(urdf, "_joint_frames", None)
        model = getattr(urdf, "_urdf", None)
        if joints is None or frames is None or model is None or len(joints) != len(frames):
            return None
        names = list(model.actuated_joint_names)
        moving, kinds, index, wxyz, xyz, axes = [], [], [], [], [], []
        for joint, frame in zip(joints, frames):
            if joint.mimic is not None or joint.type not in ("revolute", "continuous",
                                                             "prismatic", "fixed"):  # fmt: skip
                return None
            if joint.type == "fixed":
                continue  # update_cfg posed it once, at the start
            origin = np.eye(4) if joint.origin is None else np.asarray(joint.origin, float)
            axis = np.asarray(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), float)
            moving.append(frame)
            kinds.append("prismatic" if joint.type == "prismatic" else "revolute")
            index.append(names.index(joint.name))
            wxyz.append(dq.quat_from_matrix(origin[:3, :3]))
            xyz.append(origin[:3, 3])
            axes.append(axis / np.linalg.norm(axis))
        if not moving:
            return None
        scale = float(getattr(urdf, "_scale", 1.0))
        return cls(moving, kinds, np.array(index), np.array(wxyz), np.array(xyz),
                   np.array(axes), scale)  # fmt: skip

    def pose(self, cfg: np.ndarray) -> None:
        """Set the frames for the configuration ``cfg`` (``ViserUrdf.update_cfg``'s vector)."""
        values = np.asarray(cfg, dtype=float)[self.index]
        wxyz = dq.qmul(self.origin_wxyz, dq.from_axis_angle(self.axes, values))
        shift = self.origin_xyz + self._slide * values[:, None]
        for k, frame in enumerate(self.frames):
            if self.kinds[k] == "revolute":
                shown = tuple(wxyz[k].tolist())
                if shown != self._shown[k]:
                    frame.wxyz = shown
            else:
                shown = tuple((shift[k] * self.scale).tolist())
                if shown != self._shown[k]:
                    frame.position = shown
            self._shown[k] = shown


def _hide_or_set(handle: viser.SceneNodeHandle, n: int, **arrays: np.ndarray) -> None:
    """Set array props of ``handle``, or hide it when there are no elements."""
    if n == 0:
        handle.visible = False
        return
    for key, value in arrays.items():
        setattr(handle, key, value)
    handle.visible = True


def _link_copies(
    target: Target, robot: Robot, name: str, rgb, opacity: float, visible: bool = True
) -> list[viser.BatchedMeshHandle]:
    """One batched-mesh node per moving link of ``robot`` under ``name`` (one instance until
    drawn): translucent copies of the arm, each instance a pose."""
    return [
        target.scene.add_batched_meshes_simple(
            f"{name}/link_{i}",
            vertices,
            faces,
            batched_wxyzs=np.array([[1.0, 0.0, 0.0, 0.0]]),
            batched_positions=np.zeros((1, 3)),
            batched_colors=np.array([rgb], dtype=np.uint8),
            batched_opacities=np.ones(1),
            opacity=opacity,
            lod="off",
            cast_shadow=False,
            receive_shadow=False,
            visible=visible,
        )
        for i, (vertices, faces) in zip(robot.ghost_links, robot.ghost_meshes)
    ]


class GhostLayer(_Layer):
    """Translucent copies of the robot (one batched-mesh node per link, one instance per ghost)
    and thin stage skeletons (line segments), under ``name``."""

    def __init__(
        self, target: Target, robot: Robot, name: str = "/ghosts", method: str = "fabrik"
    ) -> None:
        self.robot = robot
        self.method = method
        self.root = target.scene.add_frame(name, show_axes=False)
        self.links = _link_copies(target, robot, name, (90, 160, 255), 0.5, visible=False)
        self.skeleton = target.scene.add_line_segments(
            f"{name}/skeleton",
            np.zeros((1, 2, 3)),
            np.zeros((1, 2, 3), dtype=np.uint8),
            thickness=2.5,
            thickness_units="screen",
            visible=False,
        )

    def draw(
        self,
        view: TraceView,
        rows: np.ndarray,
        skeleton_rows: np.ndarray,
        current: int | None = None,
    ) -> None:
        """Mesh ghosts for ``rows`` (colour ramp, oldest palest), plus row ``current`` (the step
        being shown, detached or not) in its stage's colour, and thin skeletons of
        ``skeleton_rows``."""
        rows = np.asarray(rows, dtype=np.intp)
        colors = ramp(len(rows), *GHOST_RAMPS[self.method])
        lo_op, hi_op = GHOST_OPACITY
        opac = np.linspace(lo_op, hi_op, len(rows)) if len(rows) > 1 else np.full(len(rows), hi_op)
        if current is not None:
            rows = np.append(rows, current)
            colour = STAGE_COLORS.get(stage_kind(view.stage[current]), (0, 0, 0))
            colors = np.vstack([colors, np.array([colour], dtype=np.uint8)])
            opac = np.append(opac, 0.85)
        if self.links:
            wxyz, pos = view.ghost_instances(rows, self.robot.ghost_links)
            age = np.linspace(1.0, 0.0, len(rows)) if len(rows) > 1 else np.zeros(len(rows))
            lo, hi = GHOST_SCALES
            scales = (lo + (hi - lo) * age).astype(np.float32)
            for handle, w, p in zip(self.links, wxyz, pos):
                _hide_or_set(
                    handle,
                    len(rows),
                    batched_wxyzs=w,
                    batched_positions=p,
                    batched_scales=scales,
                    batched_colors=colors,
                    batched_opacities=opac,
                )
        segs, cols = view.skeleton(skeleton_rows)
        _hide_or_set(self.skeleton, len(segs), points=segs, colors=cols)

    def hide(self) -> None:
        for handle in self.links:
            handle.visible = False
        self.skeleton.visible = False


class StepLayer(_Layer):
    """The current step, bold: its skeleton, its joints, the joint that moved most and, for a
    forward stage, the gap between the detached base and its place."""

    def __init__(self, target: Target, robot: Robot, name: str = "/step") -> None:
        size = robot.size
        self.root = target.scene.add_frame(name, show_axes=False)
        self.lines = target.scene.add_line_segments(
            f"{name}/skeleton",
            np.zeros((1, 2, 3)),
            np.zeros((1, 2, 3), dtype=np.uint8),
            thickness=6.0,
            thickness_units="screen",
            visible=False,
        )
        self.joints = target.scene.add_point_cloud(
            f"{name}/joints",
            np.zeros((1, 3)),
            np.zeros((1, 3), dtype=np.uint8),
            point_size=0.03 * size,
            point_shape="circle",
            precision="float32",
            visible=False,
        )
        self.moved = target.scene.add_point_cloud(
            f"{name}/moved",
            np.zeros((1, 3)),
            (255, 200, 0),
            point_size=0.05 * size,
            point_shape="circle",
            precision="float32",
            visible=False,
        )
        self.aim_points = target.scene.add_point_cloud(
            f"{name}/aim_points",
            np.zeros((2, 3)),
            np.array([AIM_FROM, AIM_TO], dtype=np.uint8),
            point_size=0.035 * size,
            point_shape="circle",
            precision="float32",
            visible=False,
        )
        self.aim_lines = target.scene.add_line_segments(
            f"{name}/aim_lines",
            np.zeros((2, 2, 3)),
            np.array([[AIM_FROM, AIM_FROM], [AIM_TO, AIM_TO]], dtype=np.uint8),
            thickness=2.0,
            thickness_units="screen",
            visible=False,
        )
        self.gap = target.scene.add_line_segments(
            f"{name}/base_gap",
            np.zeros((1, 2, 3)),
            (255, 127, 14),
            thickness=2.0,
            thickness_units="screen",
            visible=False,
        )

    def draw(self, view: TraceView, k: int, home0: np.ndarray) -> None:
        """Row ``k`` of ``view`` in bold; ``home0`` is joint 0's fixed place (base frame)."""
        k = view.clamp(k)
        segs, cols = view.skeleton(np.array([k]), fade=False)
        _hide_or_set(self.lines, len(segs), points=segs, colors=cols)
        pts = view.points[k]
        pts = pts[~np.isnan(pts).any(axis=1)]
        colour = np.array(STAGE_COLORS.get(stage_kind(view.stage[k]), (0, 0, 0)), dtype=np.uint8)
        _hide_or_set(
            self.joints,
            len(pts),
            points=pts.astype(np.float32),
            colors=np.broadcast_to(colour, pts.shape).copy(),
        )
        j = int(view.moved[k])
        if j >= 0:
            self.moved.points = view.points[k, j + 1][None].astype(np.float32)
            self.moved.visible = True
        else:
            self.moved.visible = False
        aim = None if view.aim is None or view.joint[k] < 0 else view.aim[k]
        if aim is not None and np.all(np.isfinite(aim)):
            pivot = view.points[k, int(view.joint[k]) + 1]
            self.aim_points.points = aim.astype(np.float32)
            self.aim_lines.points = np.stack([[pivot, aim[0]], [pivot, aim[1]]]).astype(np.float32)
            self.aim_points.visible = self.aim_lines.visible = True
        else:
            self.aim_points.visible = self.aim_lines.visible = False
        if not view.attached[k] and view.base_gap[k] > 1e-6:
            self.gap.points = np.stack([home0, view.points[k, 1]])[None]
            self.gap.visible = True
        else:
            self.gap.visible = False

    def hide(self) -> None:
        for h in (self.lines, self.joints, self.moved, self.gap, self.aim_points, self.aim_lines):
            h.visible = False


class TrailLayer(_Layer):
    """End-effector trails per method and the demo's target points (the paper's Figure 6)."""

    def __init__(self, target: Target, robot: Robot, name: str = "/trails") -> None:
        self.root = target.scene.add_frame(name, show_axes=False)
        self.paths: dict[str, list[np.ndarray]] = {}
        # Colours as an array from the start: a node created with one colour tuple keeps
        # drawing grey after per-segment colours are set (seen in viser 1.1.1's client).
        self.lines = {
            m: target.scene.add_line_segments(
                f"{name}/{m}",
                np.zeros((1, 2, 3)),
                np.broadcast_to(np.array(c, np.uint8), (1, 2, 3)).copy(),
                thickness=4.0,
                thickness_units="screen",
                visible=False,
            )
            for m, c in METHOD_COLORS.items()
        }
        self.targets = target.scene.add_point_cloud(
            f"{name}/targets",
            np.zeros((1, 3)),
            (30, 30, 30),
            point_size=0.012 * robot.size,
            point_shape="diamond",
            precision="float32",
            visible=False,
        )

    def clear(self) -> None:
        self.paths = {}
        for h in self.lines.values():
            h.visible = False
        self.targets.visible = False

    def set_targets(self, points: np.ndarray) -> None:
        pts = np.asarray(points, np.float32)
        cols = np.full(pts.shape, 30, dtype=np.uint8)
        _hide_or_set(self.targets, len(pts), points=pts, colors=cols)

    def extend(self, method: str, points: np.ndarray) -> None:
        """Append tip positions ``(K, 3)`` to ``method``'s trail and redraw it."""
        path = self.paths.setdefault(method, [])
        path.append(np.asarray(points, dtype=float))
        pts = np.concatenate(path)
        segs = np.stack([pts[:-1], pts[1:]], axis=1)
        cols = np.broadcast_to(np.array(METHOD_COLORS[method], np.uint8), segs.shape).copy()
        _hide_or_set(self.lines[method], len(segs), points=segs, colors=cols)


class PointChainLayer(_Layer):
    """Original point FABRIK's chain: its joint points (squares) and links (thin dark lines),
    with its name at the tip."""

    def __init__(self, target: Target, robot: Robot, name: str = "/points") -> None:
        size = robot.size
        n = robot.chain.dof
        self.root = target.scene.add_frame(name, show_axes=False, visible=False)
        self.lines = target.scene.add_line_segments(
            f"{name}/links",
            np.zeros((n, 2, 3)),
            POINT_COLOR,
            thickness=3.0,
            thickness_units="screen",
        )
        self.joints = target.scene.add_point_cloud(
            f"{name}/joints",
            np.zeros((n + 1, 3)),
            POINT_COLOR,
            point_size=0.014 * size,
            point_shape="square",
            precision="float32",
        )
        self.label = target.scene.add_label(
            f"{name}/label", "point FABRIK", position=(0.0, 0.0, 0.0), font_screen_scale=1.1
        )

    def draw(self, points: np.ndarray | None) -> None:
        """The chain at ``points (dof + 1, 3)`` (base frame), or hidden for ``None``."""
        if points is None:
            self.root.visible = False
            return
        pts = np.asarray(points, dtype=np.float32)
        self.lines.points = np.stack([pts[:-1], pts[1:]], axis=1)
        self.joints.points = pts
        self.label.position = tuple(float(x) for x in pts[-1])
        self.root.visible = True


class ClosedFormLayer(_Layer):
    """The closed-form solutions of the target as faint copies of the robot (one batched-mesh
    node per link, one instance per solution) with their numbers at the elbow."""

    MAX = 8  # a 6R arm with a shoulder point and a spherical wrist has at most 8

    def __init__(self, target: Target, robot: Robot, name: str = "/closed") -> None:
        self.robot = robot
        self.root = target.scene.add_frame(name, show_axes=False, visible=False)
        self.links = _link_copies(target, robot, name, CLOSED_COLOR, 0.22)
        self.labels = [
            target.scene.add_label(f"{name}/n{k}", "", font_screen_scale=1.0, visible=False)
            for k in range(self.MAX)
        ]

    def draw(self, closed: Closed | None) -> None:
        """The solutions of ``closed``, or hidden for ``None`` or none to draw."""
        if closed is None or len(closed.q) == 0:
            self.root.visible = False
            return
        chain = self.robot.chain
        poses = chain.link_poses(chain.frames(closed.q))  # (K, L, 8)
        links = list(self.robot.ghost_links)
        wxyz = np.swapaxes(dqfabrik_rotation(poses[:, links]), 0, 1)
        pos = np.swapaxes(dqfabrik_translation(poses[:, links]), 0, 1)
        k = len(closed.q)
        for handle, w, p in zip(self.links, wxyz, pos):
            handle.batched_wxyzs = w
            handle.batched_positions = p
            handle.batched_colors = np.broadcast_to(np.array(CLOSED_COLOR, np.uint8), (k, 3)).copy()
            handle.batched_opacities = np.ones(k)
        # Solutions that share an elbow share a label: "1, 2".
        groups: dict[tuple, list[int]] = {}
        for i, e in enumerate(closed.elbows):
            groups.setdefault(tuple(np.round(e, 4)), []).append(i + 1)
        for label, (where, numbers) in zip(self.labels, groups.items()):
            label.text = ", ".join(str(n) for n in numbers)
            label.position = where
            label.visible = True
        for label in self.labels[len(groups) :]:
            label.visible = False
        self.root.visible = True


class ReachLayer(_Layer):
    """A translucent sphere of the arm's reach about its first joint, shown when a target lies
    beyond it."""

    def __init__(self, target: Target, robot: Robot, name: str = "/reach") -> None:
        chain = robot.chain
        self.root = target.scene.add_icosphere(
            name,
            radius=float(chain.reach),
            color=(150, 150, 160),
            subdivisions=4,
            opacity=0.12,
            position=tuple(dqfabrik_translation(chain.offsets[0])),
            cast_shadow=False,
            receive_shadow=False,
            visible=False,
        )


class ArmLayers(_Layer):
    """One method's arm in the scene: the robot, its ghosts and step skeleton, and a label,
    under a frame at ``offset`` (the compare arm stands beside the main one, with a copy of
    the target)."""

    def __init__(
        self,
        target: Target,
        robot: Robot,
        method: str,
        prefix: str = "",
        offset: np.ndarray | None = None,
    ) -> None:
        self.method = method
        self.root = target.scene.add_frame(
            prefix or "/main",
            show_axes=False,
            position=tuple(np.zeros(3) if offset is None else offset),
        )
        self.robot = RobotLayer(target, robot, f"{prefix}/robot")
        self.ghosts = GhostLayer(target, robot, f"{prefix}/ghosts", method)
        self.step = StepLayer(target, robot, f"{prefix}/step")
        self.points = PointChainLayer(target, robot, f"{prefix}/points")
        rgb = np.array(METHOD_COLORS[method], np.uint8)
        self.tip_path = target.scene.add_line_segments(
            f"{prefix}/tip_path",
            np.zeros((1, 2, 3)),
            np.broadcast_to(rgb, (1, 2, 3)).copy(),
            thickness=2.5,
            thickness_units="screen",
            visible=False,
        )
        size = robot.size
        self.label = target.scene.add_label(
            f"{prefix}/label",
            METHOD_LABELS[method],
            position=(0.0, 0.0, -0.06 * size),
            font_screen_scale=1.3,
            visible=False,
        )
        self.target = (
            target.scene.add_frame(
                f"{prefix}/target",
                axes_length=0.12 * size,
                axes_radius=0.005 * size,
                visible=False,
            )
            if prefix
            else None
        )

    def draw_tip_path(self, points: np.ndarray) -> None:
        """The tip's path ``(K, 3)`` over the iterations so far, in the method's colour."""
        pts = np.asarray(points, dtype=np.float32)
        if len(pts) < 2:
            self.tip_path.visible = False
            return
        segs = np.stack([pts[:-1], pts[1:]], axis=1)
        cols = np.broadcast_to(np.array(METHOD_COLORS[self.method], np.uint8), segs.shape)
        _hide_or_set(self.tip_path, len(segs), points=segs, colors=cols.copy())

    def set_method(self, method: str) -> None:
        self.method = method
        self.ghosts.method = method
        self.label.text = METHOD_LABELS[method]

    def show_target(self, pose: np.ndarray | None) -> None:
        """The compare arm's copy of the target ``(4, 4)`` (its base frame)."""
        if self.target is None:
            return
        if pose is None:
            self.target.visible = False
            return
        self.target.wxyz, self.target.position = pose_parts(pose)
        self.target.visible = True

    def remove(self) -> None:
        for layer in (self.robot, self.ghosts, self.step, self.points):
            layer.remove()
        self.label.remove()
        self.tip_path.remove()
        if self.target is not None:
            self.target.remove()
        self.root.remove()

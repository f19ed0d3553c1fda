"""Turn a URDF (through yourdfpy's parser) into a :class:`~dqfabrik.chain.Chain`.

Choices the URDF format leaves open, made here once:

* The base defaults to the URDF's root link (``world`` if the file has one).
* The tip defaults to the end of the longest path of revolute/continuous joints below the base.
  Paths through prismatic, planar, floating or mimic joints, and through joints that other joints
  mimic (a gripper's driving joint), do not count. If the longest paths end in different branches
  (two revolute fingers), the tip is their deepest common link. From there the tip follows fixed
  joints while there is exactly one fixed child (``flange`` -> ``tool0``).
* Fixed joints on the path fold into the next joint's offset; joints off the path are ignored by
  the solver (they are kept, at zero moved inside their limits, only to place links for drawing).
* Axes are normalised with their sign kept, in the joint's own frame (after its ``origin``).
* A revolute joint with no ``<limit>`` lower/upper is treated as unlimited, like a continuous one.
"""

from __future__ import annotations

import logging
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from . import dq
from .chain import Chain
from .errors import DQFabrikError

__all__ = ["chain_from_urdf", "load_urdf"]

_MOVING = ("revolute", "continuous")
_UNSUPPORTED = ("prismatic", "planar", "floating")


def load_urdf(path: str | Path, **kwargs: object):
    """Load a URDF with yourdfpy; :class:`DQFabrikError` naming the file if it cannot be read.

    ``kwargs`` go to ``yourdfpy.URDF.load`` (default: no meshes, no scene graph: fast).
    """
    import yourdfpy

    path = Path(path)
    if not path.is_file():
        raise DQFabrikError(f"URDF file not found: {path}")
    try:  # yourdfpy's parser recovers from broken XML; a broken file is an error here
        root = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as exc:
        raise DQFabrikError(f"{path} is not well-formed XML: {exc}") from exc
    if root.tag != "robot":
        raise DQFabrikError(f"{path} is not a URDF: its root element is <{root.tag}>, not <robot>")
    opts = {"build_scene_graph": False, "load_meshes": False, "load_collision_meshes": False}
    opts.update(kwargs)
    logger = logging.getLogger("yourdfpy")
    level = logger.level
    logger.setLevel(logging.CRITICAL)  # yourdfpy logs and carries on; we raise instead
    try:
        urdf = yourdfpy.URDF.load(str(path), **opts)
    except Exception as exc:  # lxml, KeyError, AttributeError... all mean "not a URDF"
        raise DQFabrikError(f"{path} is not a readable URDF: {type(exc).__name__}: {exc}") from exc
    finally:
        logger.setLevel(level)
    if urdf.robot is None or not urdf.robot.links:
        raise DQFabrikError(f"{path} is not a URDF: no <robot> with <link> elements")
    return urdf


class _Tree:
    """The link/joint tree of a parsed URDF, with name lookups."""

    def __init__(self, robot: object, source: str) -> None:
        self.source = source
        self.links = [link.name for link in robot.links]
        self.joints = {j.name: j for j in robot.joints}
        self.parent_joint: dict[str, object] = {}
        self.children: dict[str, list[object]] = {name: [] for name in self.links}
        for j in robot.joints:
            for end in (j.parent, j.child):
                if end not in self.children:
                    raise DQFabrikError(f"{source}: joint '{j.name}' names unknown link '{end}'")
            if j.child in self.parent_joint:
                raise DQFabrikError(
                    f"{source}: link '{j.child}' is the child of two joints "
                    f"('{self.parent_joint[j.child].name}' and '{j.name}')"
                )
            self.parent_joint[j.child] = j
            self.children[j.parent].append(j)
        self.mimicked = {j.mimic.joint for j in robot.joints if j.mimic is not None}

    def roots(self) -> list[str]:
        return [name for name in self.links if name not in self.parent_joint]

    def check_link(self, name: str, role: str) -> None:
        if name not in self.children:
            close = ", ".join(sorted(self.links)[:12])
            raise DQFabrikError(
                f"{self.source}: {role} link '{name}' does not exist (links: {close}"
                + (", ..." if len(self.links) > 12 else "")
                + ")"
            )

    def path(self, base: str, tip: str) -> list[object]:
        """Joints from ``base`` down to ``tip``; error if ``tip`` is not below ``base``."""
        joints = []
        link = tip
        while link != base:
            j = self.parent_joint.get(link)
            if j is None:
                raise DQFabrikError(f"{self.source}: tip link '{tip}' is not below base '{base}'")
            joints.append(j)
            link = j.parent
        return joints[::-1]

    def default_tip(self, base: str) -> str:
        """The end of the longest path of counted revolute joints below ``base``."""
        # Depth-first walk: count[link] = counted revolute joints on the path from the base.
        # Other joints (fixed, prismatic, mimic, gripper drivers) are walked through but not
        # counted; if one of them ends up on the chosen path, building the chain names it.
        count: dict[str, int] = {base: 0}
        last_joint: dict[str, str | None] = {base: None}
        stack = [base]
        order = []
        while stack:
            link = stack.pop()
            order.append(link)
            for j in self.children[link]:
                counted = j.type in _MOVING and j.mimic is None and j.name not in self.mimicked
                count[j.child] = count[link] + int(counted)
                last_joint[j.child] = j.name if counted else last_joint[link]
                stack.append(j.child)
        best = max(count.values())
        if best == 0:
            raise DQFabrikError(f"{self.source}: no revolute or continuous joint below '{base}'")
        ends = sorted({last_joint[link] for link in order if count[link] == best})
        starts = [self.joints[name].child for name in ends]
        tip = starts[0] if len(starts) == 1 else self._common_ancestor(starts)
        while True:
            fixed = [j for j in self.children[tip] if j.type == "fixed"]
            if len(fixed) != 1:
                return tip
            tip = fixed[0].child

    def _ancestors(self, link: str) -> list[str]:
        out = [link]
        while link in self.parent_joint:
            link = self.parent_joint[link].parent
            out.append(link)
        return out

    def _common_ancestor(self, links: list[str]) -> str:
        chains = [self._ancestors(link) for link in links]
        shared = set(chains[0]).intersection(*chains[1:])
        return next(link for link in chains[0] if link in shared)


def _origin(joint: object) -> np.ndarray:
    m = np.eye(4) if joint.origin is None else np.asarray(joint.origin, dtype=float)
    return dq.from_matrix(m)


def _zero_motion(joint: object) -> np.ndarray:
    """A non-chain joint's pose at zero moved inside its limits (for drawing links only)."""
    if joint.type not in ("revolute", "continuous", "prismatic"):
        return dq.identity()
    value = 0.0
    if joint.mimic is not None:
        value = float(joint.mimic.offset or 0.0)
    lim = joint.limit
    if joint.type != "continuous" and lim is not None:
        lo = -np.inf if lim.lower is None else lim.lower
        hi = np.inf if lim.upper is None else lim.upper
        value = float(np.clip(value, lo, hi))
    axis = np.asarray(joint.axis if joint.axis is not None else [1.0, 0.0, 0.0], dtype=float)
    n = np.linalg.norm(axis)
    if n < 1e-12:
        return dq.identity()
    axis = axis / n
    if joint.type == "prismatic":
        return dq.from_translation(value * axis)
    return dq.from_rotation(dq.from_axis_angle(axis, value))


def chain_from_urdf(
    urdf: str | Path | object,
    *,
    base_link: str | None = None,
    tip_link: str | None = None,
) -> Chain:
    """Build the :class:`Chain` from ``base_link`` to ``tip_link`` of a URDF (path or yourdfpy)."""
    if isinstance(urdf, (str, Path)):
        source = str(urdf)
        urdf = load_urdf(urdf)
    else:
        source = getattr(urdf, "_filename", None) or getattr(urdf.robot, "name", "URDF")
    tree = _Tree(urdf.robot, source)

    if base_link is None:
        roots = tree.roots()
        if len(roots) != 1:
            raise DQFabrikError(f"{source}: expected one root link, found {roots}")
        base_link = roots[0]
    tree.check_link(base_link, "base")
    if tip_link is None:
        tip_link = tree.default_tip(base_link)
    tree.check_link(tip_link, "tip")

    axes, offsets, lower, upper, names = [], [], [], [], []
    pending = dq.identity()  # fixed transforms since the last chain joint
    chain_joint_index: dict[str, int] = {}
    for j in tree.path(base_link, tip_link):
        if j.type in _UNSUPPORTED:
            raise DQFabrikError(
                f"{source}: joint '{j.name}' on the path from '{base_link}' to '{tip_link}' is "
                f"{j.type}; only revolute, continuous and fixed joints are supported"
            )
        if j.type == "fixed":
            pending = dq.mul(pending, _origin(j))
            continue
        if j.type not in _MOVING:
            raise DQFabrikError(f"{source}: joint '{j.name}' has unknown type '{j.type}'")
        if j.mimic is not None:
            raise DQFabrikError(
                f"{source}: joint '{j.name}' on the path mimics '{j.mimic.joint}'; "
                "mimic joints cannot be chain joints"
            )
        axis = np.asarray(j.axis if j.axis is not None else [1.0, 0.0, 0.0], dtype=float)
        norm = np.linalg.norm(axis)
        if not np.isfinite(norm) or norm < 1e-12:
            raise DQFabrikError(f"{source}: joint '{j.name}' has a zero-length axis {axis}")
        lim = j.limit
        if j.type == "continuous" or lim is None or lim.lower is None or lim.upper is None:
            lo, hi = -np.inf, np.inf
        else:
            lo, hi = float(lim.lower), float(lim.upper)
            if lo > hi:
                raise DQFabrikError(
                    f"{source}: joint '{j.name}' has lower limit {lo} above upper limit {hi}"
                )
        chain_joint_index[j.name] = len(names)
        axes.append(axis / norm)
        offsets.append(dq.mul(pending, _origin(j)))
        lower.append(lo)
        upper.append(hi)
        names.append(j.name)
        pending = dq.identity()
    if not names:
        raise DQFabrikError(
            f"{source}: no revolute or continuous joint between '{base_link}' and '{tip_link}'"
        )
    offsets.append(pending)

    link_names, link_parents, link_offsets = _attached_links(tree, base_link, chain_joint_index)
    return Chain(
        axes=np.array(axes),
        offsets=np.array(offsets),
        lower=np.array(lower),
        upper=np.array(upper),
        joint_names=tuple(names),
        base_link=base_link,
        tip_link=tip_link,
        link_names=link_names,
        link_parents=link_parents,
        link_offsets=link_offsets,
        source=source,
    )


def _attached_links(
    tree: _Tree, base: str, chain_joint_index: dict[str, int]
) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """Every link below ``base``, as (frame index, fixed offset): index 0 is the base frame,
    ``j + 1`` is chain joint ``j``'s frame. Off-path joints sit at zero inside their limits."""
    names, parents, offsets = [base], [0], [dq.identity()]
    stack = [(base, 0, dq.identity())]
    while stack:
        link, index, pose = stack.pop()
        for j in tree.children[link]:
            if j.name in chain_joint_index:
                child = (j.child, chain_joint_index[j.name] + 1, dq.identity())
            else:
                child = (j.child, index, dq.mul(dq.mul(pose, _origin(j)), _zero_motion(j)))
            names.append(child[0])
            parents.append(child[1])
            offsets.append(child[2])
            stack.append(child)
    return tuple(names), np.array(parents, dtype=np.intp), np.array(offsets)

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

Checks made before yourdfpy sees the file (its parser crashes or carries on silently on these):
every number it reads parses and has the right count (``xyz`` three, ``rgba`` four, a mesh
``scale`` one or three), the kinematic ones are finite; links and joints have unique names; each
joint has a ``<parent>`` and a ``<child>`` that exist; no link has two parents; no joint cycle.
Every message names the file and the link or joint.
"""

from __future__ import annotations

import logging
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from . import dq
from .errors import DQFabrikError

__all__ = ["chain_fields", "check_tree", "load_urdf"]

_MOVING = ("revolute", "continuous")
_UNSUPPORTED = ("prismatic", "planar", "floating")

# Numeric attributes yourdfpy reads, by element: (attribute, allowed counts, must be finite).
# Kinematics and geometry must be finite; dynamics and inertia only need to parse.
_NUMBERS: dict[str, tuple[tuple[str, tuple[int, ...], bool], ...]] = {
    "origin": (("xyz", (3,), True), ("rpy", (3,), True)),
    "axis": (("xyz", (3,), True),),
    "limit": (
        ("lower", (1,), True),
        ("upper", (1,), True),
        ("effort", (1,), False),
        ("velocity", (1,), False),
    ),
    "mimic": (("multiplier", (1,), True), ("offset", (1,), True)),
    "box": (("size", (3,), True),),
    "cylinder": (("radius", (1,), True), ("length", (1,), True)),
    "capsule": (("radius", (1,), True), ("length", (1,), True)),
    "sphere": (("radius", (1,), True),),
    "mesh": (("scale", (1, 3), True),),
    "color": (("rgba", (4,), False),),
    "mass": (("value", (1,), False),),
    "inertia": tuple((k, (1,), False) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")),
    "dynamics": (("damping", (1,), False), ("friction", (1,), False)),
    "calibration": (("rising", (1,), False), ("falling", (1,), False)),
    "safety_controller": tuple(
        (k, (1,), False)
        for k in ("soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity")
    ),
}


MAX_LENGTH = 1e6
"""Largest origin offset accepted (m): beyond it the solver's sums of squares lose all digits."""


def _length(v: np.ndarray) -> float:
    """Euclidean length without overflow for huge entries (``1e300 0 0`` is a valid axis)."""
    big = float(np.max(np.abs(v))) if np.size(v) else 0.0
    if big == 0.0 or not np.isfinite(big):
        return big
    return big * float(np.linalg.norm(v / big))


def _check_numbers(element: ElementTree.Element, where: str) -> None:
    """Every numeric attribute below ``element`` parses, has its count, is finite if it must."""
    for sub in element.iter():
        for attr, counts, finite in _NUMBERS.get(sub.tag, ()):
            text = sub.get(attr)
            if text is None:
                continue
            words = text.replace(",", " ").split() if attr == "scale" else text.split()
            try:
                values = [float(w) for w in words]
            except ValueError:
                raise DQFabrikError(
                    f'{where}: <{sub.tag} {attr}="{text}"> is not a number list'
                ) from None
            if len(values) not in counts:
                need = " or ".join(str(c) for c in counts)
                raise DQFabrikError(
                    f'{where}: <{sub.tag} {attr}="{text}"> has {len(values)} numbers, needs {need}'
                )
            if finite and not all(np.isfinite(values)):
                hint = ""
                if sub.tag == "limit":
                    hint = " (leave lower/upper out, or use type continuous, for no limit)"
                raise DQFabrikError(f'{where}: <{sub.tag} {attr}="{text}"> is not finite{hint}')
            if sub.tag == "origin" and attr == "xyz" and max(map(abs, values)) > MAX_LENGTH:
                raise DQFabrikError(f'{where}: <origin xyz="{text}"> is beyond {MAX_LENGTH:g} m')


def _check_xml(root: ElementTree.Element, source: str) -> None:
    """Names, parents, children and numbers of a URDF's XML, before yourdfpy parses it."""
    links: list[str] = []
    for k, el in enumerate(root.findall("link")):
        name = el.get("name")
        if not name:
            raise DQFabrikError(f"{source}: <link> number {k + 1} has no name")
        _check_numbers(el, f"{source}: link '{name}'")
        links.append(name)
    joints: list[tuple[str, str, str]] = []
    for k, el in enumerate(root.findall("joint")):
        name = el.get("name")
        if not name:
            raise DQFabrikError(f"{source}: <joint> number {k + 1} has no name")
        where = f"{source}: joint '{name}'"
        ends = []
        for tag in ("parent", "child"):
            sub = el.find(tag)
            if sub is None or not sub.get("link"):
                raise DQFabrikError(f'{where} has no <{tag} link="..."/>')
            ends.append(sub.get("link"))
        mimic = el.find("mimic")
        if mimic is not None and not mimic.get("joint"):
            raise DQFabrikError(f'{where}: <mimic> has no joint="..."')
        _check_numbers(el, where)
        joints.append((name, ends[0], ends[1]))
    check_tree(links, joints, source)


def check_tree(links: list[str], joints: list[tuple[str, str, str]], source: str) -> None:
    """``DQFabrikError`` unless ``joints`` ``(name, parent, child)`` over ``links`` form a forest.

    Names must be unique, every joint must name existing links, no link may have two parent
    joints, and no joint cycle may exist. Every walk here has a visited set, so this ends on
    any input.
    """
    seen: set[str] = set()
    for name in links:
        if name in seen:
            raise DQFabrikError(f"{source}: two links are named '{name}'")
        seen.add(name)
    parent_of: dict[str, tuple[str, str]] = {}  # child -> (joint, parent)
    joint_names: set[str] = set()
    for name, parent, child in joints:
        if name in joint_names:
            raise DQFabrikError(f"{source}: two joints are named '{name}'")
        joint_names.add(name)
        for end in (parent, child):
            if end not in seen:
                raise DQFabrikError(f"{source}: joint '{name}' names unknown link '{end}'")
        if parent == child:
            raise DQFabrikError(f"{source}: joint '{name}' joins link '{child}' to itself")
        if child in parent_of:
            raise DQFabrikError(
                f"{source}: link '{child}' is the child of two joints "
                f"('{parent_of[child][0]}' and '{name}')"
            )
        parent_of[child] = (name, parent)
    # With one parent per link, a link not reached from a root lies on or below a cycle.
    children: dict[str, list[str]] = {}
    for child, (_, parent) in parent_of.items():
        children.setdefault(parent, []).append(child)
    reached: set[str] = set()
    stack = [name for name in links if name not in parent_of]
    while stack:
        link = stack.pop()
        if link in reached:
            continue
        reached.add(link)
        stack.extend(children.get(link, ()))
    if len(reached) == len(seen):
        return
    start = next(name for name in links if name not in reached)
    on_path: list[str] = []
    visited: set[str] = set()
    link = start
    while link not in visited:  # walk up until a link repeats: that is the cycle
        visited.add(link)
        on_path.append(link)
        link = parent_of[link][1]
    cycle = on_path[on_path.index(link) :][::-1]
    names = " -> ".join([*cycle, cycle[0]])
    joints_on = ", ".join(f"'{parent_of[c][0]}'" for c in [*cycle[1:], cycle[0]])
    raise DQFabrikError(f"{source}: joint cycle {names} (joints {joints_on})")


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
    _check_xml(root, str(path))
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
        # A yourdfpy.URDF built in code skips load_urdf's checks: the same tree checks here.
        check_tree(self.links, [(j.name, j.parent, j.child) for j in robot.joints], source)
        for j in robot.joints:
            _check_joint_values(j, source)
        self.joints = {j.name: j for j in robot.joints}
        self.parent_joint: dict[str, object] = {}
        self.children: dict[str, list[object]] = {name: [] for name in self.links}
        for j in robot.joints:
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
            if j is None or len(joints) > len(self.links):  # the bound: no walk loops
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
                if j.child in count:  # a cycle (check_tree rejects them; this bounds the walk)
                    continue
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
        seen = {tip}
        while True:
            fixed = [j for j in self.children[tip] if j.type == "fixed"]
            if len(fixed) != 1 or fixed[0].child in seen:
                return tip
            tip = fixed[0].child
            seen.add(tip)

    def _ancestors(self, link: str) -> list[str]:
        out = [link]
        while link in self.parent_joint and len(out) <= len(self.links):
            link = self.parent_joint[link].parent
            out.append(link)
        return out

    def _common_ancestor(self, links: list[str]) -> str:
        chains = [self._ancestors(link) for link in links]
        shared = set(chains[0]).intersection(*chains[1:])
        return next(link for link in chains[0] if link in shared)


def _check_joint_values(joint: object, source: str) -> None:
    """A parsed joint's origin, axis, limits and mimic are finite and of the right shape."""
    where = f"{source}: joint '{joint.name}'"
    if joint.origin is not None:
        m = np.asarray(joint.origin, dtype=float)
        if m.shape != (4, 4) or not np.all(np.isfinite(m)):
            raise DQFabrikError(f"{where} has an origin that is not a finite 4x4 transform")
        if np.max(np.abs(m[:3, 3])) > MAX_LENGTH:
            raise DQFabrikError(f"{where} has an origin beyond {MAX_LENGTH:g} m: {m[:3, 3]}")
    if joint.axis is not None:
        a = np.asarray(joint.axis, dtype=float)
        if a.shape != (3,) or not np.all(np.isfinite(a)):
            raise DQFabrikError(f"{where} has an axis that is not 3 finite numbers: {a}")
    lim = joint.limit
    if lim is not None:
        for side in ("lower", "upper"):
            value = getattr(lim, side)
            if value is not None and not np.isfinite(float(value)):
                raise DQFabrikError(f"{where} has a non-finite {side} limit {value}")
    mimic = joint.mimic
    if mimic is not None:
        for key in ("multiplier", "offset"):
            value = getattr(mimic, key)
            if value is not None and not np.isfinite(float(value)):
                raise DQFabrikError(f"{where} has a non-finite mimic {key} {value}")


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
    n = _length(axis)
    if not np.isfinite(n) or n < 1e-12:
        return dq.identity()
    axis = axis / n
    if joint.type == "prismatic":
        return dq.from_translation(value * axis)
    return dq.from_rotation(dq.from_axis_angle(axis, value))


def chain_fields(
    urdf: str | Path | object,
    *,
    base_link: str | None = None,
    tip_link: str | None = None,
) -> dict[str, object]:
    """The fields of the :class:`~dqfabrik.chain.Chain` from ``base_link`` to ``tip_link`` of a
    URDF (path or yourdfpy), as keyword arguments (``Chain.from_urdf`` builds it)."""
    if isinstance(urdf, (str, Path)):
        source = str(urdf)
        urdf = load_urdf(urdf)
    else:
        source = getattr(urdf, "_filename", None) or getattr(urdf.robot, "name", "URDF")
    tree = _Tree(urdf.robot, source)

    if base_link is None:
        roots = tree.roots()
        if len(roots) != 1:
            raise DQFabrikError(
                f"{source}: expected one root link, found {len(roots)}: {roots}; "
                "name the base link to use"
            )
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
        norm = _length(axis)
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
    return dict(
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
    seen = {base}
    while stack:
        link, index, pose = stack.pop()
        for j in tree.children[link]:
            if j.child in seen:  # a cycle (check_tree rejects them; this bounds the walk)
                continue
            seen.add(j.child)
            if j.name in chain_joint_index:
                child = (j.child, chain_joint_index[j.name] + 1, dq.identity())
            else:
                child = (j.child, index, dq.mul(dq.mul(pose, _origin(j)), _zero_motion(j)))
            names.append(child[0])
            parents.append(child[1])
            offsets.append(child[2])
            stack.append(child)
    return tuple(names), np.array(parents, dtype=np.intp), np.array(offsets)

"""Robots for the visualiser: which URDF, its chain, its meshes, and the joint mapping.

No viser import. A :class:`RobotSpec` names a URDF (a shipped robot or a file) and an optional
tip link; :func:`load_robot` turns it into a :class:`Robot`: the solver's chain, one simplified
mesh per chain link for the ghosts, and the map from the chain's joint vector to the
configuration yourdfpy (and so ``ViserUrdf``) expects. Meshes referenced as ``package://`` or
relative paths are resolved next to the URDF; nothing is fetched from the network.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import trimesh

import dqfabrik

__all__ = [
    "GHOST_MAX_FACES",
    "Robot",
    "RobotSpec",
    "load_robot",
    "load_urdf_with_meshes",
    "resolve_mesh_path",
    "shipped_specs",
    "simplify",
    "spec_from_arg",
]

GHOST_MAX_FACES = 600
"""A link's ghost mesh above this many triangles is simplified (hull, then vertex clustering)."""


@dataclass(frozen=True)
class RobotSpec:
    """A robot to show: its dropdown label, URDF path and optional tip link."""

    label: str
    path: Path
    tip_link: str | None = None
    shipped: bool = False


def shipped_specs() -> list[RobotSpec]:
    """The robots dqfabrik ships, default first."""
    names = dqfabrik.robots.names()
    names.sort(key=lambda n: (n != dqfabrik.robots.DEFAULT, n))
    return [RobotSpec(n, dqfabrik.robots.path(n), shipped=True) for n in names]


def spec_from_arg(robot: str | None, tip_link: str | None = None) -> RobotSpec:
    """The spec for ``--robot``: a shipped name, or a path to a URDF file."""
    if robot is None:
        robot = dqfabrik.robots.DEFAULT
    if robot in dqfabrik.robots.names() and tip_link is None:
        return RobotSpec(robot, dqfabrik.robots.path(robot), shipped=True)
    path = Path(robot)
    if not path.is_file():
        if robot in dqfabrik.robots.names():
            path = dqfabrik.robots.path(robot)
        else:
            shipped = ", ".join(dqfabrik.robots.names())
            raise dqfabrik.DQFabrikError(
                f"--robot {robot!r} is neither a shipped robot ({shipped}) nor a URDF file"
            )
    label = path.stem if tip_link is None else f"{path.stem} (tip {tip_link})"
    return RobotSpec(label, path.resolve(), tip_link=tip_link)


def resolve_mesh_path(fname: str, urdf_dir: Path) -> str:
    """The local file a URDF mesh reference points at (``package://pkg/x``, ``file://``, relative).

    ``package://pkg/rest`` is looked up, for the URDF's folder and each of its parents, as
    ``<folder>/pkg/rest``, ``<folder>/rest`` and (if the folder is named ``pkg``)
    ``<folder>/rest``. When no candidate exists the first one is returned (yourdfpy then
    reports the missing file and skips the mesh).
    """
    urdf_dir = Path(urdf_dir).resolve()
    if fname.startswith("file://"):
        fname = fname[len("file://") :]
    if not fname.startswith("package://"):
        path = Path(fname)
        return str(path if path.is_absolute() else urdf_dir / path)
    pkg, _, rest = fname[len("package://") :].partition("/")
    candidates: list[Path] = []
    for folder in [urdf_dir, *list(urdf_dir.parents)[:4]]:
        candidates.append(folder / pkg / rest)
        candidates.append(folder / rest)
    for path in candidates:
        if path.is_file():
            return str(path)
    return str(candidates[0])


def load_urdf_with_meshes(path: Path):
    """A fresh ``yourdfpy.URDF`` with its visual scene (each ``ViserUrdf`` needs its own:
    ``update_cfg`` mutates it)."""
    import yourdfpy

    path = Path(path)
    logger = logging.getLogger("yourdfpy")
    level = logger.level
    logger.setLevel(logging.CRITICAL)  # a missing mesh is skipped, not an error here
    try:
        return yourdfpy.URDF.load(
            str(path),
            build_scene_graph=True,
            load_meshes=True,
            build_collision_scene_graph=False,
            load_collision_meshes=False,
            filename_handler=lambda fname: resolve_mesh_path(fname, path.parent),
        )
    finally:
        logger.setLevel(level)


def _link_meshes(urdf, link_names: tuple[str, ...]) -> dict[str, trimesh.Trimesh]:
    """Each link's visual geometry in the link's own frame, merged and simplified."""
    scene = urdf.scene
    parts: dict[str, list[trimesh.Trimesh]] = {}
    if scene is None:
        return {}
    for geom_name, mesh in scene.geometry.items():
        if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
            continue
        link = scene.graph.transforms.parents.get(geom_name)
        if link not in link_names:
            continue
        m = mesh.copy()
        m.apply_transform(urdf.get_transform(geom_name, link))
        parts.setdefault(link, []).append(m)
    out = {}
    for link, meshes in parts.items():
        merged = trimesh.util.concatenate(meshes) if len(meshes) > 1 else meshes[0]
        out[link] = simplify(merged, GHOST_MAX_FACES)
    return out


def _cluster(mesh: trimesh.Trimesh, cell: float) -> trimesh.Trimesh:
    """Vertex clustering: vertices in one ``cell``-sized voxel merge into their mean."""
    v = np.asarray(mesh.vertices)
    key = np.floor((v - v.min(axis=0)) / cell).astype(np.int64)
    _, inverse = np.unique(key, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    count = np.bincount(inverse)
    verts = np.zeros((count.size, 3))
    np.add.at(verts, inverse, v)
    verts /= count[:, None]
    faces = inverse[np.asarray(mesh.faces)]
    ok = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    faces = faces[ok]
    _, first = np.unique(np.sort(faces, axis=1), axis=0, return_index=True)
    return trimesh.Trimesh(verts, faces[np.sort(first)], process=False)


def simplify(mesh: trimesh.Trimesh, max_faces: int = GHOST_MAX_FACES) -> trimesh.Trimesh:
    """A ghost-quality copy of ``mesh`` with at most about ``max_faces`` triangles.

    Small meshes are kept. Larger ones become their convex hull, and when that is still too
    fine, the hull's vertices are clustered on ever coarser voxels (no extra dependency).
    """
    if len(mesh.faces) <= max_faces:
        return mesh
    hull = mesh.convex_hull
    if len(hull.faces) <= max_faces:
        return hull
    diag = float(np.linalg.norm(hull.extents)) or 1.0
    for cells in (40, 28, 20, 14, 10, 7, 5):
        out = _cluster(hull, diag / cells)
        if len(out.faces) <= max_faces and len(out.faces) >= 4:
            return out
    return trimesh.creation.box(extents=hull.extents, transform=hull.bounding_box.transform)


@dataclass(frozen=True, eq=False)
class Robot:
    """A loaded robot: the chain, ghost meshes, and the joint map for ``ViserUrdf``.

    Attributes:
        spec: what was loaded.
        chain: the solver's chain from the URDF root to the tip.
        ghost_links: indices into ``chain.link_names`` of links that move and have geometry.
        ghost_meshes: ``(vertices (V, 3), faces (F, 3))`` per entry of ``ghost_links``, in the
            link frame.
        actuated_names: ``yourdfpy`` actuated joints (mimic joints excluded).
        cfg_index: ``(dof,)`` position of each chain joint in ``actuated_names``.
        cfg_rest: ``(A,)`` the configuration of the actuated joints off the chain.
    """

    spec: RobotSpec
    chain: dqfabrik.Chain
    ghost_links: tuple[int, ...]
    ghost_meshes: tuple[tuple[np.ndarray, np.ndarray], ...]
    actuated_names: tuple[str, ...]
    cfg_index: np.ndarray
    cfg_rest: np.ndarray

    def cfg(self, q: np.ndarray) -> np.ndarray:
        """The ``ViserUrdf.update_cfg`` vector for chain angles ``q (dof,)``."""
        out = self.cfg_rest.copy()
        out[self.cfg_index] = q
        return out

    @property
    def size(self) -> float:
        """A length that frames the robot: its reach plus its shoulder height (m)."""
        return float(self.chain.reach + abs(shoulder(self.chain)[2]) * 0.5)


def shoulder(chain: dqfabrik.Chain) -> np.ndarray:
    """``(3,)`` the origin of the second joint (the first that swings the arm), base frame."""
    frames = chain.frames(chain.default_q())
    return dqfabrik.dq.translation(frames[min(1, chain.dof - 1)])


@lru_cache(maxsize=16)
def load_robot(spec: RobotSpec) -> Robot:
    """Load ``spec`` (cached: a robot is loaded once and shared, read-only, by all clients)."""
    if spec.shipped and spec.tip_link is None:
        chain = dqfabrik.robots.load(spec.label)
    else:
        chain = dqfabrik.Chain.from_urdf(spec.path, tip_link=spec.tip_link)
    urdf = load_urdf_with_meshes(spec.path)
    meshes = _link_meshes(urdf, chain.link_names)
    # Links fixed to the base never move: no ghost for them.
    links = tuple(
        i
        for i, name in enumerate(chain.link_names)
        if chain.link_parents[i] != 0 and name in meshes
    )
    ghost = tuple(
        (
            np.asarray(meshes[chain.link_names[i]].vertices, dtype=np.float32),
            np.asarray(meshes[chain.link_names[i]].faces, dtype=np.uint32),
        )
        for i in links
    )
    actuated = tuple(urdf.actuated_joint_names)
    missing = [n for n in chain.joint_names if n not in actuated]
    if missing:
        raise dqfabrik.DQFabrikError(f"{spec.path}: chain joints {missing} are not actuated")
    index = np.array([actuated.index(n) for n in chain.joint_names], dtype=np.intp)
    rest = np.zeros(len(actuated))
    for k, joint in enumerate(urdf.actuated_joints):
        lim = joint.limit
        if joint.type != "continuous" and lim is not None:
            lo = -np.inf if lim.lower is None else lim.lower
            hi = np.inf if lim.upper is None else lim.upper
            rest[k] = np.clip(0.0, lo, hi)
    return Robot(
        spec=spec,
        chain=chain,
        ghost_links=links,
        ghost_meshes=ghost,
        actuated_names=actuated,
        cfg_index=index,
        cfg_rest=rest,
    )

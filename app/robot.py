"""Robots for the visualiser: which URDF, its chain, its meshes, and the joint mapping.

No viser import. A :class:`RobotSpec` names a URDF (a shipped robot or a file), optional base and
tip links and the package folders its meshes may use; :func:`load_robot` turns it into a
:class:`Robot`: the solver's chain, one simplified mesh per chain link for the ghosts, and the
map from the chain's joint vector to the configuration yourdfpy (and so ``ViserUrdf``) expects.

Mesh files are untrusted input (what is read is drawn in every browser tab), so
:func:`resolve_mesh_path` reads only regular files inside the URDF's folder or inside a package
folder the user named (``--package-dir NAME=PATH``, or a folder ``NAME`` in one of the
``ROS_PACKAGE_PATH`` folders). ``../`` escapes, ``file://`` and absolute paths elsewhere, and
symlinks that lead out are refused. A mesh that cannot be read (broken, empty, an unsupported
format, a text file) is skipped: each refusal is one warning naming the file and the link, and
the robot still shows. Nothing is fetched from the network. What is read keeps no name or
metadata of its file (each mesh is named after its link), and a spec with ``meshes=False``
draws each mesh as its bounding box (what an exported lesson holds unless told otherwise).
"""

from __future__ import annotations

import logging
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import trimesh

import dqfabrik
from dqfabrik.urdf import load_urdf

__all__ = [
    "GHOST_MAX_FACES",
    "MAX_MESH_BYTES",
    "MeshBounds",
    "MeshRefused",
    "Robot",
    "RobotSpec",
    "load_robot",
    "load_urdf_with_meshes",
    "mesh_links",
    "resolve_mesh_path",
    "shipped_specs",
    "simplify",
    "spec_from_arg",
    "without_meshes",
]

GHOST_MAX_FACES = 600
"""A link's ghost mesh above this many triangles is simplified (hull, then vertex clustering)."""

MAX_MESH_BYTES = 200 * 2**20
"""A mesh file larger than this is not read (the biggest vendor meshes are a few tens of MB)."""

_log = logging.getLogger(__name__)


@dataclass(frozen=True)
class RobotSpec:
    """A robot to show: its dropdown label, URDF path, optional base and tip links, and the
    package folders (``(name, folder)`` pairs) that its ``package://`` meshes may be read from."""

    label: str
    path: Path
    tip_link: str | None = None
    shipped: bool = False
    base_link: str | None = None
    packages: tuple[tuple[str, Path], ...] = field(default=())
    meshes: bool = True
    """False: each link drawn from a mesh file is drawn as that mesh's bounding box instead
    (:func:`without_meshes`): nothing of the mesh but its bounds leaves the loader."""


def shipped_specs() -> list[RobotSpec]:
    """The robots dqfabrik ships, default first."""
    names = dqfabrik.robots.names()
    names.sort(key=lambda n: (n != dqfabrik.robots.DEFAULT, n))
    return [RobotSpec(n, dqfabrik.robots.path(n), shipped=True) for n in names]


def spec_from_arg(
    robot: str | None,
    tip_link: str | None = None,
    base_link: str | None = None,
    packages: Sequence[tuple[str, Path]] = (),
) -> RobotSpec:
    """The spec for ``--robot``: a shipped name, or a path to a URDF file."""
    if robot is None:
        robot = dqfabrik.robots.DEFAULT
    default = tip_link is None and base_link is None
    if robot in dqfabrik.robots.names() and default:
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
    parts = [f"base {base_link}"] if base_link is not None else []
    parts += [f"tip {tip_link}"] if tip_link is not None else []
    label = path.stem + (f" ({', '.join(parts)})" if parts else "")
    pkgs = tuple((name, Path(folder).resolve()) for name, folder in packages)
    return RobotSpec(label, path.resolve(), tip_link=tip_link, base_link=base_link, packages=pkgs)


class MeshRefused(dqfabrik.DQFabrikError):
    """A mesh reference that is not read: outside the allowed folders, missing or not a file."""


def _ros_package(name: str) -> Path | None:
    """Folder of package ``name`` on ``ROS_PACKAGE_PATH`` (``F/name`` or ``F`` named ``name``)."""
    for entry in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        if not entry:
            continue
        folder = Path(entry).expanduser()
        for candidate in (folder / name, folder):
            if candidate.name == name and candidate.is_dir():
                return candidate.resolve()
    return None


def resolve_mesh_path(
    fname: str, urdf_dir: Path, packages: Sequence[tuple[str, Path]] = ()
) -> Path:
    """The regular file a URDF mesh reference points at, or :class:`MeshRefused` saying why.

    ``package://NAME/rest`` is read from the folder the user gave for ``NAME`` (``packages``,
    then ``ROS_PACKAGE_PATH``), else from ``urdf_dir/NAME/rest`` or ``urdf_dir/rest``. Relative
    paths are taken from ``urdf_dir``; absolute and ``file://`` paths are accepted only when they
    lie inside ``urdf_dir`` or a named package folder. The check is made on the path with every
    symlink followed, so ``..`` and symlinks cannot lead out.
    """
    urdf_dir = Path(urdf_dir).resolve()
    named = dict(packages)
    roots = [urdf_dir, *(Path(p).resolve() for p in named.values())]
    if fname.startswith("package://"):
        pkg, _, rest = fname[len("package://") :].partition("/")
        base = Path(named[pkg]) if pkg in named else _ros_package(pkg)
        if base is not None:
            roots.append(base.resolve())
            candidates = [base / rest]
        else:
            candidates = [urdf_dir / pkg / rest, urdf_dir / rest]
            if not any(c.exists() for c in candidates):
                raise MeshRefused(
                    f"package '{pkg}' is not known: name its folder with --package-dir "
                    f"{pkg}=PATH (or put its parent folder on ROS_PACKAGE_PATH)"
                )
    else:
        rest = fname[len("file://") :] if fname.startswith("file://") else fname
        candidates = [urdf_dir / rest]  # an absolute rest replaces urdf_dir
    path = next((c for c in candidates if c.exists()), candidates[0])
    real = path.resolve()
    if not any(real.is_relative_to(root) for root in roots):
        raise MeshRefused(
            f"{real} is outside the URDF's folder {urdf_dir} and the named package folders"
        )
    if not real.exists():
        raise MeshRefused(f"{real} does not exist")
    if not real.is_file():
        raise MeshRefused(f"{real} is not a regular file")
    size = real.stat().st_size
    if size > MAX_MESH_BYTES:
        raise MeshRefused(f"{real} has {size / 2**20:.0f} MiB, over {MAX_MESH_BYTES >> 20} MiB")
    return real


@lru_cache(maxsize=256)
def _mesh_problem(path: str, mtime_ns: int, size: int) -> str | None:
    """Why trimesh cannot give triangles from ``path`` (None: it can). Cached per file version."""
    del mtime_ns, size  # part of the cache key only
    try:
        loaded = trimesh.load(path, force="scene", ignore_broken=True)
    except Exception as exc:  # any loader failure, ImportError of an optional one included
        text = str(exc).splitlines()[0][:120] if str(exc) else ""
        name = type(exc).__name__
        return text if text.startswith(name) else f"{name}: {text}".rstrip(": ")
    meshes = [g for g in loaded.geometry.values() if isinstance(g, trimesh.Trimesh)]
    if not any(len(m.faces) for m in meshes):
        return "no triangles in it"
    if not all(np.all(np.isfinite(m.vertices)) for m in meshes):
        return "NaN or inf vertices"
    return None


_warned: set[tuple[str, str]] = set()


def _warn_once(message: str, key: tuple[str, str]) -> None:
    """Log ``message`` once per process (every tab loads the URDF again)."""
    if key not in _warned:
        _warned.add(key)
        _log.warning(message)


def _mesh_handler(urdf_path: Path, robot: object, packages: Sequence[tuple[str, Path]]):
    """A yourdfpy ``filename_handler``: the checked file, or ``""`` (yourdfpy skips the mesh)."""
    links: dict[str, list[str]] = {}
    for link in robot.links:
        for visual in link.visuals:
            mesh = visual.geometry.mesh if visual.geometry is not None else None
            if mesh is not None and mesh.filename:
                links.setdefault(mesh.filename, []).append(link.name)

    def handler(fname: str) -> str:
        where = f"{urdf_path}: link {', '.join(repr(n) for n in links.get(fname, ['?']))}"
        try:
            path = resolve_mesh_path(fname, urdf_path.parent, packages)
        except MeshRefused as exc:
            _warn_once(f"{where}: mesh {fname!r} not read: {exc}", (str(urdf_path), fname))
            return ""
        stat = path.stat()
        problem = _mesh_problem(str(path), stat.st_mtime_ns, stat.st_size)
        if problem is not None:
            _warn_once(f"{where}: mesh {path} skipped: {problem}", (str(urdf_path), fname))
            return ""
        return str(path)

    return handler


def _subtree(robot: object, base: str) -> object:
    """A copy of a yourdfpy ``Robot`` with only ``base`` and what hangs below it."""
    import yourdfpy

    below: dict[str, list[object]] = {}
    for j in robot.joints:
        below.setdefault(j.parent, []).append(j)
    keep, joints, stack = {base}, set(), [base]
    while stack:  # the tree is checked (no cycles); the visited set bounds the walk anyway
        for j in below.get(stack.pop(), ()):
            if j.child not in keep:
                keep.add(j.child)
                joints.add(j.name)
                stack.append(j.child)
    return yourdfpy.Robot(
        name=robot.name,
        links=[link for link in robot.links if link.name in keep],
        joints=[j for j in robot.joints if j.name in joints],
        materials=robot.materials,
    )


_OPTIONS_BY_PATH: dict[Path, RobotSpec] = {}
"""The last spec loaded per URDF path, for callers that pass a path (see load_urdf_with_meshes)."""


def load_urdf_with_meshes(source: Path | RobotSpec):
    """A fresh ``yourdfpy.URDF`` with its visual scene (each ``ViserUrdf`` needs its own:
    ``update_cfg`` mutates it), cut to the subtree below the spec's base link.

    ``source`` is the :class:`RobotSpec` (preferred) or its URDF path, which then uses the base
    link and package folders of the spec last loaded for that path. Meshes pass the checks of
    :func:`resolve_mesh_path` and a trial load; if yourdfpy still fails on them, the robot is
    loaded without meshes, with a warning. ``DQFabrikError`` if the URDF itself is unusable.
    """
    import yourdfpy

    if isinstance(source, RobotSpec):
        spec = source
    else:
        path = Path(source).resolve()
        spec = _OPTIONS_BY_PATH.get(path, RobotSpec(path.stem, path))
    path = Path(spec.path)
    robot = load_urdf(path).robot  # checked: names, numbers, no cycles
    if spec.base_link is not None:
        robot = _subtree(robot, spec.base_link)
    else:
        roots = {link.name for link in robot.links} - {j.child for j in robot.joints}
        if len(roots) > 1:  # ViserUrdf draws one tree: the chain's (the loader names the roots)
            robot = _subtree(robot, dqfabrik.Chain.from_urdf(path).base_link)
    _name_meshes(robot)
    logger = logging.getLogger("yourdfpy")
    level = logger.level
    logger.setLevel(logging.CRITICAL)  # skipped meshes are reported by the handler above
    try:
        try:
            urdf = yourdfpy.URDF(
                robot=robot,
                build_scene_graph=True,
                load_meshes=True,
                build_collision_scene_graph=False,
                load_collision_meshes=False,
                filename_handler=_mesh_handler(path, robot, spec.packages),
            )
        except Exception as exc:  # a mesh that passed the trial load and still broke yourdfpy
            _warn_once(f"{path}: meshes not shown: {type(exc).__name__}: {exc}", (str(path), "*"))
            try:
                urdf = yourdfpy.URDF(robot=robot, build_scene_graph=True, load_meshes=False)
            except Exception as exc2:
                raise dqfabrik.DQFabrikError(
                    f"{path}: cannot build the robot's scene: {type(exc2).__name__}: {exc2}"
                ) from exc2
    finally:
        logger.setLevel(level)
    return _scrubbed(urdf, spec.meshes)


def _name_meshes(robot: object) -> None:
    """Name each mesh visual of the yourdfpy ``robot`` after its link: the scene's geometry
    (and so the page's scene nodes) would otherwise be named by the file, or by a name inside
    it (an ASCII STL's ``solid`` line may be a path of the machine it was made on)."""
    for link in robot.links:
        for i, visual in enumerate(link.visuals):
            if visual.geometry is not None and visual.geometry.mesh is not None:
                visual.name = f"{link.name}_mesh_{i}"


def _scrubbed(urdf, meshes: bool):
    """``urdf`` with no metadata on its visual geometry (trimesh keeps what a file says of
    itself there, a binary STL's 80-byte header for one, and writes it into every GLB it
    exports), and, unless ``meshes``, with :func:`without_meshes`."""
    scene = urdf.scene
    if scene is None:
        return urdf
    for mesh in scene.geometry.values():
        mesh.metadata.clear()
    if not meshes:
        without_meshes(scene)
    return urdf


class MeshBounds(trimesh.primitives.Box):
    """A mesh's bounding box drawn in its place (:func:`without_meshes`)."""


def mesh_geometry(scene: trimesh.Scene) -> list[str]:
    """The names of the geometry in ``scene`` read from mesh files, or standing in for one
    (:class:`MeshBounds`). yourdfpy builds a URDF's boxes, cylinders and spheres as trimesh
    primitives: what is not one came from a file."""
    return [
        name
        for name, mesh in scene.geometry.items()
        if isinstance(mesh, MeshBounds) or not isinstance(mesh, trimesh.primitives.Primitive)
    ]


def without_meshes(scene: trimesh.Scene) -> None:
    """Replace, in place, each mesh of ``scene`` read from a file by its bounding box in the
    mesh's own frame (a :class:`MeshBounds`, in the mesh's main colour): a primitive like a
    shipped robot's links, which says nothing of the mesh but where it ends."""
    for name in mesh_geometry(scene):
        mesh = scene.geometry[name]
        if isinstance(mesh, MeshBounds):
            continue
        lo, hi = np.asarray(mesh.bounds) if len(mesh.vertices) else np.zeros((2, 3))
        box = MeshBounds(
            extents=np.maximum(hi - lo, 1e-4),
            transform=trimesh.transformations.translation_matrix((lo + hi) / 2),
        )
        try:
            box.visual.face_colors = np.asarray(mesh.visual.main_color)
        except Exception:  # noqa: BLE001 - a visual without a colour: trimesh's grey
            pass
        scene.geometry[name] = box


def mesh_links(scene: trimesh.Scene | None) -> tuple[str, ...]:
    """The links of ``scene`` drawn from mesh files (or from their bounding boxes)."""
    if scene is None:
        return ()
    parents = scene.graph.transforms.parents
    return tuple(dict.fromkeys(parents[name] for name in mesh_geometry(scene)))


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
        try:
            merged = trimesh.util.concatenate(meshes) if len(meshes) > 1 else meshes[0]
            out[link] = simplify(merged, GHOST_MAX_FACES)
        except Exception as exc:  # degenerate geometry (qhull refuses it): no ghost mesh
            _log.warning(f"link '{link}': no ghost mesh: {type(exc).__name__}: {exc}")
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
        mesh_links: the links drawn from mesh files (as their bounding boxes when
            ``spec.meshes`` is False).
    """

    spec: RobotSpec
    chain: dqfabrik.Chain
    ghost_links: tuple[int, ...]
    ghost_meshes: tuple[tuple[np.ndarray, np.ndarray], ...]
    actuated_names: tuple[str, ...]
    cfg_index: np.ndarray
    cfg_rest: np.ndarray
    mesh_links: tuple[str, ...] = ()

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
    if spec.shipped and spec.tip_link is None and spec.base_link is None:
        chain = dqfabrik.robots.load(spec.label)
    else:
        chain = dqfabrik.Chain.from_urdf(
            spec.path, base_link=spec.base_link, tip_link=spec.tip_link
        )
    _OPTIONS_BY_PATH[Path(spec.path).resolve()] = spec
    urdf = load_urdf_with_meshes(spec)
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
        mesh_links=mesh_links(urdf.scene),
    )

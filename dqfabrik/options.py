"""The solver's options, in one place: what they mean, their units, ranges and presets.

:class:`Options` is frozen and validated when made, so a bad value fails at once with a
message that names it. ``solve`` and ``solve_batch`` take an ``Options`` and keyword
overrides of its fields. :data:`PAPER` is the paper's method (Algorithm 1 and 2, nothing
beyond it); :data:`DEFAULT` adds the two stages beyond the paper that make it converge on
real arms. The visualiser, the lesson files, the benchmark and the command line all speak
this vocabulary.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import math
import numbers
from dataclasses import dataclass

from .errors import DQFabrikError

__all__ = [
    "DEFAULT",
    "PAPER",
    "PRESETS",
    "CcdAim",
    "CcdOrder",
    "Field",
    "Method",
    "Options",
    "Stage",
]


class Method(str, enum.Enum):
    """The inverse kinematics methods."""

    FABRIK = "fabrik"  # Dual Quaternion FABRIK (the paper's Algorithm 1 and 2)
    CCD = "ccd"  # Dual Quaternion cyclic coordinate descent (the paper's baseline)
    DLS = "dls"  # damped least squares (Levenberg-Marquardt), the refine stage as a method
    PSEUDO_INVERSE = "pseudo-inverse"  # Newton-Raphson with the Jacobian's pseudo-inverse
    JACOBIAN_TRANSPOSE = "jacobian-transpose"  # gradient steps along J^T r

    @property
    def code(self) -> int:
        """The kernel's code of this method (its position in this enum)."""
        return list(Method).index(self)


class CcdOrder(str, enum.Enum):
    """The order of a CCD sweep."""

    TIP_FIRST = "tip-first"
    BASE_FIRST = "base-first"


class CcdAim(str, enum.Enum):
    """What each CCD joint aims."""

    LEAST_SQUARES = "least-squares"  # the tip's point (and frame points) at once
    CLASSIC = "classic"  # the joint-to-tip line; the wrist aims the tip frame's axes


class Stage(str, enum.Enum):
    """The stage a trace row records (``Trace.stage`` holds these values)."""

    START = "start"
    FORWARD = "forward"  # FABRIK stage 1 (eq. 20-27)
    BACKWARD = "backward"  # FABRIK stage 2 (eq. 28-31)
    ORIENTATION = "orientation"  # Algorithm 2 (eq. 34-38)
    FORWARD_POSE = "forward-pose"  # stage 1 carrying the target's frame (beyond the paper)
    BACKWARD_POSE = "backward-pose"  # stage 2 carrying it (beyond the paper)
    SWEEP = "sweep"  # a CCD sweep
    REFINE = "refine"  # a damped least-squares step (beyond the paper)
    RESTART = "restart"  # a new attempt's start
    STEP = "step"  # a Jacobian method's step

    @property
    def code(self) -> int:
        """The kernel's code of this stage (its position in this enum)."""
        return _STAGE_CODES[self]


_STAGE_CODES = {s: i for i, s in enumerate(Stage)}


@dataclass(frozen=True)
class Field:
    """What an option means to a person: a label, the unit it is shown in, and its range.

    ``scale`` converts the option's SI value to the unit shown (1000 for m shown in mm);
    ``low``/``high`` bound the value as shown."""

    label: str
    unit: str
    scale: float
    low: float
    high: float
    integer: bool = False

    def shown(self, si: float) -> float | int:
        """An SI value in the unit shown."""
        return int(si) if self.integer else si * self.scale

    def si(self, shown: float) -> float | int:
        """A value as shown, in SI units (checked: ``ValueError`` saying the range)."""
        tail = f" {self.unit}" if self.unit else ""
        if not math.isfinite(shown) or not self.low <= shown <= self.high:
            raise ValueError(f"must lie between {self.low:g} and {self.high:g}{tail}")
        if self.integer:
            if shown != int(shown):
                raise ValueError("must be a whole number")
            return int(shown)
        return shown / self.scale


FIELDS: dict[str, Field] = {
    "tol": Field("Tolerance", "mm", 1000.0, 1e-3, 100.0),
    "orientation_tol": Field("Orientation tolerance", "°", 180.0 / math.pi, 1e-3, 90.0),
    "max_iter": Field("Max iterations", "iterations", 1.0, 1, 2000, integer=True),
}
"""The numeric options as a person sees and types them (the visualiser's panel and its lesson
files): the unit shown, and the range accepted there. The library itself accepts any
positive tolerance, an orientation tolerance up to pi and a budget up to 2**62."""


@dataclass(frozen=True)
class Options:
    """How to solve (every field has a default; see :data:`PAPER` and :data:`DEFAULT`).

    Attributes:
        method: ``"fabrik"``, ``"ccd"``, or a Jacobian method: ``"dls"``,
            ``"pseudo-inverse"``, ``"jacobian-transpose"`` (:class:`Method`).
        orientation: control the orientation too, when the target has one.
        limits: keep every joint inside its limits.
        tol: position tolerance (m), > 0.
        orientation_tol: orientation tolerance (rad), in ``(0, pi]``.
        max_iter: iteration budget over all attempts (an integer >= 0).
        refine: beyond the paper: polish with damped least squares when FABRIK or CCD slows
            down or stalls (trace stage ``"refine"``); the Jacobian methods ignore it.
        fold_orientation: beyond the paper (FABRIK): carry the target frame through both
            stages (``"forward-pose"``, ``"backward-pose"``), every joint taking part, before
            Algorithm 2; False: the paper's position passes, grouped by direction of
            rotation, then Algorithm 2.
        ccd_order: CCD's sweep, ``"tip-first"`` or ``"base-first"`` (:class:`CcdOrder`).
        ccd_aim: CCD's aim, ``"least-squares"`` or ``"classic"`` (:class:`CcdAim`).
        seed: seeds the restarts (an integer >= 0); a target's restarts depend on it and
            on the target only.
    """

    method: str = "fabrik"
    orientation: bool = True
    limits: bool = True
    tol: float = 1e-3
    orientation_tol: float = 1e-3
    max_iter: int = 300
    refine: bool = True
    fold_orientation: bool = True
    ccd_order: str = "tip-first"
    ccd_aim: str = "least-squares"
    seed: int = 0

    def __post_init__(self) -> None:
        put = object.__setattr__
        put(self, "method", _choice("method", self.method, Method))
        put(self, "ccd_order", _choice("ccd_order", self.ccd_order, CcdOrder))
        put(self, "ccd_aim", _choice("ccd_aim", self.ccd_aim, CcdAim))
        for name in ("orientation", "limits", "refine", "fold_orientation"):
            put(self, name, _flag(name, getattr(self, name)))
        put(self, "tol", _positive("tol", self.tol))
        put(self, "orientation_tol", _positive("orientation_tol", self.orientation_tol, math.pi))
        put(self, "max_iter", _integer("max_iter", self.max_iter, 2**62))
        put(self, "seed", check_seed(self.seed))

    def replace(self, **changes: object) -> Options:
        """A copy with ``changes`` (checked like any new ``Options``)."""
        unknown = set(changes) - set(NAMES)
        if unknown:
            raise DQFabrikError(
                f"unknown option(s) {sorted(unknown)}; the options are {', '.join(NAMES)}"
            )
        return dataclasses.replace(self, **changes)

    def __hash__(self) -> int:
        # Computed once: a solve looks its options up by them on every call (the dataclass's
        # own hash would hash all eleven fields each time).
        h = self.__dict__.get("_hash")
        if h is None:
            h = self.__dict__["_hash"] = hash(tuple(getattr(self, n) for n in NAMES))
        return h

    def __getstate__(self) -> dict:
        # A string's hash differs between processes: a pickled copy computes its own.
        return {k: v for k, v in self.__dict__.items() if k != "_hash"}

    @functools.cached_property
    def solver_key(self) -> Options:
        """These options with ``seed`` 0: what the kernel's settings depend on (the seed is
        passed with each call). Its hash is computed once."""
        return self if self.seed == 0 else dataclasses.replace(self, seed=0)

    @property
    def paper(self) -> bool:
        """Whether this is the paper's method (no stage beyond the paper)."""
        return not self.refine and not self.fold_orientation

    def differences(self, other: Options) -> dict[str, tuple[object, object]]:
        """The fields where ``self`` and ``other`` differ: name -> (self's, other's)."""
        return {
            n: (getattr(self, n), getattr(other, n))
            for n in NAMES
            if getattr(self, n) != getattr(other, n)
        }

    def to_dict(self) -> dict[str, object]:
        """The options as plain JSON values."""
        return {n: getattr(self, n) for n in NAMES}

    @classmethod
    def from_dict(cls, data: dict[str, object]) -> Options:
        """Options from :meth:`to_dict`'s dict (missing fields take the defaults)."""
        if not isinstance(data, dict):
            raise DQFabrikError(f"options must be a mapping, got {type(data).__name__}")
        return cls().replace(**data)


NAMES = tuple(f.name for f in dataclasses.fields(Options))


def _choice(name: str, value: object, kind: type[enum.Enum]) -> str:
    values = [m.value for m in kind]
    if isinstance(value, str) and value in values:
        return str(kind(value).value)
    raise DQFabrikError(f"{name} must be one of {tuple(values)}, got {value!r}")


def _flag(name: str, value: object) -> bool:
    """A bool, or the integers 0 and 1 (numpy's too)."""
    if value is True or value is False:
        return value
    if isinstance(value, numbers.Integral) and value in (0, 1):
        return bool(value)
    if type(value).__name__ == "bool_":  # numpy's bool, without importing numpy here
        return bool(value)
    raise DQFabrikError(f"{name} must be True or False, got {value!r}")


def _positive(name: str, value: object, top: float = math.inf) -> float:
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
    ok = ok and type(value).__name__ != "bool_"
    if ok and math.isfinite(value) and 0 < value <= top:
        return float(value)
    bound = "a positive number" if top == math.inf else f"a number in (0, {top:.6g}]"
    raise DQFabrikError(f"{name} must be {bound}, got {value!r}")


def check_seed(value: object) -> int:
    """``value`` as a restart seed (an integer in [0, 2**64 - 1]), else a DQFabrikError."""
    return _integer("seed", value, 2**64 - 1)


def _integer(name: str, value: object, top: int) -> int:
    ok = isinstance(value, numbers.Integral) and not isinstance(value, bool)
    if not ok or type(value).__name__ == "bool_":
        raise DQFabrikError(f"{name} must be an integer, got {value!r}")
    if not 0 <= int(value) <= top:
        raise DQFabrikError(f"{name} must be an integer in [0, {top}], got {value!r}")
    return int(value)


DEFAULT = Options()
"""The library's default: the paper's method plus ``refine`` and ``fold_orientation``."""
PAPER = Options(refine=False, fold_orientation=False)
"""The paper's method as written (Algorithm 1 and 2, steps 1-8), nothing beyond it."""
PRESETS = {"paper": PAPER, "default": DEFAULT}

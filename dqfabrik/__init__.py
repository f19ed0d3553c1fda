"""dqfabrik: dual-quaternion FABRIK and CCD inverse kinematics for serial arms.

>>> import dqfabrik
>>> chain = dqfabrik.robots.load("puma560")
>>> res = dqfabrik.solve(chain, chain.fk(chain.default_q() + 0.3))
"""

from . import dq, robots
from .chain import Chain
from .errors import DQFabrikError
from .kernel import compile_status, warmup
from .options import DEFAULT, PAPER, Method, Options, Stage
from .points import point_fabrik
from .result import BatchResult, IKResult, Trace
from .solver import solve, solve_batch

__all__ = [
    "DEFAULT",
    "PAPER",
    "BatchResult",
    "Chain",
    "DQFabrikError",
    "IKResult",
    "Method",
    "Options",
    "Stage",
    "Trace",
    "compile_status",
    "dq",
    "point_fabrik",
    "robots",
    "solve",
    "solve_batch",
    "warmup",
]
__version__ = "0.1.0"

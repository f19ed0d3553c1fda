"""dqfabrik: dual-quaternion FABRIK and CCD inverse kinematics for serial arms.

>>> import dqfabrik
>>> chain = dqfabrik.robots.load("puma560")
>>> res = dqfabrik.solve(chain, chain.fk(chain.default_q() + 0.3))
"""

from . import dq, robots
from ._fast import warmup
from .chain import Chain
from .errors import DQFabrikError
from .result import BatchResult, IKResult, Trace
from .solver import solve, solve_batch

__all__ = [
    "BatchResult",
    "Chain",
    "DQFabrikError",
    "IKResult",
    "Trace",
    "dq",
    "robots",
    "solve",
    "solve_batch",
    "warmup",
]
__version__ = "0.1.0"

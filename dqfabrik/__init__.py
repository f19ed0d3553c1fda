"""dqfabrik: dual-quaternion FABRIK and CCD inverse kinematics for serial arms.

>>> import dqfabrik
>>> chain = dqfabrik.robots.load("puma560")
>>> res = dqfabrik.solve(chain, chain.fk(chain.default_q() + 0.3))
"""

from . import dq, robots
from .chain import Chain
from .errors import DQFabrikError

__all__ = ["Chain", "DQFabrikError", "dq", "robots"]
__version__ = "0.1.0"

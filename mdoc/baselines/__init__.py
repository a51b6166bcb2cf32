"""Baselines for MDOC with the same cost and sample budget: CEM, MPPI (JAX) and RRT* (OMPL).

``cem.plan`` / ``mppi.plan`` follow ``mdoc.planner.plan``'s contract (a jitted
batch, ``PlanResult`` with status codes); ``rrt_star`` needs the optional extra
``pip install "mdoc[rrt]"`` and imports OMPL only when called.
"""

from mdoc.baselines import cem, mppi, rrt_star
from mdoc.baselines.cem import CEMConfig
from mdoc.baselines.mppi import MPPIConfig
from mdoc.baselines.rrt_star import RRTStarConfig, RRTStarRuns

__all__ = ["CEMConfig", "MPPIConfig", "RRTStarConfig", "RRTStarRuns", "cem", "mppi", "rrt_star"]

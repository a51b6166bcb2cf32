"""Baselines for MDOC with the same cost and sample budget: CEM, MPPI (JAX) and RRT* (OMPL).

``cem.plan`` / ``mppi.plan`` follow ``mdoc.planner.plan``'s contract (a jitted
batch, ``PlanResult`` with status codes; both are a :class:`SamplingMethod`
batched by ``mdoc.planner.plan_with``); :func:`evaluate` rolls out and scores
candidates as they do. ``rrt_star`` needs the optional extra
``pip install "mdoc[rrt]"`` and imports OMPL only when called.
"""

from mdoc.baselines import cem, mppi, rrt_star
from mdoc.baselines._sampling import Rollouts, SamplingMethod, evaluate
from mdoc.baselines.cem import CEMConfig
from mdoc.baselines.mppi import MPPIConfig
from mdoc.baselines.rrt_star import RRTStarConfig, RRTStarRuns

__all__ = [
    "CEMConfig",
    "MPPIConfig",
    "RRTStarConfig",
    "RRTStarRuns",
    "Rollouts",
    "SamplingMethod",
    "cem",
    "evaluate",
    "mppi",
    "rrt_star",
]

"""gsj_env: narrow-space worlds in pybullet and Gymnasium environments whose dynamics are the closed-form
inverse kinematics of gsj_core (Lou et al., Appl. Sci. 2021, 11, 1277).

* :class:`Problem` (gsj_env.problem): one world, one chain, one target: the non-Gym API of the planners
  and the environments (place joints, clearance, evaluation, collision-query counter).
* :mod:`gsj_env.worlds`: procedural tunnels built around witnesses, the suites ``heldout``,
  ``heldout-hard``, ``paper``, user worlds (.obj / .urdf).
* :class:`Sim` (gsj_env.sim): the pybullet client.
* Environments, registered on import: ``gsj/TunnelReach-v0`` (:data:`REACH_ID`) and ``gsj/TunnelPath-v0``
  (:data:`PATH_ID`), also reachable as ``gym.make("gsj_env:gsj/TunnelReach-v0")``.
* The tolerances of the verdicts: :data:`COLLISION_TOL` (a link collides at or below it),
  :data:`POSITION_TOL` / :data:`APPROACH_TOL` (the target is met: ``Evaluation.target_met``),
  :data:`LIMIT_TOL` (the joint box); the observation layout's :data:`OBS_VERSION`.
* :class:`ArmSampler` (gsj_env.arms): a distribution of arms for training one policy on many (``arms=``).

docs/env.md documents the whole API.
"""

import gymnasium as _gym

import os as _os

from gsj_core.numba_cache import refresh_cache as _refresh_cache

_refresh_cache(_os.path.dirname(__file__))     # the mesh and box kernels' cache, as gsj_core's (gsj_core/numba_cache.py)

from . import worlds
from .arms import ArmSampler
from .observation import OBS_VERSION
from .problem import APPROACH_TOL, LIMIT_TOL, POSITION_TOL, ChainConstants, Evaluation, Placement, Placements, Problem, Tip
from .sim import COLLISION_TOL, Check, Sim

__all__ = ["ArmSampler", "Problem", "Tip", "Placement", "Placements", "Evaluation", "ChainConstants", "Sim", "Check", "worlds",
           "ENV_IDS", "REACH_ID", "PATH_ID", "OBS_VERSION", "COLLISION_TOL", "POSITION_TOL", "APPROACH_TOL",
           "LIMIT_TOL"]

#: the id of the reach environment (gsj_env.envs.tunnel_reach)
REACH_ID = "gsj/TunnelReach-v0"
#: the id of the path environment (gsj_env.envs.tunnel_path)
PATH_ID = "gsj/TunnelPath-v0"
#: the registered environment ids
ENV_IDS = (REACH_ID, PATH_ID)


def _register():
    entries = {REACH_ID: "gsj_env.envs.tunnel_reach:TunnelReachEnv", PATH_ID: "gsj_env.envs.tunnel_path:TunnelPathEnv"}
    for env_id, entry in entries.items():
        if env_id not in _gym.registry:
            _gym.register(id=env_id, entry_point=entry, disable_env_checker=False)


_register()

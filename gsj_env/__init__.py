"""gsj_env: narrow-space worlds in pybullet and Gymnasium environments whose dynamics are the closed-form
inverse kinematics of gsj_core (Lou et al., Appl. Sci. 2021, 11, 1277).

* :class:`Problem` (gsj_env.problem): one world, one chain, one target: the non-Gym API of the planners
  and the environments (place joints, clearance, evaluation, collision-query counter).
* :mod:`gsj_env.worlds`: procedural tunnels built around witnesses, the suites ``heldout``,
  ``heldout-hard``, ``paper``, user worlds (.obj / .urdf).
* :class:`Sim` (gsj_env.sim): the pybullet client.
* Environments, registered on import: ``gsj/TunnelReach-v0`` and ``gsj/TunnelPath-v0``, also reachable
  as ``gym.make("gsj_env:gsj/TunnelReach-v0")``.

docs/env.md documents the whole API.
"""

import gymnasium as _gym

from . import worlds
from .observation import OBS_VERSION
from .problem import ChainConstants, Evaluation, Placement, Placements, Problem
from .sim import Check, Sim

__all__ = ["Problem", "Placement", "Placements", "Evaluation", "ChainConstants", "Sim", "Check", "worlds", "ENV_IDS",
           "OBS_VERSION"]

#: the registered environment ids
ENV_IDS = ("gsj/TunnelReach-v0", "gsj/TunnelPath-v0")


def _register():
    entries = {"gsj/TunnelReach-v0": "gsj_env.envs.tunnel_reach:TunnelReachEnv",
               "gsj/TunnelPath-v0": "gsj_env.envs.tunnel_path:TunnelPathEnv"}
    for env_id, entry in entries.items():
        if env_id not in _gym.registry:
            _gym.register(id=env_id, entry_point=entry, disable_env_checker=False)


_register()

"""The Gymnasium environments: gsj/TunnelReach-v0 (tunnel_reach.py) and gsj/TunnelPath-v0 (tunnel_path.py)."""

from .tunnel_path import TunnelPathEnv
from .tunnel_reach import TunnelReachEnv

__all__ = ["TunnelReachEnv", "TunnelPathEnv"]

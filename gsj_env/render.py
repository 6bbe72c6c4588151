"""Pictures of worlds and arms (pybullet TinyRenderer, headless), e.g. a tunnel with its witness.

    .venv/bin/python -m gsj_env.render --out gsj_env/assets

writes the pictures docs/env.md shows: one world of each suite with its witness configuration.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

from gsj_core import Chain

from .sim import Sim
from .worlds.world import World

__all__ = ["world_image", "save_png"]


def world_image(world: World, joints=None, chain: Chain | None = None, size: tuple = (640, 400)) -> np.ndarray:
    """A picture of ``world`` (cut-away walls, obstacles red), the arm (orange capsules), the target
    (green) and the base (blue), from the TinyRenderer in a Sim of its own.

    Parameters
    ----------
    world : gsj_env.worlds.World
    joints : array_like, optional
        (n+1, 3) the arm (default the world's witness).
    chain : gsj_core.Chain, optional
        Default the world's, else the paper's arm.
    size : tuple of int
        (width, height) in pixels.

    Returns
    -------
    numpy.ndarray
        (height, width, 3) uint8.
    """
    chain = chain or world.chain or Chain.paper()
    sim = Sim(chain, visual=True)
    try:
        sim.load(world)
        J = world.witness if joints is None else np.asarray(joints, float)
        if J is not None:
            sim.pose_arm(J, np.asarray(world.target, float)[:3, 3])
        cam = world.camera or {}
        return sim.camera_image(cam.get("eye", (0, -8, 3)), cam.get("look_at", (0, 0, 2.5)),
                                cam.get("up", (0, 0, 1)), int(size[0]), int(size[1]))
    finally:
        sim.close()


def save_png(image: np.ndarray, path: str) -> None:
    """Write an RGB uint8 image as PNG (matplotlib's writer; no extra dependency).

    Parameters
    ----------
    image : numpy.ndarray
        (height, width, 3) uint8.
    path : str
    """
    import matplotlib.image as mpimg
    mpimg.imsave(path, np.ascontiguousarray(image))


def main(argv: list | None = None) -> None:
    """``python -m gsj_env.render [--out DIR]``: the pictures of gsj_env/assets (one world per suite)."""
    from . import worlds as W
    ap = argparse.ArgumentParser(description="write pictures of one world of each suite with its witness")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "assets"))
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    for name, world in (("heldout", W.suite("heldout")[3]), ("heldout-hard", W.suite("heldout-hard")[3]),
                        ("paper", W.suite("paper")[0])):
        path = os.path.join(args.out, f"world_{name}.png")
        save_png(world_image(world), path)
        print(path, world.name, {k: round(v, 4) if isinstance(v, float) else v for k, v in world.difficulty.items()})


if __name__ == "__main__":
    main()

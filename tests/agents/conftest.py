"""Fixtures of the agents tests: the command-line error check and the hand-made pipe world.

The pipe: a witness configuration of the paper's arm (joint angles inside the box), a tube of radius
0.45 around the polyline of its joint centres (links have radius 0.2), written as a .obj by hand.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from gsj_core import Chain, forward, joint_centres

from agents.cli import main

#: the witness of the pipe: joint angles (rad) well inside the paper's +/-25 deg box
WITNESS_BETA = np.deg2rad([8.0, -6.0, 10.0, 7.0, -5.0])
WITNESS_GAMMA = np.deg2rad([5.0, 9.0, -4.0, 6.0, 8.0])
PIPE_RADIUS = 0.45


def witness_joints(chain=None):
    """Joint centres (n+1, 3) of the pipe's witness configuration."""
    chain = chain or Chain.paper()
    return joint_centres(chain, WITNESS_BETA, WITNESS_GAMMA)


def pipe_obj(path, centres, radius=PIPE_RADIUS, segments=20, before=0.6, after=0.6, rings_per_link=4):
    """Write a tube (triangle mesh, open ends) of ``radius`` around the polyline ``centres`` to ``path``.

    The polyline is extended by ``before`` below its first point and ``after`` beyond its last, and
    sampled ``rings_per_link`` times per segment; each ring lies in the plane normal to the local
    (averaged) tangent, with a frame transported along the curve so that the tube does not twist."""
    P = np.asarray(centres, float)
    t0 = (P[1] - P[0]) / np.linalg.norm(P[1] - P[0])
    t1 = (P[-1] - P[-2]) / np.linalg.norm(P[-1] - P[-2])
    P = np.vstack([P[0] - before * t0, P, P[-1] + after * t1])
    pts = []
    for a, b in zip(P[:-1], P[1:]):
        for s in np.linspace(0.0, 1.0, rings_per_link, endpoint=False):
            pts.append(a + s * (b - a))
    pts.append(P[-1])
    pts = np.array(pts)
    tang = np.gradient(pts, axis=0)
    tang /= np.linalg.norm(tang, axis=1, keepdims=True)
    ref = np.array([1.0, 0.0, 0.0]) if abs(tang[0, 0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = ref - np.dot(ref, tang[0]) * tang[0]
    u /= np.linalg.norm(u)
    verts, faces = [], []
    ang = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    for k, (c, t) in enumerate(zip(pts, tang)):
        u = u - np.dot(u, t) * t
        u /= np.linalg.norm(u)
        v = np.cross(t, u)
        for a in ang:
            verts.append(c + radius * (np.cos(a) * u + np.sin(a) * v))
        if k:
            r0, r1 = (k - 1) * segments, k * segments
            for j in range(segments):
                j2 = (j + 1) % segments
                faces.append((r0 + j, r0 + j2, r1 + j2))
                faces.append((r0 + j, r1 + j2, r1 + j))
    with open(path, "w") as fh:
        fh.write("# pipe around a witness of the paper's arm\n")
        for x in verts:
            fh.write(f"v {x[0]:.6f} {x[1]:.6f} {x[2]:.6f}\n")
        for f in faces:
            fh.write(f"f {f[0] + 1} {f[1] + 1} {f[2] + 1}\n")
    return path


def pipe_target(chain=None):
    """Tip position and approach vector (6 numbers) of the witness."""
    chain = chain or Chain.paper()
    tip = forward(chain, WITNESS_BETA, WITNESS_GAMMA)[-1]
    return [float(v) for v in np.concatenate([tip[:3, 3], tip[:3, 2]])]



def _assert_one_line_error(capsys, argv, *words):
    """`gsj argv` fails with a non-zero exit and exactly one line on stderr (no traceback) that contains
    every word of ``words``; returns that line."""
    code = main(argv)
    err = capsys.readouterr().err
    assert code != 0
    assert "Traceback" not in err
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


@pytest.fixture
def bad(capsys):
    """``bad(argv, *words)``: `gsj argv` fails with one line on stderr containing every word; returns it."""
    return lambda argv, *words: _assert_one_line_error(capsys, argv, *words)


@pytest.fixture(scope="session")
def pipe_kit():
    """The pipe's helpers: ``joints(chain=None)``, ``obj(path, centres, ...)``, ``target(chain=None)``."""
    return SimpleNamespace(joints=witness_joints, obj=pipe_obj, target=pipe_target, radius=PIPE_RADIUS)


def _ray_module():
    """Ray, or a skip without it (the ``[ray]`` extra) unless ``GSJ_REQUIRE_RAY=1`` (CI: ``.ci/run``), where a
    missing Ray fails."""
    import os

    if os.environ.get("GSJ_REQUIRE_RAY") == "1":
        import ray
        return ray
    return pytest.importorskip("ray", reason="the [ray] extra is not installed")


def _start_local_ray(ray):
    ray.init(num_cpus=2, include_dashboard=False, logging_level="ERROR", log_to_driver=False)


@pytest.fixture(scope="session")
def _ray_of_the_session():
    """Shuts down, at the end of the session, the Ray the tests started."""
    ray = _ray_module()
    state = {"started": False}
    yield ray, state
    if state["started"] and ray.is_initialized():
        ray.shutdown()


@pytest.fixture
def local_ray(_ray_of_the_session):
    """One local Ray (2 CPUs) shared by the tests of a session (a start costs seconds): started at the first
    test that asks for it, and again after a test that needed this process without Ray (``no_ray``)."""
    ray, state = _ray_of_the_session
    if not ray.is_initialized():
        _start_local_ray(ray)
        state["started"] = True
    return ray


@pytest.fixture
def no_ray():
    """This process without a running Ray, for a test that forks: gRPC's threads do not survive ``fork``
    (a forked child of a Ray driver left the parent's next Ray call hanging). A running Ray is shut down here
    and started again by the next test that asks for ``local_ray``."""
    import sys

    ray = sys.modules.get("ray")
    if ray is not None and ray.is_initialized():
        ray.shutdown()
    yield


@pytest.fixture(scope="session")
def path_model(tmp_path_factory):
    """A tiny gsj/TunnelPath-v0 PPO model (256 steps, 16-unit layers; its EvalCallback on 2 validation
    paths with max_joint_step): the path of its model.zip (model.json and model.npz beside it)."""
    from agents import train as T

    out = tmp_path_factory.mktemp("pathmodel") / "run"
    hp = {"n_envs": 1, "n_steps": 128, "batch_size": 64, "n_epochs": 1,
          "policy_kwargs": "dict(net_arch=dict(pi=[16], vf=[16]))"}
    res = T.train(T.TrainSettings(env_id="gsj/TunnelPath-v0", timesteps=256, seed=0, out=str(out), hyperparams=hp,
                                  eval_freq=128, eval_episodes=2, eval_env_kwargs={"max_joint_step": 0.0873},
                                  tensorboard=False, progress=False))
    return res.model_path

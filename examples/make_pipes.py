"""Write the example user worlds for the bring-your-own-arm section of the README: pipes (open triangle
meshes) swept around a witness configuration of an arm, and a suite file per arm.

    .venv/bin/python examples/make_pipes.py          # rewrites examples/worlds/ (deterministic)

For each arm file of ``ARMS`` and each k < ``PIPES``: joint angles drawn from ``default_rng([n, k])``
inside ``ANGLE_FRACTION`` of the arm's joint box, their joint centres (``gsj_core.joint_centres``,
Eq. 1-3), and a tube of radius ``link_radius + CLEARANCE`` around that polyline, written as
``pipe<n>_<k>.obj``; the target is the witness's tip position and approach vector. ``pipes<n>.json``
lists them with the arm file (``"arm"``), so that

    gsj evaluate --suite examples/worlds/pipes8.json --methods greedy,oracle

solves them for that arm. The witness proves each target solvable; the planners do not see it.
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from gsj_core import Chain, forward, joint_centres  # noqa: E402

#: arm files (relative to examples/) and how many pipes each
ARMS = ("arms/snake8.json", "arms/snake12.json")
PIPES = 4
#: the witness's joint angles lie within this fraction of the joint box
ANGLE_FRACTION = 0.6
#: the tube's radius beyond the link radius (the witness's clearance, less the polygon's flats)
CLEARANCE = 0.1
#: sides of the tube's cross-section, rings per link
SEGMENTS, RINGS_PER_LINK = 20, 4


def witness(chain: Chain, k: int) -> tuple:
    """Joint angles (beta, gamma), each (n,), of pipe ``k``: uniform within ANGLE_FRACTION of the box."""
    rng = np.random.default_rng([chain.n, k])
    u = rng.uniform(-1.0, 1.0, (2, chain.n)) * ANGLE_FRACTION
    beta = np.where(u[0] >= 0, u[0] * chain.beta_hi, -u[0] * chain.beta_lo)
    gamma = np.where(u[1] >= 0, u[1] * chain.gamma_hi, -u[1] * chain.gamma_lo)
    return beta, gamma


def tube_obj(centres: np.ndarray, radius: float, before: float = 0.6, after: float = 0.6) -> str:
    """The .obj text of a tube of ``radius`` around the polyline ``centres`` (open ends), the polyline
    extended by ``before`` / ``after`` at its ends; rings normal to the local tangent, their frame
    transported along the curve (no twist)."""
    P = np.asarray(centres, float)
    t0 = (P[1] - P[0]) / np.linalg.norm(P[1] - P[0])
    t1 = (P[-1] - P[-2]) / np.linalg.norm(P[-1] - P[-2])
    P = np.vstack([P[0] - before * t0, P, P[-1] + after * t1])
    s = np.linspace(0.0, 1.0, RINGS_PER_LINK, endpoint=False)
    pts = np.concatenate([(a + s[:, None] * (b - a)) for a, b in zip(P[:-1], P[1:])] + [P[-1:]])
    tang = np.gradient(pts, axis=0)
    tang /= np.linalg.norm(tang, axis=1, keepdims=True)
    ref = np.array([1.0, 0.0, 0.0]) if abs(tang[0, 0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = ref - np.dot(ref, tang[0]) * tang[0]
    ang = np.linspace(0, 2 * np.pi, SEGMENTS, endpoint=False)
    verts, faces = [], []
    for k, (c, t) in enumerate(zip(pts, tang)):
        u = u - np.dot(u, t) * t
        u /= np.linalg.norm(u)
        v = np.cross(t, u)
        verts.extend(c + radius * (np.cos(a) * u + np.sin(a) * v) for a in ang)
        if k:
            r0, r1 = (k - 1) * SEGMENTS, k * SEGMENTS
            for j in range(SEGMENTS):
                j2 = (j + 1) % SEGMENTS
                faces += [(r0 + j, r0 + j2, r1 + j2), (r0 + j, r1 + j2, r1 + j)]
    lines = ["# a pipe around a witness configuration (examples/make_pipes.py)"]
    lines += [f"v {x[0]:.6f} {x[1]:.6f} {x[2]:.6f}" for x in verts]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    return "\n".join(lines) + "\n"


def pipes(arm_file: str) -> tuple:
    """The files of one arm: {file name: text} of its pipes and its suite (paths relative to examples/)."""
    chain = Chain.from_file(os.path.join(HERE, arm_file))
    files, worlds = {}, []
    for k in range(PIPES):
        beta, gamma = witness(chain, k)
        tip = forward(chain, beta, gamma)[-1]
        name = f"pipe{chain.n}_{k}.obj"
        files[name] = tube_obj(joint_centres(chain, beta, gamma), chain.link_radius + CLEARANCE)
        target = np.concatenate([tip[:3, 3], tip[:3, 2]])
        worlds.append({"world": name, "target": [round(float(x), 6) for x in target], "name": f"pipe{chain.n}_{k}"})
    head = json.dumps({"name": f"pipes{chain.n}", "arm": os.path.join("..", arm_file)})[:-1]
    files[f"pipes{chain.n}.json"] = (head + ',\n "worlds": [\n  ' + ",\n  ".join(json.dumps(w) for w in worlds)
                                     + "\n ]}\n")
    return files


def main() -> int:
    out = os.path.join(HERE, "worlds")
    os.makedirs(out, exist_ok=True)
    for arm_file in ARMS:
        for name, text in pipes(arm_file).items():
            with open(os.path.join(out, name), "w", encoding="utf-8") as fh:
                fh.write(text)
            print(f"wrote examples/worlds/{name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""gsj_env.box_walk: the compiled walk gives the Problem's own numbers (observations, joints, checks,
counts) to the bit, and exists only where the walls are boxes alone."""

import numpy as np
import pytest

from gsj_core import Chain, angles_from_joints
from gsj_env import Problem
from gsj_env.box_walk import COLLIDES, OUTSIDE_BOX, PLACED, BoxWalk
from gsj_env.observation import LAYOUTS, layout
from gsj_env.sim import COLLISION_TOL
from gsj_env.worlds import generate

ARMS = {"paper": None,
        "n8": Chain.from_dict({"n": 8, "length": 1.0, "twist_deg": 9, "limit_deg": 25, "link_radius": 0.2}),
        "tapered": Chain.from_dict({"n": 7, "lengths": [1.0, 0.95, 0.9, 0.8, 0.75, 0.7, 0.6], "twist_deg": 12,
                                    "limit_deg": 30, "link_radius": 0.15})}


def _expected(problem, spec, section, J, action, collide):
    """What BoxWalk.step must give, from the Problem's calls: (status, J, obs, queries)."""
    joint = problem.place(section, J, action).joint
    J2 = problem.with_joint(J, section, joint)
    if section == 1 and not problem.chain.within_limits(*angles_from_joints(problem.chain, J2)):
        return OUTSIDE_BOX, J2, None, 0
    queries = 0
    if collide:
        links = [(joint, J2[section + 1])] + ([(np.zeros(3), joint)] if section == 1 else [])
        clearances = [problem.link_clearance(a, b) for a, b in links]
        queries = len(links)
        if min(clearances) <= COLLISION_TOL:
            return COLLIDES, J2, None, queries
    obs = problem.observe(section - 1, J2, spec) if section > 1 else None
    return PLACED, J2, obs, queries


@pytest.mark.parametrize("arm", sorted(ARMS))
@pytest.mark.parametrize("version", sorted(LAYOUTS))
def test_walk_matches_the_problem(arm, version):
    """Along random walks (random actions, explicit seed) on held-out worlds of three arms, in both layouts,
    with and without the link checks: each observation equals Problem.observe's to the bit, each joint
    Problem.place's, each outcome the joint box's and the links' clearance test's, and the walk counts the
    queries and rays the Problem's calls count."""
    chain = ARMS[arm]
    rng = np.random.default_rng(7)
    seen = {PLACED: 0, OUTSIDE_BOX: 0, COLLIDES: 0}
    for index in range(6):
        world = generate("train", index, "heldout", chain)
        with Problem(world, chain) as problem:
            spec = layout(version, problem.consts)
            walk = BoxWalk.of(problem, spec)
            assert walk is not None
            for episode in range(8):
                collide = episode % 2 == 0
                J = problem.start()
                r0 = problem.ray_count
                obs, ok, row = walk.observe(problem.sections[0], J)
                assert problem.ray_count - r0 == spec.n_rays
                np.testing.assert_array_equal(obs, problem.observe(problem.sections[0], J, spec))
                for section in problem.sections:
                    assert ok == problem.interval(section, J).ok
                    if not ok:
                        break
                    action = rng.uniform(-1.2, 1.2, 3)          # some outside [-1, 1]: clipped alike
                    q0, r0 = problem.query_count, problem.ray_count
                    status_w, Jw, obs, ok, row = walk.step(section, J, row, action, collide=collide, box=True)
                    q1, r1 = problem.query_count, problem.ray_count
                    status, J2, want, queries = _expected(problem, spec, section, J, action, collide)
                    assert status_w == status and q1 - q0 == queries
                    np.testing.assert_array_equal(Jw, J2)
                    seen[status] += 1
                    if status != PLACED or section == 1:
                        assert obs is None and r1 == r0
                        break
                    assert r1 - r0 == spec.n_rays
                    np.testing.assert_array_equal(obs, want)
                    J = J2
    assert seen[PLACED] > 50 and seen[COLLIDES] > 0 and seen[OUTSIDE_BOX] > 0, seen


def test_only_box_worlds_have_a_walk(tmp_path):
    """BoxWalk.of is None for a mesh world (the same walls as triangles) and a URDF world (their queries
    are not the boxes' kernels), and a walk for the procedural world itself."""
    from gsj_core import forward
    from gsj_env.worlds import World, load_world

    chain = Chain.paper()
    urdf = tmp_path / "walls.urdf"
    urdf.write_text('<?xml version="1.0"?><robot name="w"><link name="b"><collision><origin xyz="0.6 0 2.5"/>'
                    '<geometry><box size="0.2 2 6"/></geometry></collision></link></robot>')
    boxes = generate("train", 0, "heldout")
    worlds = {"urdf": load_world(urdf, forward(chain, np.zeros(5), np.zeros(5))[-1], chain), "boxes": boxes,
              "mesh": World("mesh", boxes.target, meshes=(boxes.triangles(),))}
    for kind, world in worlds.items():
        with Problem(world, chain) as problem:
            walk = BoxWalk.of(problem, layout(1, problem.consts))
            assert (walk is not None) == (kind == "boxes"), kind

"""URDF export (gsj_core.urdf): read back by an independent parser here, by pybullet and by Robotics Toolbox,
the frames equal gsj_core.forward (Eq. 1-3) and the limits the chain's."""

import os
import xml.etree.ElementTree as ET

import numpy as np
import pybullet as pb
import pytest

from gsj_core import Chain, forward, joint_centres
from gsj_core.urdf import capsule_inertia, chain_to_urdf, urdf_frame_names, urdf_joint_names, write_urdf

EPS32 = float(np.finfo(np.float32).eps)


def random_chain(n, seed):
    """A mixed arm: lengths 0.3-2, twists +/-60 deg, asymmetric limits, any radius."""
    rng = np.random.default_rng(seed)
    return Chain(n, rng.uniform(0.3, 2.0, n), rng.uniform(-1.0, 1.0, n), -rng.uniform(0.05, 1.2, n),
                 rng.uniform(0.05, 1.2, n), -rng.uniform(0.05, 1.2, n), rng.uniform(0.05, 1.2, n),
                 float(rng.uniform(0.05, 0.4)))


ARMS = [pytest.param(Chain.paper(), id="paper"), pytest.param(Chain.uniform(8), id="uniform8"),
        pytest.param(Chain.uniform(12, length=0.7, limit=np.deg2rad(30), link_radius=0.1), id="uniform12")]
ARMS += [pytest.param(random_chain(n, seed), id=f"mixed{n}-{seed}") for n in (5, 8, 12) for seed in (1, 2)]
ARMS += [pytest.param(random_chain(3, 7), id="mixed3"), pytest.param(random_chain(16, 8), id="mixed16")]


def random_angles(chain, seed, k=6):
    rng = np.random.default_rng(seed)
    beta = rng.uniform(chain.beta_lo, chain.beta_hi, (k, chain.n))
    gamma = rng.uniform(chain.gamma_lo, chain.gamma_hi, (k, chain.n))
    beta[0] = gamma[0] = 0.0
    beta[1], gamma[1] = chain.beta_lo, chain.gamma_hi         # the corners of the box
    return beta, gamma


# ------------------------------------------------------------- an independent reader of the URDF
def _rot(axis, angle):
    """Rotation about a unit axis (Rodrigues)."""
    k = np.asarray(axis, float)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx


def _origin(el):
    """URDF <origin>: T = Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll)."""
    xyz = [float(v) for v in el.get("xyz").split()]
    r, p, y = (float(v) for v in el.get("rpy").split())
    t = np.eye(4)
    t[:3, :3] = _rot([0, 0, 1], y) @ _rot([0, 1, 0], p) @ _rot([1, 0, 0], r)
    t[:3, 3] = xyz
    return t


def urdf_frames(text, q):
    """World frame of every link of a URDF chain for joint values q (a dict joint name -> angle)."""
    root = ET.fromstring(text)
    joints = {j.find("child").get("link"): j for j in root.findall("joint")}
    links = [l.get("name") for l in root.findall("link")]
    frames = {}

    def frame(link):
        if link not in frames:
            if link not in joints:
                frames[link] = np.eye(4)
            else:
                j = joints[link]
                t = frame(j.find("parent").get("link")) @ _origin(j.find("origin"))
                if j.get("type") == "revolute":
                    m = np.eye(4)
                    m[:3, :3] = _rot([float(v) for v in j.find("axis").get("xyz").split()], q[j.get("name")])
                    t = t @ m
                frames[link] = t
        return frames[link]

    return {l: frame(l) for l in links}


def as_joint_values(chain, beta, gamma):
    return dict(zip(urdf_joint_names(chain), np.stack([beta, gamma], axis=-1).ravel()))


@pytest.mark.parametrize("chain", ARMS)
def test_urdf_frames_equal_forward_at_full_precision(chain):
    text = chain_to_urdf(chain)
    beta, gamma = random_angles(chain, 11)
    want = forward(chain, beta, gamma)
    for b, g, w in zip(beta, gamma, want):
        got = urdf_frames(text, as_joint_values(chain, b, g))
        for i, name in enumerate(urdf_frame_names(chain)):
            np.testing.assert_allclose(got[name], w[i], rtol=0, atol=1e-12 * max(1.0, chain.reach), err_msg=name)
        np.testing.assert_array_equal(got["tool"], got[f"frame{chain.n}"])
        # the link body sits at O_{i-1} with z along the link
        for i in range(1, chain.n + 1):
            np.testing.assert_allclose(got[f"link{i}"][:3, 3], w[i - 1, :3, 3], atol=1e-12 * max(1.0, chain.reach))
            np.testing.assert_allclose(got[f"link{i}"][:3, 2], w[i, :3, 2], atol=1e-12)


def test_urdf_numbers_are_written_to_full_precision():
    chain = random_chain(6, 3)
    root = ET.fromstring(chain_to_urdf(chain, name="arm6"))
    assert root.get("name") == "arm6"
    ends = {j.get("name"): j for j in root.findall("joint")}
    for i in range(1, chain.n + 1):
        o = ends[f"link{i}_end"].find("origin")
        assert float(o.get("xyz").split()[2]) == chain.lengths[i - 1]
        assert float(o.get("rpy").split()[2]) == chain.twists[i - 1]
        for angle, lo, hi in (("beta", chain.beta_lo, chain.beta_hi), ("gamma", chain.gamma_lo, chain.gamma_hi)):
            lim = ends[f"uj{i}_{angle}"].find("limit")
            assert float(lim.get("lower")) == lo[i - 1] and float(lim.get("upper")) == hi[i - 1]
        link = next(l for l in root.findall("link") if l.get("name") == f"link{i}")
        for tag in ("collision", "visual"):
            geoms = [e.find("geometry")[0] for e in link.findall(tag)]
            assert [g.tag for g in geoms] == ["cylinder", "sphere", "sphere"]
            assert all(float(g.get("radius")) == chain.link_radius for g in geoms)
            assert float(geoms[0].get("length")) == chain.lengths[i - 1]
            zs = [float(e.find("origin").get("xyz").split()[2]) for e in link.findall(tag)]
            assert zs == [chain.lengths[i - 1] / 2, 0.0, chain.lengths[i - 1]]


# ------------------------------------------------------------- pybullet
@pytest.fixture(scope="module")
def client():
    cid = pb.connect(pb.DIRECT)
    yield cid
    pb.disconnect(cid)


def load_in_pybullet(chain, path, cid, flags=0):
    body = pb.loadURDF(str(path), useFixedBase=True, flags=flags, physicsClientId=cid)
    info = [pb.getJointInfo(body, j, physicsClientId=cid) for j in range(pb.getNumJoints(body, physicsClientId=cid))]
    joints = {i[1].decode(): i for i in info}
    links = {i[12].decode(): i[0] for i in info}
    return body, joints, links


@pytest.mark.parametrize("chain", ARMS)
def test_pybullet_frames_equal_forward(chain, client, tmp_path):
    """pybullet reports link frames in single precision (getLinkState's numbers are float32 values), so the
    tolerance is a few float32 roundings of the reach; the full-precision check is the one above."""
    body, joints, links = load_in_pybullet(chain, write_urdf(chain, tmp_path / "arm.urdf"), client)
    revolute = [name for name, i in joints.items() if i[2] == pb.JOINT_REVOLUTE]
    assert revolute == urdf_joint_names(chain)
    for k, name in enumerate(revolute):
        axis = [0.0, 1.0, 0.0] if name.endswith("_beta") else [1.0, 0.0, 0.0]
        assert list(joints[name][13]) == axis
        limits = (chain.beta_lo, chain.beta_hi) if name.endswith("_beta") else (chain.gamma_lo, chain.gamma_hi)
        assert (joints[name][8], joints[name][9]) == (limits[0][k // 2], limits[1][k // 2])   # exact
    beta, gamma = random_angles(chain, 5)
    want = forward(chain, beta, gamma)
    centres = joint_centres(chain, beta, gamma)
    tol = 16 * EPS32 * max(1.0, chain.reach)
    for b, g, w, o in zip(beta, gamma, want, centres):
        for name, value in as_joint_values(chain, b, g).items():
            pb.resetJointState(body, joints[name][0], value, physicsClientId=client)
        for i, name in enumerate(urdf_frame_names(chain)[1:] + ["tool"], start=1):
            st = pb.getLinkState(body, links[name], computeForwardKinematics=True, physicsClientId=client)
            rot = np.array(pb.getMatrixFromQuaternion(st[5])).reshape(3, 3)
            i = min(i, chain.n)
            np.testing.assert_allclose(st[4], o[i], rtol=0, atol=tol, err_msg=name)
            np.testing.assert_allclose(rot, w[i, :3, :3], rtol=0, atol=16 * EPS32, err_msg=name)
    pb.removeBody(body, physicsClientId=client)


def test_pybullet_collision_geometry_is_the_capsule(client, tmp_path):
    """With URDF_USE_IMPLICIT_CYLINDER (without it pybullet turns a URDF cylinder into a convex mesh)."""
    chain = random_chain(5, 4)
    body, joints, links = load_in_pybullet(chain, write_urdf(chain, tmp_path / "arm.urdf"), client,
                                           flags=pb.URDF_USE_IMPLICIT_CYLINDER)
    for i in range(1, chain.n + 1):
        shapes = pb.getCollisionShapeData(body, links[f"link{i}"], physicsClientId=client)
        kinds = sorted(s[2] for s in shapes)
        assert kinds == sorted([pb.GEOM_CYLINDER, pb.GEOM_SPHERE, pb.GEOM_SPHERE])
        for s in shapes:
            if s[2] == pb.GEOM_CYLINDER:
                np.testing.assert_allclose(s[3][:2], [chain.lengths[i - 1], chain.link_radius], rtol=1e-6)
            else:
                np.testing.assert_allclose(s[3][0], chain.link_radius, rtol=1e-6)
    # a probe ball just outside the capsule's side at mid link touches nothing; just inside, it does
    zero = np.zeros(chain.n)
    for name, info in joints.items():
        pb.resetJointState(body, info[0], 0.0, physicsClientId=client)
    w = forward(chain, zero, zero)
    mid = (w[1, :3, 3] + w[2, :3, 3]) / 2
    side = w[2, :3, 0]                       # x of frame 2 is normal to link 2
    probe = pb.createCollisionShape(pb.GEOM_SPHERE, radius=0.01, physicsClientId=client)
    for gap, touches in ((0.02, False), (-0.02, True)):
        ball = pb.createMultiBody(0, probe, basePosition=(mid + (chain.link_radius + 0.01 + gap) * side).tolist(),
                                  physicsClientId=client)
        pts = pb.getClosestPoints(ball, body, 0.0, linkIndexB=links["link2"], physicsClientId=client)
        assert (len(pts) > 0) == touches, gap
        pb.removeBody(ball, physicsClientId=client)
    pb.removeBody(body, physicsClientId=client)


# ------------------------------------------------------------- Robotics Toolbox (optional extra [peers])
def test_robotics_toolbox_fkine_equals_forward(tmp_path):
    if os.environ.get("GSJ_REQUIRE_PEERS") == "1":        # CI (.ci/run) installs the extra: a missing one fails
        import roboticstoolbox as rtb
    else:
        rtb = pytest.importorskip("roboticstoolbox", reason="roboticstoolbox-python is not installed (optional "
                                                           "extra [peers]): the URDF is not checked in Robotics Toolbox")
    from roboticstoolbox.models.URDF.URDFRobot import URDF_read
    for chain in (Chain.paper(), random_chain(8, 1), random_chain(12, 2)):
        links, name, _ = URDF_read(write_urdf(chain, tmp_path / f"arm{chain.n}.urdf"))
        robot = rtb.Robot(links, name=name)
        assert robot.n == 2 * chain.n
        np.testing.assert_array_equal(robot.qlim[0], np.stack([chain.beta_lo, chain.gamma_lo], axis=1).ravel())
        np.testing.assert_array_equal(robot.qlim[1], np.stack([chain.beta_hi, chain.gamma_hi], axis=1).ravel())
        beta, gamma = random_angles(chain, 3)
        want = forward(chain, beta, gamma)
        for b, g, w in zip(beta, gamma, want):
            q = np.stack([b, g], axis=1).ravel()
            np.testing.assert_allclose(robot.fkine(q, end="tool").A, w[-1], atol=1e-12 * chain.reach)
            for i in range(1, chain.n):
                np.testing.assert_allclose(robot.fkine(q, end=f"frame{i}").A, w[i], atol=1e-12 * chain.reach)


# ------------------------------------------------------------- inertia and errors
def test_capsule_inertia_limits_and_monte_carlo():
    r = 0.3
    m, ixx, izz = capsule_inertia(r, 0.0, 2.0)                   # a ball
    np.testing.assert_allclose(m, 2.0 * 4 / 3 * np.pi * r ** 3, rtol=1e-15)
    np.testing.assert_allclose([ixx, izz], [0.4 * m * r * r] * 2, rtol=1e-15)
    m, ixx, izz = capsule_inertia(1e-4, 2.0)                       # a thin rod
    np.testing.assert_allclose(ixx, m * 4.0 / 12.0, rtol=1e-3)
    # a fat capsule against sampled points (seeded)
    r, h = 0.4, 1.0
    rng = np.random.default_rng(0)
    p = rng.uniform([-r, -r, -h / 2 - r], [r, r, h / 2 + r], (2_000_000, 3))
    zc = np.clip(p[:, 2], -h / 2, h / 2)
    inside = p[:, 0] ** 2 + p[:, 1] ** 2 + (p[:, 2] - zc) ** 2 <= r * r
    vol_box = (2 * r) ** 2 * (h + 2 * r)
    q = p[inside]
    m_mc = inside.mean() * vol_box
    ixx_mc = np.mean((q[:, 1] ** 2 + q[:, 2] ** 2)) * m_mc
    izz_mc = np.mean((q[:, 0] ** 2 + q[:, 1] ** 2)) * m_mc
    m, ixx, izz = capsule_inertia(r, h)
    np.testing.assert_allclose([m, ixx, izz], [m_mc, ixx_mc, izz_mc], rtol=5e-3)


@pytest.mark.parametrize("kwargs, word", [
    (dict(name="1arm"), "name"), (dict(name="my arm"), "name"), (dict(name=""), "name"), (dict(name=5), "name"),
    (dict(effort=0.0), "effort"), (dict(velocity=float("nan")), "velocity"), (dict(density=-1.0), "density"),
])
def test_bad_urdf_arguments(kwargs, word):
    with pytest.raises(ValueError, match=word):
        chain_to_urdf(Chain.paper(), **kwargs)


def test_bad_chain_and_unwritable_path(tmp_path):
    with pytest.raises(ValueError, match="chain"):
        chain_to_urdf("paper")
    with pytest.raises(ValueError, match="cannot write the URDF"):
        write_urdf(Chain.paper(), tmp_path / "missing" / "arm.urdf")

"""Inside a wall, independent of the triangulation (gsj_env.worlds.walls), and the mesh formats that
load_world reads (gsj_env.worlds.meshio): .stl, .ply, .glb beside .obj; a URDF's concave collision mesh."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gsj_core import Chain, forward
from gsj_env import worlds as W
from gsj_env.worlds.meshio import ConcaveMeshWarning, is_convex_solid, read_mesh, urdf_convex_hull_meshes
from gsj_env.worlds.walls import INSIDE, ON_WALL, OUTSIDE, locate_point, mesh_parts, point_triangle_distance

QUADS = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]


def box_mesh(centre, half, splits):
    """A closed box; face k is split by ``splits[k]``: "a" / "b" (either diagonal) or a point (s, t) in
    (0, 1)^2 of the face, fanned to the four corners."""
    c, h = np.asarray(centre, float), np.asarray(half, float)
    corners = np.array([[x, y, z] for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)], float) * h + c
    V, F = list(corners), []
    for q, how in zip(QUADS, splits):
        if how == "a":
            F += [(q[0], q[1], q[2]), (q[0], q[2], q[3])]
        elif how == "b":
            F += [(q[1], q[2], q[3]), (q[1], q[3], q[0])]
        else:
            s, t = how
            p0, p1, p3 = corners[q[0]], corners[q[1]], corners[q[3]]
            V.append(p0 + s * (p1 - p0) + t * (p3 - p0))
            m = len(V) - 1
            F += [(q[k], q[(k + 1) % 4], m) for k in range(4)]
    return np.array(V), np.array(F)


def write_obj(path, V, F):
    path.write_text("".join(f"v {x:.12g} {y:.12g} {z:.12g}\n" for x, y, z in V)
                    + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in F))
    return path


def up_target(z=4.6):
    t = np.eye(4)
    t[:3, 3] = [0.0, 0.0, z]
    return t


# the issue's box: 0.15 x 0.15 x 0.02 at z = 2.5, below the target (0, 0, 4.6); the segment from the base
# meets the top face at its centre, where the diagonal of a split lies (today's crossing count: 2 there)
ISSUE_BOX = ((0.0, 0.0, 2.5), (0.075, 0.075, 0.01))
TRIANGULATIONS = {"diagonals": ["a"] * 6, "other diagonals": ["b"] * 6,
                  "mixed": ["b", (0.7, 0.55), "a", "a", "b", "a"]}


@pytest.mark.parametrize("name", list(TRIANGULATIONS))
def test_issue_box_is_accepted_however_triangulated(tmp_path, name):
    V, F = box_mesh(*ISSUE_BOX, TRIANGULATIONS[name])
    parts = mesh_parts(V, F)
    assert parts.n_parts == 1 and parts.closed.all()
    assert locate_point((0, 0, 4.6), parts)[0] == OUTSIDE
    assert locate_point((0, 0, 2.5), parts)[0] == INSIDE
    world = W.load_world(write_obj(tmp_path / "box.obj", V, F), up_target(), Chain.paper())
    assert world.meshes


def test_target_inside_a_closed_part_is_refused(tmp_path):
    V, F = box_mesh((0.0, 0.0, 4.6), (0.5, 0.5, 0.5), ["a", (0.3, 0.6), "b", "a", "b", (0.5, 0.5)])
    with pytest.raises(ValueError, match="target: inside a wall .*inside a closed part"):
        W.load_world(write_obj(tmp_path / "block.obj", V, F), up_target(), Chain.paper())


def test_an_enclosure_holding_base_and_target_is_no_wall(tmp_path):
    V, F = box_mesh((0.0, 0.0, 2.5), (2.0, 2.0, 3.5), ["a"] * 6)
    assert W.load_world(write_obj(tmp_path / "room.obj", V, F), up_target(), Chain.paper()).meshes


def test_base_enclosed_without_the_target(tmp_path):
    V, F = box_mesh((0.0, 0.0, 1.5), (1.0, 1.0, 2.5), ["a"] * 6)       # the base inside, the target above
    with pytest.raises(ValueError, match="base .*inside a closed part .*not .*the target"):
        W.load_world(write_obj(tmp_path / "cell.obj", V, F), up_target(), Chain.paper())


def test_open_single_quad_has_no_inside(tmp_path):
    # the segment base -> target meets the quad off its diagonal (one crossing, which an odd-crossing test
    # took for "inside a closed part")
    V = np.array([[-0.05, -0.075, 2.5], [0.1, -0.075, 2.5], [0.1, 0.075, 2.5], [-0.05, 0.075, 2.5]])
    F = np.array([[0, 1, 2], [0, 2, 3]])
    parts = mesh_parts(V, F)
    assert not parts.closed.any()
    assert locate_point((0, 0, 4.6), parts)[0] == OUTSIDE
    assert locate_point((0, 0, 2.5), parts)[0] == ON_WALL
    assert W.load_world(write_obj(tmp_path / "quad.obj", V, F), up_target(), Chain.paper()).meshes


def tube(radius=0.55, sides=24, z0=-0.5, z1=1.5):
    a = 2 * np.pi * np.arange(sides) / sides
    ring = np.stack([radius * np.cos(a), radius * np.sin(a)], 1)
    V = np.concatenate([np.c_[ring, np.full(sides, z0)], np.c_[ring, np.full(sides, z1)]])
    k = np.arange(sides)
    F = np.concatenate([np.stack([k, (k + 1) % sides, (k + 1) % sides + sides], 1),
                        np.stack([k, (k + 1) % sides + sides, k + sides], 1)])
    return V, F


def test_target_outside_an_open_tube(tmp_path):
    V, F = tube()
    parts = mesh_parts(V, F)
    assert not parts.closed.any()
    target = (1.5, 0.0, 2.5)                          # beside the tube, beyond its rim
    assert locate_point(target, parts)[0] == OUTSIDE
    assert locate_point((0.0, 0.0, 0.0), parts)[0] == OUTSIDE
    chain = Chain.paper()
    T = forward(chain, np.full(5, 0.0), np.full(5, 0.0))[-1]
    T[:3, 3] = target
    try:
        W.load_world(write_obj(tmp_path / "tube.obj", V, F), T, chain)
    except ValueError as exc:                          # reach is the planner's business; never "inside"
        assert "inside" not in str(exc), str(exc)


def test_tube_parts_and_closed_tube():
    V, F = tube()
    a = 2 * np.pi * np.arange(24) / 24
    caps = [(0, k, k + 1) for k in range(1, 23)] + [(24, 24 + k + 1, 24 + k) for k in range(1, 23)]
    parts = mesh_parts(V, np.concatenate([F, np.array(caps)]))
    assert parts.closed.all()
    assert locate_point((0, 0, 0.5), parts)[0] == INSIDE
    assert locate_point((0.6 * np.cos(a[3] / 2), 0, 0.5), parts)[0] == OUTSIDE


def test_parts_are_split_and_judged_one_by_one():
    Va, Fa = box_mesh((0, 0, 0), (1, 1, 1), ["a"] * 6)
    Vb = np.array([[5, 0, 0], [6, 0, 0], [6, 1, 0]], float)             # a lone open triangle
    V = np.concatenate([Va, Vb])
    F = np.concatenate([Fa, np.array([[8, 9, 10]])])
    parts = mesh_parts(V, F)
    assert parts.n_parts == 2
    assert sorted(parts.closed.tolist()) == [False, True]
    where, inside = locate_point((0.2, 0.1, -0.3), parts)
    assert where == INSIDE and inside.sum() == 1 and parts.closed[inside].all()


def test_welding_makes_stl_style_soup_closed():
    V, F = box_mesh((0, 0, 0), (1, 2, 3), ["a"] * 6)
    soup = V[F].reshape(-1, 3)                                          # every face its own 3 vertices
    parts = mesh_parts(soup, np.arange(len(soup)).reshape(-1, 3))
    assert parts.n_parts == 1 and parts.closed.all()
    assert locate_point((0.9, 1.9, 2.9), parts)[0] == INSIDE


def _rotation(q):
    q = np.asarray(q, float) / np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


split = st.one_of(st.sampled_from(["a", "b"]),
                  st.tuples(st.floats(0.05, 0.95), st.floats(0.05, 0.95)))
coord = st.floats(-1.5, 1.5, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(splits=st.lists(split, min_size=6, max_size=6),
       q=st.tuples(*[st.floats(0.1, 1.0)] * 4),
       point=st.tuples(coord, coord, coord),
       half=st.tuples(*[st.floats(0.05, 1.0)] * 3))
def test_inside_matches_the_analytic_box(splits, q, point, half):
    """Any triangulation, any rotation: inside iff the box's own coordinates are within its half sizes."""
    V, F = box_mesh((0, 0, 0), half, splits)
    R = _rotation(q)
    centre = np.array([0.3, -0.2, 0.1])
    Vw = V @ R.T + centre
    local = R.T @ (np.asarray(point) - centre)
    margin = np.min(np.asarray(half) - np.abs(local))
    if abs(margin) < 1e-6 and np.all(np.abs(local) <= np.asarray(half) + 1e-6):
        return                                                          # on the surface
    where, _ = locate_point(point, mesh_parts(Vw, F))
    truth = INSIDE if margin > 0 else OUTSIDE
    if where == ON_WALL:                                                # within 1e-6 of a face
        assert abs(margin) < 1e-5 or np.min(point_triangle_distance(point, Vw, F)) <= 1e-6
    else:
        assert where == truth


@settings(max_examples=80, deadline=None)
@given(p=st.tuples(coord, coord, coord))
def test_point_triangle_distance_against_dense_sampling(p):
    tri = np.array([[0.0, 0.0, 0.0], [1.0, 0.2, 0.0], [0.3, 0.9, 0.4]])
    d = point_triangle_distance(p, tri, np.array([[0, 1, 2]]))[0]
    s, t = np.meshgrid(np.linspace(0, 1, 301), np.linspace(0, 1, 301))
    keep = s + t <= 1
    pts = tri[0] + s[keep, None] * (tri[1] - tri[0]) + t[keep, None] * (tri[2] - tri[0])
    sampled = np.linalg.norm(pts - np.asarray(p), axis=1).min()
    assert d <= sampled + 1e-12
    assert sampled - d <= 0.01                                          # the sampling's own resolution


# ------------------------------------------------------------------------------------------- formats
def _pipe():
    V, F = tube(radius=0.55, sides=16, z0=-0.5, z1=5.5)
    return V, F


@pytest.mark.parametrize("ext", [".stl", ".ply", ".glb"])
def test_formats_read_the_same_triangles(tmp_path, ext):
    import trimesh

    V, F = _pipe()
    path = tmp_path / f"pipe{ext}"
    trimesh.Trimesh(V, F, process=False).export(path)
    v2, f2 = read_mesh(str(path))
    assert len(f2) == len(F)
    got = np.sort(np.round(v2[f2].reshape(len(f2), -1), 5), axis=0)
    want = np.sort(np.round(V[F].reshape(len(F), -1), 5), axis=0)
    assert np.allclose(got, want, atol=1e-5)
    chain = Chain.paper()
    T = forward(chain, np.zeros(5), np.full(5, 0.01))[-1]
    world = W.load_world(path, T, chain)
    assert world.name == f"user:pipe{ext}" and len(world.meshes[0][1]) == len(F)


@pytest.mark.parametrize("ext,content", [(".stl", b"solid x\nfacet normal 0 0 1\n"), (".ply", b"ply\nformat ascii 1.0\n"),
                                         (".glb", b"glTF\x02\x00\x00\x00garbage"), (".gltf", b"{not json")])
def test_corrupt_files_name_the_file(tmp_path, ext, content):
    path = tmp_path / f"bad{ext}"
    path.write_bytes(content)
    T = forward(Chain.paper(), np.zeros(5), np.full(5, 0.01))[-1]
    with pytest.raises(ValueError, match=f"bad\\{ext}"):
        W.load_world(path, T, Chain.paper())


def test_unknown_extension_lists_the_formats(tmp_path):
    (tmp_path / "w.step").write_text("ISO-10303-21;\n")
    with pytest.raises(ValueError, match=r"\.obj, \.stl, \.ply, \.glb, \.gltf\) or a \.urdf"):
        W.load_world(tmp_path / "w.step", np.eye(4), Chain.paper())


def test_is_convex_solid():
    V, F = box_mesh((0, 0, 0), (1, 2, 3), ["a", (0.3, 0.4), "b", "a", "a", "b"])
    assert is_convex_solid(V, F)
    V, F = _pipe()
    assert not is_convex_solid(V, F)     # an open tube: its hull adds the caps and fills it
    V, F = box_mesh((0, 0, 0), (1, 1, 1), ["a"] * 6)
    V2 = V.copy()
    V2[7] *= 0.5                          # one corner pushed in: closed but concave
    assert not is_convex_solid(V2, F)


URDF = """<?xml version="1.0"?>
<robot name="bay"><link name="base">
<collision{flag}><geometry><mesh filename="{mesh}"/></geometry></collision>
</link></robot>"""


@pytest.mark.parametrize("flag,convex,warns", [("", False, True), (' concave="yes"', False, False), ("", True, False)])
def test_urdf_concave_collision_mesh_warns(tmp_path, flag, convex, warns):
    V, F = (box_mesh((0, 0, 8), (0.3, 0.3, 0.3), ["a"] * 6) if convex else _pipe())
    write_obj(tmp_path / "walls.obj", V, F)
    urdf = tmp_path / "bay.urdf"
    urdf.write_text(URDF.format(flag=flag, mesh="walls.obj"))
    assert bool(urdf_convex_hull_meshes(str(urdf))) == warns
    chain = Chain.paper()
    T = forward(chain, np.zeros(5), np.full(5, 0.01))[-1]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            W.load_world(urdf, T, chain)
        except ValueError:
            pass                          # the convex hull of the pipe fills it: the target may be refused
    hits = [w for w in caught if issubclass(w.category, ConcaveMeshWarning)]
    assert bool(hits) == warns
    if warns:
        assert "walls.obj" in str(hits[0].message) and 'concave="yes"' in str(hits[0].message)

"""Arm files: Chain.from_dict / to_dict / from_file / to_file (docs/arms.md)."""

import json
import os
import tempfile

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from gsj_core import Chain

SHORT = {"n": 8, "length": 1.0, "twist_deg": 9, "limit_deg": 25, "link_radius": 0.2}


def test_short_form_as_written_is_uniform():
    c = Chain.from_dict(SHORT)
    assert c.same_as(Chain.uniform(8))
    assert c.n == 8 and c.link_radius == 0.2
    np.testing.assert_array_equal(c.lengths, np.ones(8))
    np.testing.assert_allclose(np.rad2deg(c.twists), 9.0, rtol=1e-15)
    np.testing.assert_allclose(np.rad2deg(c.beta_hi), 25.0, rtol=1e-15)
    np.testing.assert_allclose(np.rad2deg(c.gamma_lo), -25.0, rtol=1e-15)


def test_only_n_takes_the_papers_values():
    assert Chain.from_dict({"n": 5}).same_as(Chain.paper())


def test_per_joint_forms():
    d = {"n": 4, "lengths": [1.0, 0.9, 0.8, 0.7], "twists_deg": [0, 5, 10, -15],
         "beta_limits_deg": [[-10, 20], [-20, 10], [-30, 30], [-1, 2]], "gamma_limits_deg": [-5, 15],
         "link_radius": 0.1}
    c = Chain.from_dict(d)
    np.testing.assert_array_equal(c.lengths, d["lengths"])
    np.testing.assert_array_equal(c.twists, np.deg2rad(d["twists_deg"]))
    np.testing.assert_array_equal(c.beta_lo, np.deg2rad([-10, -20, -30, -1]))
    np.testing.assert_array_equal(c.beta_hi, np.deg2rad([20, 10, 30, 2]))
    np.testing.assert_array_equal(c.gamma_lo, np.deg2rad([-5] * 4))
    np.testing.assert_array_equal(c.gamma_hi, np.deg2rad([15] * 4))
    assert c.link_radius == 0.1


def test_limit_deg_fills_the_angle_without_its_own_key():
    c = Chain.from_dict({"n": 3, "limit_deg": 30, "gamma_limits_deg": [-10, 10]})
    np.testing.assert_array_equal(c.beta_hi, np.deg2rad([30.0] * 3))
    np.testing.assert_array_equal(c.gamma_hi, np.deg2rad([10.0] * 3))


def test_radian_keys():
    c = Chain.from_dict({"n": 3, "twists": [0.1, 0.2, -0.3], "limit": 0.5, "beta_limits": [-0.2, 0.4]})
    np.testing.assert_array_equal(c.twists, [0.1, 0.2, -0.3])
    np.testing.assert_array_equal(c.beta_lo, [-0.2] * 3)
    np.testing.assert_array_equal(c.gamma_hi, [0.5] * 3)


def test_numpy_values_are_numbers():
    c = Chain.from_dict({"n": np.int64(4), "lengths": np.array([1.0, 0.5, 0.5, 0.25]), "twist": np.float32(0.25),
                         "gamma_limits_deg": np.array([[-10.0, 10.0]] * 4)})
    np.testing.assert_array_equal(c.lengths, [1.0, 0.5, 0.5, 0.25])
    np.testing.assert_array_equal(c.twists, 0.25)
    np.testing.assert_array_equal(c.gamma_hi, np.deg2rad(10.0))
    with pytest.raises(ValueError, match="'n'"):
        Chain.from_dict({"n": np.float64(4)})


def test_degrees_are_the_short_decimals():
    c = Chain.from_dict({"n": 3, "limit_deg": 30, "twists_deg": [9, 0.1, -12.25], "gamma_limits_deg": [-7.5, 33]})
    d = c.to_dict(degrees=True)
    assert d == {"n": 3, "length": 1.0, "twists_deg": [9.0, 0.1, -12.25], "beta_limits_deg": [-30.0, 30.0],
                 "gamma_limits_deg": [-7.5, 33.0], "link_radius": 0.2}
    assert Chain.from_dict(d).same_as(c)


def test_to_dict_is_the_short_form_for_uniform_arms():
    assert Chain.uniform(8).to_dict(degrees=True) == {"n": 8, "length": 1.0, "twist_deg": 9.0, "limit_deg": 25.0,
                                                     "link_radius": 0.2}
    d = Chain.paper().to_dict()
    assert set(d) == {"n", "length", "twist", "limit", "link_radius"}
    assert all(type(v) in (int, float) for v in d.values())


# ---------------------------------------------------------------------------------- property tests
finite = dict(allow_nan=False, allow_infinity=False)
HALF = np.pi / 2


@st.composite
def chains(draw):
    """Any valid Chain, drawn per joint (arbitrary floats) or uniform, through the constructor."""
    n = draw(st.integers(3, 16))
    def per_joint(elem):
        return draw(st.one_of(elem.map(lambda x: [x] * n), st.lists(elem, min_size=n, max_size=n)))
    lengths = per_joint(st.floats(1e-3, 1e3, **finite))
    twists = per_joint(st.floats(-HALF, HALF, **finite))
    los, his = [], []
    for _ in range(2):
        pair = st.tuples(st.floats(-HALF, HALF, exclude_min=True, exclude_max=True, **finite),
                         st.floats(-HALF, HALF, exclude_min=True, exclude_max=True, **finite)
                         ).filter(lambda p: p[0] != p[1]).map(sorted)
        pairs = per_joint(pair)
        los.append([p[0] for p in pairs])
        his.append([p[1] for p in pairs])
    if draw(st.booleans()):     # the symmetric box of Chain.uniform
        lim = draw(st.floats(1e-6, HALF, exclude_max=True, **finite))
        los = [[-lim] * n] * 2
        his = [[lim] * n] * 2
    radius = draw(st.floats(1e-6, 10.0, **finite))
    return Chain(n, lengths, twists, los[0], his[0], los[1], his[1], radius)


@settings(max_examples=150, deadline=None)
@given(chains())
def test_round_trip_is_exact(chain):
    d = chain.to_dict()
    back = Chain.from_dict(d)
    assert back.same_as(chain)
    assert back.to_dict() == d
    # through the text of both formats
    with tempfile.TemporaryDirectory() as tmp:
        for suffix in (".json", ".yaml", ".yml"):
            path = os.path.join(tmp, "arm" + suffix)
            chain.to_file(path)
            assert Chain.from_file(path).same_as(chain), suffix


@settings(max_examples=100, deadline=None)
@given(chains())
def test_degrees_form_round_trips_to_rounding(chain):
    back = Chain.from_dict(chain.to_dict(degrees=True))
    for name in ("lengths", "twists", "beta_lo", "beta_hi", "gamma_lo", "gamma_hi"):
        np.testing.assert_allclose(getattr(back, name), getattr(chain, name), rtol=4e-16, atol=1e-300)
    np.testing.assert_array_equal(back.lengths, chain.lengths)
    assert back.link_radius == chain.link_radius


@st.composite
def arm_dicts(draw):
    """Valid arm dicts as people write them, with the arrays they must give (independently computed)."""
    n = draw(st.integers(3, 16))
    d, want = {"n": n}, {}
    deg = st.floats(-89.9, 89.9, **finite)
    pos = st.floats(1e-3, 100.0, **finite)
    form = draw(st.sampled_from(["none", "scalar", "list"]))
    if form == "scalar":
        d["length"] = draw(pos)
        want["lengths"] = [d["length"]] * n
    elif form == "list":
        d["lengths"] = draw(st.lists(pos, min_size=n, max_size=n))
        want["lengths"] = d["lengths"]
    else:
        want["lengths"] = [1.0] * n
    form = draw(st.sampled_from(["none", "twist_deg", "twists_deg"]))
    if form == "twist_deg":
        d[form] = draw(deg)
        want["twists"] = np.deg2rad([d[form]] * n)
    elif form == "twists_deg":
        d[form] = draw(st.lists(deg, min_size=n, max_size=n))
        want["twists"] = np.deg2rad(d[form])
    else:
        want["twists"] = np.deg2rad([9.0] * n)
    lim = 25.0
    if draw(st.booleans()):
        lim = d["limit_deg"] = draw(st.floats(0.01, 89.9, **finite))
    for angle in ("beta", "gamma"):
        form = draw(st.sampled_from(["none", "one", "per"]))
        if form == "none":
            want[f"{angle}_lo"], want[f"{angle}_hi"] = np.deg2rad([-lim] * n), np.deg2rad([lim] * n)
            continue
        pair = st.tuples(deg, deg).filter(lambda p: p[0] + 1e-9 < p[1])
        if form == "one":
            p = draw(pair)
            d[f"{angle}_limits_deg"] = list(p)
            pairs = [p] * n
        else:
            pairs = draw(st.lists(pair, min_size=n, max_size=n))
            d[f"{angle}_limits_deg"] = [list(p) for p in pairs]
        want[f"{angle}_lo"] = np.deg2rad([p[0] for p in pairs])
        want[f"{angle}_hi"] = np.deg2rad([p[1] for p in pairs])
    if "limit_deg" in d and "beta_limits_deg" in d and "gamma_limits_deg" in d:
        del d["limit_deg"]          # it would be unused: an error (tested below)
    if draw(st.booleans()):
        d["link_radius"] = draw(pos)
    want["link_radius"] = d.get("link_radius", 0.2)
    return d, want


@settings(max_examples=200, deadline=None)
@given(arm_dicts())
def test_dicts_read_as_written(case):
    d, want = case
    c = Chain.from_dict(d)
    assert c.n == d["n"]
    for name in ("lengths", "twists", "beta_lo", "beta_hi", "gamma_lo", "gamma_hi"):
        np.testing.assert_array_equal(getattr(c, name), want[name], err_msg=name)
    assert c.link_radius == want["link_radius"]
    assert Chain.from_dict(c.to_dict()).same_as(c)
    assert Chain.from_dict(json.loads(json.dumps(d))).same_as(c)
    assert Chain.from_dict(yaml.safe_load(yaml.safe_dump(d))).same_as(c)


# ---------------------------------------------------------------------------------- errors
BAD = [
    ({"foo": 1, "n": 5}, "'foo'", "unknown"),
    ({"length": 1.0}, "'n'", "missing"),
    ({"n": 2}, "'n'", ">= 3"),
    ({"n": 5.0}, "'n'", "integer"),
    ({"n": "5"}, "'n'", "integer"),
    ({"n": True}, "'n'", "integer"),
    ({"n": 5, "length": -1.0}, "'length'", "> 0"),
    ({"n": 5, "length": 0}, "'length'", "> 0"),
    ({"n": 5, "length": float("nan")}, "'length'", "positive"),
    ({"n": 5, "length": "1.0"}, "'length'", "text"),
    ({"n": 5, "length": None}, "'length'", "positive"),
    ({"n": 5, "length": [1.0] * 5}, "'length'", "positive"),
    ({"n": 5, "lengths": [1.0] * 4}, "'lengths'", "5 numbers"),
    ({"n": 5, "lengths": 1.0}, "'lengths'", "list of 5"),
    ({"n": 5, "lengths": [1, 1, 1, 1, -1]}, "'lengths'", "> 0"),
    ({"n": 5, "lengths": [1, 1, 1, 1, float("inf")]}, "'lengths'", "positive"),
    ({"n": 5, "length": 1, "lengths": [1] * 5}, "'length', 'lengths'", "one of them"),
    ({"n": 5, "twist_deg": 91}, "'twist_deg'", "[-90, 90]"),
    ({"n": 5, "twist": 1.6}, "'twist'", "[-pi/2, pi/2]"),
    ({"n": 5, "twists_deg": [0, 0, 0]}, "'twists_deg'", "5 numbers"),
    ({"n": 5, "twist_deg": 9, "twist": 0.1}, "'twist_deg', 'twist'", "one of them"),
    ({"n": 5, "limit_deg": 0}, "'limit_deg'", "(0, 90)"),
    ({"n": 5, "limit_deg": 90}, "'limit_deg'", "(0, 90)"),
    ({"n": 5, "limit_deg": -25}, "'limit_deg'", "(0, 90)"),
    ({"n": 5, "limit_deg": "25"}, "'limit_deg'", "text"),
    ({"n": 5, "limit": 2.0}, "'limit'", "(0, pi/2)"),
    ({"n": 5, "beta_limits_deg": [10, -10]}, "'beta_limits_deg'", "lo < hi"),
    ({"n": 5, "beta_limits_deg": [10, 10]}, "'beta_limits_deg'", "lo < hi"),
    ({"n": 5, "gamma_limits_deg": [-95, 10]}, "'gamma_limits_deg'", "-90 < lo"),
    ({"n": 5, "gamma_limits_deg": [[-10, 10]] * 4}, "'gamma_limits_deg'", "5 such pairs"),
    ({"n": 5, "gamma_limits_deg": [-10, 10, 20]}, "'gamma_limits_deg'", "[lo, hi]"),
    ({"n": 5, "gamma_limits_deg": 25}, "'gamma_limits_deg'", "[lo, hi]"),
    ({"n": 5, "gamma_limits_deg": [-10, float("nan")]}, "'gamma_limits_deg'", "numbers"),
    ({"n": 3, "beta_limits_deg": [[-10, 10], [-10, 10], [10, -10]]}, "'beta_limits_deg'", "joint 3"),
    ({"n": 5, "beta_limits": [-0.5, 0.5], "beta_limits_deg": [-5, 5]}, "'beta_limits_deg', 'beta_limits'",
     "one of them"),
    ({"n": 5, "limit_deg": 20, "beta_limits_deg": [-5, 5], "gamma_limits_deg": [-5, 5]}, "'limit_deg'", "unused"),
    ({"n": 3, "beta_limits_deg": [0, 5e-324]}, "'beta_limits_deg'", "lo = hi in radians"),
    ({"n": 5, "link_radius": 0}, "'link_radius'", "> 0"),
    ({"n": 5, "link_radius": "2e-1"}, "'link_radius'", "write 2.0e-1"),
    ({"n": 5, "link_radius": float("-inf")}, "'link_radius'", "> 0"),
]


@pytest.mark.parametrize("d, key, what", BAD)
def test_bad_dict_one_line_naming_the_key(d, key, what):
    with pytest.raises(ValueError) as info:
        Chain.from_dict(d)
    msg = str(info.value)
    assert "\n" not in msg
    assert key in msg and what in msg, msg


def test_not_a_mapping():
    with pytest.raises(ValueError, match="expected a mapping"):
        Chain.from_dict([("n", 5)])


@pytest.mark.parametrize("d, key, what", BAD[:12])
def test_bad_file_names_the_file_and_the_key(tmp_path, d, key, what):
    path = tmp_path / "my_arm.json"
    path.write_text(json.dumps(d))
    with pytest.raises(ValueError) as info:
        Chain.from_file(path)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(f"{path}: ") and key in msg and what in msg, msg


@pytest.mark.parametrize("name, text, what", [
    ("arm.json", '{"n": 5,', "not valid JSON"),
    ("arm.json", '{"n": 5, "n": 6}', "given twice"),
    ("arm.json", '[5]', "expected a mapping"),
    ("arm.yaml", "n: 5\nlength: [1, 2\n", "not valid YAML"),
    ("arm.yaml", "n: 5\nn: 6\n", "given twice"),
    ("arm.yaml", "", "expected a mapping"),
    ("arm.yaml", "- n\n- 5\n", "expected a mapping"),
    ("arm.yml", "n: 5\nlink_radius: 2e-1\n", "write 2.0e-1"),
    ("arm.txt", "n: 5\n", ".json, .yaml or .yml"),
])
def test_bad_file(tmp_path, name, text, what):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        Chain.from_file(str(path))
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(f"{path}: ") and what in msg, msg


def test_missing_and_unreadable_files(tmp_path):
    missing = tmp_path / "nope.yaml"
    with pytest.raises(ValueError, match=f"^{missing}: cannot read the arm file"):
        Chain.from_file(missing)
    with pytest.raises(ValueError, match="cannot read"):
        folder = tmp_path / "folder.yaml"
        folder.mkdir()
        Chain.from_file(folder)
    binary = tmp_path / "bin.json"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ValueError, match="not UTF-8"):
        Chain.from_file(binary)
    with pytest.raises(ValueError, match="cannot write"):
        Chain.paper().to_file(tmp_path / "no_dir" / "arm.json")


def test_same_as():
    assert Chain.paper().same_as(Chain.uniform(5))
    assert not Chain.paper().same_as(Chain.uniform(5, link_radius=0.25))
    assert not Chain.paper().same_as(Chain.uniform(6))
    assert not Chain.paper().same_as(Chain.uniform(5, length=np.nextafter(1.0, 2.0)))
    assert not Chain.paper().same_as("paper")

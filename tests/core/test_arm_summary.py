"""gsj_core.arm_summary: the numbers and the text of `gsj arm --arm FILE`."""

import json

import numpy as np
import pytest

from gsj_core import Chain, distance_bounds
from gsj_core.arm_summary import arm_summary, format_arm_summary

PAPER_TEXT = """\
arm examples/arms/paper.yaml: n = 5 universal joints (10 DOF), 5 free distances, 3 sections
reach 5 (sum of the link lengths), link radius 0.2

joint     length         twist         beta limits        gamma limits      max bend
    1          1         9 deg       [-25, 25] deg       [-25, 25] deg   34.7754 deg
    2          1         9 deg       [-25, 25] deg       [-25, 25] deg   34.7754 deg
    3          1         9 deg       [-25, 25] deg       [-25, 25] deg   34.7754 deg
    4          1         9 deg       [-25, 25] deg       [-25, 25] deg   34.7754 deg
    5          1         9 deg       [-25, 25] deg       [-25, 25] deg   34.7754 deg

Eq. (11) bounds of the free distances, in the paper's order (l_O lower bounds from section 3 on:
minima over the joint box, found numerically):
  l_v4   1.90861 .. 2
  l_O3     2.643 .. 3
  l_v3   1.90861 .. 2
  l_O2   1.90861 .. 2
  l_v2   1.90861 .. 2
"""


def test_paper_text():
    assert format_arm_summary(Chain.paper(), "examples/arms/paper.yaml") == PAPER_TEXT


def test_paper_numbers_against_math_md():
    s = arm_summary(Chain.paper())
    assert (s["n"], s["dof"], s["n_distances"], s["n_sections"], s["reach"]) == (5, 10, 5, 3, 5.0)
    c25 = np.cos(np.deg2rad(25))
    lv = np.sqrt(2 + 2 * c25 * c25)               # two unit links, the largest bend cos = cos25 cos25
    assert list(s["bounds"]) == ["l_v4", "l_O3", "l_v3", "l_O2", "l_v2"]
    for name in ("l_v4", "l_v3", "l_v2", "l_O2"):
        np.testing.assert_allclose(s["bounds"][name], [lv, 2.0], rtol=1e-12)
    np.testing.assert_allclose(s["bounds"]["l_O3"], [2.6430, 3.0], atol=1e-4)       # MATH.md
    np.testing.assert_allclose(s["max_bend_deg"], np.rad2deg(np.arccos(c25 * c25)), rtol=1e-12)
    json.dumps(s)


def test_mixed_arm_rows_and_bounds():
    c = Chain.from_dict({"n": 4, "lengths": [1, 0.9, 0.8, 0.7], "twists_deg": [0, -5, 10, 12.5],
                         "beta_limits_deg": [[-10, 20], [-20, 10], [-30, 30], [-1, 2]], "link_radius": 0.1})
    s = arm_summary(c)
    np.testing.assert_allclose(s["reach"], 3.4, rtol=1e-15)
    assert s["lengths"] == [1.0, 0.9, 0.8, 0.7]
    np.testing.assert_allclose(s["beta_limits_deg"], [[-10, 20], [-20, 10], [-30, 30], [-1, 2]], rtol=1e-14)
    b = distance_bounds(c)
    assert s["bounds"] == {k: [float(lo), float(hi)] for k, lo, hi in zip(b.names, b.lower, b.upper)}
    # l_v3 spans links 3 and 4 with the bend of joint 4: |beta| <= 2, |gamma| <= 25 deg
    bend = np.arccos(np.cos(np.deg2rad(2)) * np.cos(np.deg2rad(25)))
    np.testing.assert_allclose(s["bounds"]["l_v3"][0], np.sqrt(0.64 + 0.49 + 2 * 0.56 * np.cos(bend)), rtol=1e-12)
    text = format_arm_summary(c)
    lines = text.splitlines()
    assert lines[0] == "arm: n = 4 universal joints (8 DOF), 3 free distances, 2 sections"
    assert lines[1] == "reach 3.4 (sum of the link lengths), link radius 0.1"
    assert lines[5].split() == ["2", "0.9", "-5", "deg", "[-20,", "10]", "deg", "[-25,", "25]", "deg",
                                f"{np.rad2deg(np.arccos(np.cos(np.deg2rad(20)) * np.cos(np.deg2rad(25)))):.6g}",
                                "deg"]
    assert [l.split()[0] for l in lines[-3:]] == ["l_v3", "l_O2", "l_v2"]


def test_not_a_chain():
    with pytest.raises(ValueError, match="chain"):
        arm_summary({"n": 5})


def test_arm_label():
    from gsj_core import arm_label

    assert arm_label(Chain.paper()) == "n = 5, links 1, twist 9 deg, limits 25 deg, radius 0.2"
    tapered = Chain.uniform(10, length=np.linspace(1.0, 0.6, 10), limit=np.deg2rad(30.0), link_radius=0.12)
    assert arm_label(tapered) == "n = 10, links 0.6-1, twist 9 deg, limits 30 deg, radius 0.12"
    lop = Chain(4, 1.0, [0.0, 0.1, 0.0, 0.0], -0.2, np.array([0.2, 0.2, 0.3, 0.2]), -0.1, 0.1, 0.3)
    assert arm_label(lop) == "n = 4, links 1, twist 0-5.73 deg, limits 11.46-17.19 deg, radius 0.3"
    with pytest.raises(ValueError, match="chain"):
        arm_label({"n": 5})


def test_arm_record_and_title():
    from gsj_core import arm_record, arm_title

    snake = Chain.uniform(8)
    rec = arm_record(snake, "arms/snake8.json")
    assert rec["n"] == 8 and rec["file"] == "arms/snake8.json" and Chain.from_dict(rec["spec"]).same_as(snake)
    assert json.loads(json.dumps(rec)) == rec
    assert arm_title(rec) == "n = 8, links 1, twist 9 deg, limits 25 deg, radius 0.2 (arms/snake8.json)"
    assert arm_title(arm_record(Chain.paper())).endswith("radius 0.2 (the paper's arm)")
    assert arm_title(arm_record(snake)) == "n = 8, links 1, twist 9 deg, limits 25 deg, radius 0.2"

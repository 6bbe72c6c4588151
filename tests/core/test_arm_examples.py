"""The example arm files of examples/arms load, export and are shown verbatim in docs/arms.md."""

from pathlib import Path

import numpy as np
import pytest

from gsj_core import ARM_KEYS, Chain, chain_to_urdf
from gsj_core.arm_summary import format_arm_summary

ROOT = Path(__file__).resolve().parents[2]
ARMS = ROOT / "examples" / "arms"


def test_paper_yaml_is_the_papers_arm():
    assert Chain.from_file(ARMS / "paper.yaml").same_as(Chain.paper())


def test_snake8_is_the_short_form():
    assert (ARMS / "snake8.json").read_text().strip() == \
        '{"n": 8, "length": 1.0, "twist_deg": 9, "limit_deg": 25, "link_radius": 0.2}'
    assert Chain.from_file(ARMS / "snake8.json").same_as(Chain.uniform(8))


def test_tapered10():
    c = Chain.from_file(ARMS / "tapered10.yaml")
    assert c.n == 10 and c.link_radius == 0.12
    np.testing.assert_allclose(c.lengths, np.linspace(1.0, 0.6, 10), atol=5e-5)
    assert c.lengths[0] == 1.0 and c.lengths[-1] == 0.6 and np.all(np.diff(c.lengths) < 0)
    for lim in (c.beta_hi, c.gamma_hi, -c.beta_lo, -c.gamma_lo):
        np.testing.assert_array_equal(lim, np.deg2rad(30.0))
    np.testing.assert_array_equal(c.twists, np.deg2rad(9.0))


@pytest.mark.parametrize("path", sorted(ARMS.iterdir()), ids=lambda p: p.name)
def test_every_example_loads_exports_and_is_documented(path):
    c = Chain.from_file(path)
    assert Chain.from_dict(c.to_dict()).same_as(c)
    assert f'<robot name="{path.stem}">' in chain_to_urdf(c, name=path.stem)
    assert format_arm_summary(c, str(path)).startswith(f"arm {path}: n = {c.n} ")
    docs = (ROOT / "docs" / "arms.md").read_text()
    assert path.read_text().strip() in docs, f"docs/arms.md does not show {path.name} as it is"


def test_docs_list_every_key():
    docs = (ROOT / "docs" / "arms.md").read_text()
    for keys in ARM_KEYS.values():
        for key in keys:
            assert f"`{key}`" in docs, key

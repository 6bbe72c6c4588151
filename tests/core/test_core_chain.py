import numpy as np
import pytest

from gsj_core import Chain


def test_paper_chain():
    c = Chain.paper()
    assert c.n == 5
    np.testing.assert_allclose(c.lengths, 1.0)
    np.testing.assert_allclose(c.twists, np.deg2rad(9))
    np.testing.assert_allclose(c.beta_hi, np.deg2rad(25))
    np.testing.assert_allclose(c.gamma_lo, -np.deg2rad(25))
    assert c.link_radius == 0.2
    assert c.n_distances == 5 and c.n_sections == 3
    # largest bend of a +/-25 deg box: acos(cos25 cos25) = 34.8 deg (MATH.md)
    np.testing.assert_allclose(np.rad2deg(c.max_bend), 34.8, atol=0.05)


def test_uniform_defaults_are_the_papers():
    c = Chain.uniform(8)
    p = Chain.paper()
    assert c.n == 8
    np.testing.assert_allclose(c.lengths, 1.0)
    np.testing.assert_allclose(c.twists[0], p.twists[0])
    np.testing.assert_allclose(c.beta_hi[0], p.beta_hi[0])
    assert c.link_radius == p.link_radius


def test_arrays_are_read_only():
    c = Chain.paper()
    with pytest.raises(ValueError):
        c.lengths[0] = 2.0


@pytest.mark.parametrize("kwargs, word", [
    (dict(n=2), "n"),
    (dict(n=3.0), "n"),
    (dict(n=True), "n"),
    (dict(lengths=[1, 1, 0]), "lengths"),
    (dict(lengths=[1, 1, -1]), "lengths"),
    (dict(lengths=[1, 1]), "lengths"),
    (dict(lengths=[1, np.nan, 1]), "lengths"),
    (dict(twists=[0, 0, 2.0]), "twists"),
    (dict(beta_lo=-np.pi / 2), "beta_lo"),
    (dict(gamma_hi=1.6), "gamma_hi"),
    (dict(beta_lo=0.3, beta_hi=0.2), "beta"),
    (dict(link_radius=0.0), "link_radius"),
    (dict(link_radius=np.inf), "link_radius"),
])
def test_bad_chain_raises(kwargs, word):
    args = dict(n=3, lengths=1.0, twists=0.1, beta_lo=-0.4, beta_hi=0.4, gamma_lo=-0.4, gamma_hi=0.4, link_radius=0.2)
    args.update(kwargs)
    with pytest.raises(ValueError, match=word):
        Chain(**args)


@pytest.mark.parametrize("kwargs", [dict(n=2), dict(n=5, limit=0.0), dict(n=5, limit=np.pi / 2), dict(n=5, length=0)])
def test_bad_uniform_raises(kwargs):
    with pytest.raises(ValueError):
        Chain.uniform(**kwargs)


def test_within_limits():
    c = Chain.paper()
    z = np.zeros(5)
    assert c.within_limits(z, z)
    b = z.copy()
    b[2] = np.deg2rad(25.5)
    assert not c.within_limits(b, z)
    assert c.within_limits(np.stack([z, b]), np.stack([z, z])).tolist() == [True, False]

"""Swimmers: geometry of the straight start, NumPy buffers in and out."""

import numpy as np
import pytest

import magswim as ms


def test_straight_start():
    s = ms.Swimmer(n_beads=5, bead_radius=1.5, link_length=0.3, sphere_radius=4.0)
    x = s.positions
    assert x.shape == (6, 3) and s.n_particles == 6
    # bead centres 2a + l apart along +x, bead 1 at the origin, the sphere
    # a + l + R beyond bead N (swimmer.h); sums of a few doubles: 1e-15
    np.testing.assert_allclose(x[:5, 0], 3.3 * np.arange(5), rtol=1e-15)
    assert x[5, 0] == pytest.approx(4 * 3.3 + 1.5 + 0.3 + 4.0, rel=1e-15)
    assert np.all(x[:, 1:] == 0)
    np.testing.assert_array_equal(s.axes, np.broadcast_to(np.eye(3), (6, 3, 3)))
    np.testing.assert_array_equal(s.radii, [1.5] * 5 + [4.0])
    assert s.length == pytest.approx(5 * 3.3 - 0.3, rel=1e-15)


def test_place_and_sphere_centre():
    s = ms.Swimmer(n_beads=3)
    # a frame turned by 90 degrees about z: e1 = y, so the chain runs along -y
    frame = np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 1]], dtype=float)
    s.place((1.0, 2.0, 3.0), frame)
    np.testing.assert_array_equal(s.sphere_centre, [1, 2, 3])
    x = s.positions
    assert np.all(x[:3, 1] < 2) and np.allclose(x[:, 0], 1) and np.allclose(x[:, 2], 3)
    np.testing.assert_array_equal(s.axes[0], frame)
    with pytest.raises(ms.MagswimError) as e:
        s.place((0, 0, 0), 2 * np.eye(3))
    assert e.value.status is ms.Status.ERR_FRAME


def test_buffers_without_copies():
    s = ms.Swimmer(n_beads=4)
    out = np.zeros((5, 3))
    assert s.get_positions(out=out) is out and out[4, 0] > 0
    # any (n, 3) layout of float64 goes in; a moved copy comes back equal
    moved = out + [0.5, -1.0, 2.0]
    s.positions = moved
    np.testing.assert_array_equal(s.positions, moved)
    s.set_positions(moved.ravel().tolist())
    np.testing.assert_array_equal(s.positions, moved)
    with pytest.raises(ValueError, match="14 values given, 15 expected"):
        s.set_positions(np.zeros(14))
    with pytest.raises(ValueError, match="writeable C-contiguous float64"):
        s.get_positions(out=np.zeros((5, 3), dtype=np.float32))


def test_refusals_keep_the_state_and_name_the_culprit():
    s = ms.Swimmer(n_beads=4)
    before = s.positions
    bad = before.copy()
    bad[2] = bad[1] + [1.0, 0, 0]  # centres 1 apart, radii 1 + 1: touching
    with pytest.raises(ms.MagswimError) as e:
        s.positions = bad
    assert e.value.status is ms.Status.ERR_OVERLAP and "particles 1 and 2" in str(e.value)
    np.testing.assert_array_equal(s.positions, before)
    bad = before.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ms.MagswimError) as e:
        s.positions = bad
    assert e.value.status is ms.Status.ERR_NONFINITE
    axes = s.axes
    axes[1, 0] *= 1.01
    with pytest.raises(ms.MagswimError) as e:
        s.axes = axes
    assert e.value.status is ms.Status.ERR_FRAME

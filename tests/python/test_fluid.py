"""The FCM solver from Python: an isolated particle's exact Stokes
mobilities, the far flow, and the library's messages for bad setups."""

import math

import numpy as np
import pytest

import magswim as ms


def test_isolated_sphere_is_stokes():
    # FCM's envelopes are sized so that one particle has Stokes's drag
    # 6 pi eta a and rotational drag 8 pi eta a^3 exactly: 1e-13 covers the
    # roundings of the closed-form self terms.
    a, eta = 1.7, 0.3
    fl = ms.Fluid([a], viscosity=eta, level="torques")
    F, T = np.array([[0.3, -1.2, 2.0]]), np.array([[1.0, 0.5, -0.25]])
    v, w = fl.solve([[4.0, 5.0, 6.0]], F, T)
    np.testing.assert_allclose(v, F / (6 * math.pi * eta * a), rtol=1e-13)
    np.testing.assert_allclose(w, T / (8 * math.pi * eta * a**3), rtol=1e-13)
    # the same arrays in, the outputs into caller's buffers
    out = (np.empty((1, 3)), np.empty((1, 3)))
    r = fl.solve(np.array([4.0, 5.0, 6.0]), F, T, out=out)
    assert r[0] is out[0] and np.array_equal(out[0], v)


def test_far_flow_is_the_stokeslet():
    # Far from the particle the FCM flow is the Stokeslet plus a potential
    # dipole of relative size (sigma / r)^2 with sigma = a / sqrt(pi): at
    # r = 1000 a that is 3e-7, so 1e-5 bounds it.
    a = 1.0
    fl = ms.Fluid([a])
    F = np.array([0.0, 0.0, 1.0])
    fl.solve([0.0, 0.0, 0.0], F)
    x = np.array([[600.0, 0.0, 800.0], [0.0, -1000.0, 0.0]])
    u = fl.velocity_at(x)
    for xi, ui in zip(x, u):
        r = np.linalg.norm(xi)
        oseen = (F + xi * (xi @ F) / r**2) / (8 * math.pi * r)
        np.testing.assert_allclose(ui, oseen, rtol=1e-5, atol=1e-5 * np.abs(oseen).max())
    assert fl.stresslets().shape == (1, 3, 3)


def test_bad_setups_are_explained():
    with pytest.raises(ms.MagswimError) as e:
        ms.Fluid([1.0], backend="periodic")
    assert e.value.status is ms.Status.ERR_INVALID and "box" in e.value.message
    with pytest.raises(ms.MagswimError) as e:
        ms.Fluid([1.0, 1.0], backend="periodic", box=(3.0, 3.0, 3.0))
    assert e.value.status is ms.Status.ERR_BOX and e.value.message
    with pytest.raises(ms.MagswimError) as e:
        ms.Fluid([1.0, -2.0])
    assert e.value.status is ms.Status.ERR_INVALID
    fl = ms.Fluid([1.0])
    with pytest.raises(ms.MagswimError) as e:
        fl.solve([[0.0, 0.0, math.inf]], [[1.0, 0.0, 0.0]])
    assert e.value.status is ms.Status.ERR_NONFINITE
    with pytest.raises(ValueError):
        fl.solve(np.zeros(6), np.zeros(3))

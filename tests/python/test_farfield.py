"""The far-field functions against the identities their header states."""

import math

import numpy as np
import pytest

import magswim as ms
from magswim import farfield

# Each result is a few products and sums of O(1) numbers: 1e-14 absolute.
ATOL = 1e-14


def test_dipole_of_a_torque():
    tau = np.array([0.3, -1.1, 2.0])
    G = farfield.dipole(tau)
    eps = np.zeros((3, 3, 3))
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        eps[i, j, k], eps[j, i, k] = 1, -1
    np.testing.assert_allclose(G - G.T, np.einsum("ijk,k->ij", eps, tau), atol=ATOL)
    assert abs(np.trace(G)) < ATOL
    np.testing.assert_allclose(farfield.torque(G), tau, atol=ATOL)


def test_force_couple():
    # F at Y + d/2 and -F at Y - d/2: G_ij = -F_i d_j, independent of Y_ref
    F, d, Y = np.array([0.0, 0.0, 2.0]), np.array([0.0, 0.0, 3.0]), np.array([1.0, 2.0, 0.5])
    pos = np.array([Y + d / 2, Y - d / 2])
    for yref in (Y, Y + [5.0, -1.0, 2.0]):
        GT, ftot = farfield.total(pos, [F, -F], yref)
        np.testing.assert_allclose(GT, -np.outer(F, d), atol=ATOL)
        np.testing.assert_array_equal(ftot, 0)
    GS, GA, tr = farfield.split(GT)
    np.testing.assert_allclose(GS + GA + tr / 3 * np.eye(3), GT, atol=ATOL)
    assert GS[2, 2] < 0  # a pusher


def test_pair_formulas_are_the_flow():
    GS = np.diag([-2.0, 1.5, 0.5])
    GA = np.array([[0, 0.4, -0.2], [-0.4, 0, 0.1], [0.2, -0.1, 0]])
    eta, h = 0.7, 13.0
    assert farfield.repulsion(GS, eta, h) == pytest.approx(
        farfield.flow(GS, 0 * GA, eta, [0, 0, h])[2], rel=1e-14)
    assert farfield.consecutive(GS, eta, h) == pytest.approx(
        farfield.flow(GS, 0 * GA, eta, [h, 0, 0])[0], rel=1e-14)
    assert farfield.precession(GA, eta, h) == pytest.approx(
        farfield.flow(0 * GS, GA, eta, [0, 0, h])[1], rel=1e-14)
    with pytest.raises(ms.MagswimError) as e:
        farfield.repulsion(GS, eta, -1.0)
    assert e.value.status is ms.Status.ERR_INVALID


def test_means():
    # The trapezoid rule over a period at K equal steps is exact for every
    # harmonic below K: the mean of c + sin(t) is c to rounding.
    K, T = 16, 2 * math.pi
    c = np.arange(9.0).reshape(3, 3)
    m = farfield.Mean()
    for k in range(K + 1):
        t = k * T / K
        m.add_trapezoid(t, c + math.sin(t))
    M, w = m.get()
    np.testing.assert_allclose(M, c, atol=1e-14 * 8)
    assert w == pytest.approx(T, rel=1e-15)
    fork = m.copy()
    fork.add_trapezoid(T + 1.0, c)
    assert m.count == K + 1 and fork.count == K + 2
    with pytest.raises(ms.MagswimError) as e:
        m.add(c, 1.0)
    assert e.value.status is ms.Status.ERR_STATE and "trapezoid mode" in e.value.message
    with pytest.raises(ms.MagswimError) as e:
        farfield.Mean().get()
    assert e.value.status is ms.Status.ERR_STATE
    w = farfield.Mean()
    w.add(c, 1.0)
    w.add(3 * c, 3.0)
    np.testing.assert_allclose(w.get()[0], 2.5 * c, rtol=1e-15)

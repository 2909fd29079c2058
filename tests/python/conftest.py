"""Shared pieces of the Python tests (run by meson on <build>/python)."""

import numpy as np
import pytest

import magswim as ms


@pytest.fixture
def small_scene():
    """A 4-bead paper swimmer at the forces level: cheap to step, still
    every part of a step (dipoles, links, hydrodynamics)."""
    sp, fp = ms.Dimensionless(n_beads=4).to_params()
    s = ms.Swimmer(sp)
    f = ms.Field(fp)
    return s, f, ms.Fluid.for_swimmers(s, level="forces")


def assert_close(a, b, rtol, atol=0.0):
    np.testing.assert_allclose(a, b, rtol=rtol, atol=atol)

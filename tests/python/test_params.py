"""Parameter structures: the ctypes mirrors read the C library's defaults
field by field, so a layout that disagreed with the headers would show here
as wrong values."""

import ctypes
import math

import pytest

import magswim as ms


def test_swimmer_defaults_are_the_headers():
    p = ms.SwimmerParams()
    assert (p.n_beads, p.bead_radius, p.link_length, p.sphere_radius, p.chi) == \
        (15, 1.0, 0.2, 6.0, 1.0)
    # kappa = l K_b / (2a + l) with K_b = 4 pi L^4 / 81 (swimmer.h), L = 32.8;
    # a handful of roundings: 1e-14 relative
    L = 15 * 2.2 - 0.2
    assert math.isclose(p.kappa, 0.2 * 4 * math.pi * L**4 / 81 / 2.2, rel_tol=1e-14)
    assert p.twist_modulus == p.kappa
    assert p.derived() == pytest.approx((L, 4 * math.pi * L**4 / 81), rel=1e-14)


def test_other_defaults_are_the_headers():
    f = ms.FieldParams()
    assert (f.get("kind"), f.H0, f.h0, f.omega, f.phase, f.mu0) == \
        (ms.FieldKind.PLANAR, 1.0, 1.0, 1.0, 0.0, 1.0)
    q = ms.FluidParams()
    assert (q.viscosity, q.get("backend"), q.get("level"), q.stresslet_tol,
            q.stresslet_iter_max, q.dense_max, q.get("box"), q.grid_tol, q.get("grid"),
            q.support) == (1.0, ms.Backend.UNBOUNDED, ms.Level.FULL, 1e-10, 500, 512,
                           (0.0, 0.0, 0.0), 1e-4, (0, 0, 0), 0)
    t = ms.StepperParams()
    assert (t.get("method"), t.dt, t.t0, t.length_tol, t.penalty_scale,
            t.magnetic_cross_coupling, t.newton_tol, t.newton_max_iter, t.tol) == \
        (ms.Method.IMPLICIT, 0.0, 0.0, 1e-3, 1.0, 1, 0.0, 10, 3e-5)
    d = ms.Dimensionless()
    assert (d.Mn, d.Sp, d.h0, d.C_over_kappa, d.n_beads, d.bead_radius, d.link_length,
            d.chi, d.viscosity, d.mu0, d.omega) == (10, 3, 1, 1, 15, 1, 0.2, 1, 1, 1, 1)
    assert math.isclose(d.R_over_L, 6 / 32.8, rel_tol=1e-15)


def test_changes_enums_and_unknown_names():
    q = ms.FluidParams(level="torques", backend=ms.Backend.PERIODIC, box=(10, 11, 12))
    assert q.get("level") is ms.Level.TORQUES and q.get("box") == (10.0, 11.0, 12.0)
    assert ms.FluidParams(level=2) == ms.FluidParams(level="TORQUES")
    with pytest.raises(AttributeError, match="no parameter 'levl'"):
        ms.FluidParams(levl=2)
    with pytest.raises(ValueError, match="forces, torques, full"):
        ms.FluidParams(level="stresslets")
    with pytest.raises(AttributeError):
        ms.FieldParams(callback=None)  # the package sets it itself


def test_check_explains_and_validate_raises():
    p = ms.SwimmerParams(bead_radius=-1.0)
    assert "bead_radius" in p.check()
    with pytest.raises(ms.MagswimError) as e:
        p.validate()
    assert e.value.status is ms.Status.ERR_INVALID and "bead_radius" in str(e.value)
    assert ms.SwimmerParams().check() == ""
    with pytest.raises(ms.MagswimError) as e:
        ms.Swimmer(n_beads=0)
    assert e.value.status is ms.Status.ERR_INVALID and "n_beads" in e.value.message


def test_dimensionless_round_trip():
    # to_params and from_params are separate C functions: each other's
    # inverse to a few roundings of the fourth powers in Sp and the field
    d = ms.Dimensionless(Mn=7.5, Sp=2.4, h0=0.8, C_over_kappa=0.6, R_over_L=0.2)
    sp, fp = d.to_params("rotating")
    assert fp.get("kind") is ms.FieldKind.ROTATING
    back = ms.Dimensionless.from_params(sp, fp, viscosity=1.0)
    for name in ("Mn", "Sp", "h0", "C_over_kappa", "R_over_L"):
        assert math.isclose(getattr(back, name), getattr(d, name), rel_tol=1e-13), name
    with pytest.raises(ms.MagswimError, match="chi"):
        ms.Dimensionless(chi=6.5).to_params()


def test_dimensionless_refusals_are_the_librarys():
    # the message is ms_dimensionless_check's own, called here directly:
    # out of range, not finite, n_beads (which the package once did not
    # check itself) and numbers in range whose field the library refuses
    from magswim._library import lib
    fn = lib.ms_dimensionless_check
    fn.restype = ctypes.c_int
    fn.argtypes = [ctypes.POINTER(ms.Dimensionless), ctypes.c_char_p, ctypes.c_size_t]
    cases = [(dict(chi=6.5), ms.Status.ERR_INVALID, "chi"),
             (dict(Sp=-3.0), ms.Status.ERR_INVALID, "Sp"),
             (dict(Mn=math.nan), ms.Status.ERR_NONFINITE, "Mn"),
             (dict(n_beads=0), ms.Status.ERR_INVALID, "n_beads"),
             (dict(omega=1e-320), ms.Status.ERR_INVALID, "omega")]
    for changes, status, culprit in cases:
        d = ms.Dimensionless(**changes)
        buf = ctypes.create_string_buffer(512)
        assert fn(ctypes.byref(d), buf, len(buf)) == status, changes
        want = buf.value.decode()
        assert culprit in want, want
        assert d.check() == want
        with pytest.raises(ms.MagswimError) as e:
            d.to_params()
        assert e.value.status is status and e.value.message == want, changes
        with pytest.raises(ms.MagswimError) as e:
            d.validate()
        assert e.value.message == want
    assert ms.Dimensionless().check() == "" and ms.Dimensionless().validate()


def test_copy_is_independent():
    p = ms.StepperParams(dt=0.01)
    c = p.copy()
    c.dt = 0.02
    assert p.dt == 0.01 and c.dt == 0.02 and c.get("method") is ms.Method.IMPLICIT

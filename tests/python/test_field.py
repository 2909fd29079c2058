"""Fields, the Python callback field above all: its values reach the
library, and its exceptions come back as errors, never through C."""

import math

import numpy as np
import pytest

import magswim as ms

# The formulas are a product and a cos/sin: libm is within about 1 ulp, so
# 4 ulp relative plus 4 ulp of H0 absolute bounds the difference.
RTOL = 4 * 2.2e-16


def test_planar_and_rotating_formulas():
    H0, h0, w, ph = 2.5, 0.7, 1.3, 0.2
    planar = ms.Field(H0=H0, h0=h0, omega=w, phase=ph)
    rot = ms.Field(kind="rotating", H0=H0, h0=h0, omega=w, phase=ph)
    for t in (0.0, 0.4, 3.7, -2.0):
        c, s = math.cos(w * t + ph), math.sin(w * t + ph)
        np.testing.assert_allclose(planar(t), [-H0, -H0 * h0 * c, 0], RTOL, RTOL * H0)
        np.testing.assert_allclose(rot(t), [-H0, -H0 * h0 * c, -H0 * h0 * s], RTOL, RTOL * H0)
    assert planar.period == pytest.approx(2 * math.pi / w, rel=RTOL)
    assert rot.params.get("kind") is ms.FieldKind.ROTATING


def test_callback_values_reach_the_library():
    calls = []

    def H(t):
        calls.append(t)
        return (t, 2 * t, -1.0)

    f = ms.Field(callback=H, omega=2.0)
    np.testing.assert_array_equal(f(0.25), [0.25, 0.5, -1.0])
    assert calls == [0.25] and f.params.get("kind") is ms.FieldKind.CALLBACK
    assert f.period == pytest.approx(math.pi, rel=RTOL)


def test_callback_exceptions_become_errors():
    def broken(t):
        raise ZeroDivisionError("no field at t")

    f = ms.Field(callback=broken)
    with pytest.raises(ms.MagswimError) as e:
        f(1.0)
    assert e.value.status is ms.Status.ERR_CALLBACK
    assert isinstance(e.value.__cause__, ZeroDivisionError)
    # a wrong shape is the callback's fault too
    with pytest.raises(ms.MagswimError) as e:
        ms.Field(callback=lambda t: (1.0, 2.0))(0.0)
    assert isinstance(e.value.__cause__, ValueError)
    # a non-finite value is the library's refusal (MS_ERR_NONFINITE)
    with pytest.raises(ms.MagswimError) as e:
        ms.Field(callback=lambda t: (math.nan, 0, 0))(0.0)
    assert e.value.status is ms.Status.ERR_NONFINITE and e.value.__cause__ is None


def test_callback_field_drives_a_stepper_as_the_builtin_one(small_scene):
    # The same planar field, once built in and once as a Python function of
    # the same formula: the runs agree to the rounding of the two cos
    # evaluations (Python's math.cos is libm's), amplified by a few hundred
    # steps: 1e-9 of the swimmer's size.
    s, f, fl = small_scene
    fp = f.params
    H0, h0, w = fp.H0, fp.h0, fp.omega
    s2 = ms.Swimmer(s.params)
    f2 = ms.Field(fp, callback=lambda t: (-H0, -H0 * h0 * math.cos(w * t), 0.0))
    fl2 = ms.Fluid.for_swimmers(s2, level="forces")
    a = ms.Stepper(s, f, fl, dt=f.period / 400, tol=0)
    b = ms.Stepper(s2, f2, fl2, dt=f.period / 400, tol=0)
    a.advance(0.5 * f.period)
    b.advance(0.5 * f.period)
    # 200 steps, or 201 when rounding leaves a sliver before t_end
    assert a.steps == b.steps and 200 <= a.steps <= 201
    np.testing.assert_allclose(s2.positions, s.positions, rtol=0, atol=1e-9 * s.length)
    # and the field moved the swimmer (the test could fail)
    assert np.ptp(s.positions[:, 1]) > 1e-3 * s.length


def test_exception_inside_a_run_keeps_the_last_good_state(small_scene):
    s, f, fl = small_scene
    fp = f.params
    T = f.period
    limit = 0.3 * T

    def H(t):
        if t > limit:
            raise RuntimeError("field probe disconnected")
        return (-fp.H0, -fp.H0 * fp.h0 * math.cos(t), 0.0)

    g = ms.Field(fp, callback=H)
    run = ms.Stepper(s, g, fl, dt=T / 100, tol=0)
    with pytest.raises(ms.MagswimError) as e:
        run.advance(T)
    assert e.value.status is ms.Status.ERR_CALLBACK
    assert isinstance(e.value.__cause__, RuntimeError)
    # the stepper stopped at the last accepted step before the limit
    t = run.time
    assert t <= limit and t > limit - 2 * T / 100
    # and the swimmer holds that step's state: the built-in field's run to
    # the same time agrees (as in the test above: 1e-9 of the size)
    s2 = ms.Swimmer(s.params)
    ref = ms.Stepper(s2, f, ms.Fluid.for_swimmers(s2, level="forces"), dt=T / 100, tol=0)
    ref.advance(t)
    assert ref.steps == run.steps
    np.testing.assert_allclose(s.positions, s2.positions, rtol=0, atol=1e-9 * s.length)


def test_keyboard_interrupt_is_raised_as_itself(small_scene):
    s, f, fl = small_scene

    def H(t):
        raise KeyboardInterrupt

    run = ms.Stepper(s, ms.Field(f.params, callback=H), fl, dt=f.period / 100, tol=0)
    with pytest.raises(KeyboardInterrupt):
        run.step()
    assert run.time == 0.0

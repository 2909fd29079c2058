"""Steppers and checkpoints from Python."""

import numpy as np
import pytest

import magswim as ms


def test_save_restore_continues_bit_for_bit(small_scene, tmp_path):
    s, f, fl = small_scene
    dt = f.period / 200
    a = ms.Stepper(s, f, fl, dt=dt, tol=0)
    a.advance(20 * dt)
    state = a.save()
    a.checkpoint_write(tmp_path / "run.ckpt")
    a.advance(40 * dt)
    # a new scene of the same swimmer, restored from memory and from the file
    for restore in (lambda b: b.restore(state),
                    lambda b: b.checkpoint_read(tmp_path / "run.ckpt")):
        s2 = ms.Swimmer(s.params)
        b = ms.Stepper(s2, f, ms.Fluid.for_swimmers(s2, level="forces"), dt=dt, tol=0)
        restore(b)
        assert b.time == pytest.approx(20 * dt, rel=1e-15) and b.steps == a.steps - 20
        b.advance(40 * dt)
        assert b.steps == a.steps
        np.testing.assert_array_equal(s2.positions, s.positions)
        np.testing.assert_array_equal(s2.axes, s.axes)


def test_bad_checkpoints_change_nothing(small_scene, tmp_path):
    s, f, fl = small_scene
    run = ms.Stepper(s, f, fl)
    run.step()
    before = s.positions, run.time
    state = bytearray(run.save())
    state[len(state) // 2] ^= 0xFF
    with pytest.raises(ms.MagswimError) as e:
        run.restore(state)
    assert e.value.status is ms.Status.ERR_FORMAT
    missing = tmp_path / "nothing-here.ckpt"
    with pytest.raises(ms.MagswimError) as e:
        run.checkpoint_read(missing)
    assert e.value.status is ms.Status.ERR_IO and "nothing-here.ckpt" in e.value.message
    np.testing.assert_array_equal(s.positions, before[0])
    assert run.time == before[1]


def test_progress_callback(small_scene):
    s, f, fl = small_scene
    run = ms.Stepper(s, f, fl)
    seen = []

    def progress(t, t_end, steps):
        seen.append(steps)
        return steps < 3

    assert run.advance(f.period, progress) is False
    assert seen == [1, 2, 3] and run.steps == 3

    def broken(t, t_end, steps):
        raise OSError("disk full")

    with pytest.raises(ms.MagswimError) as e:
        run.advance(f.period, broken)
    assert e.value.status is ms.Status.ERR_CALLBACK and isinstance(e.value.__cause__, OSError)
    assert run.steps == 4
    # without a callback the run goes on to t_end
    assert run.advance(f.period) is True and run.time == f.period


def test_evaluate_forces_are_internal(small_scene):
    # Link and induced-dipole forces act in equal and opposite pairs, so a
    # swimmer's forces sum to zero up to rounding of the largest (1e-12 of it).
    s, f, fl = small_scene
    run = ms.Stepper(s, f, fl)
    run.advance(0.2 * f.period)
    e = run.evaluate()
    assert e.force.shape == (5, 3) and e.stresslet.shape == (5, 3, 3)
    scale = np.abs(e.force).max()
    assert scale > 0
    np.testing.assert_allclose(e.force.sum(axis=0), 0, atol=1e-12 * scale)
    assert np.all(e.moment[-1] == 0)  # the sphere is not magnetic
    assert np.all(e.stresslet == 0)   # forces level


def test_explicit_start_is_euler(small_scene):
    # The explicit scheme starts with one Euler step, y1 = y0 + dt V(y0), and
    # reports the velocities of the state it started from: (y1 - y0) / dt is
    # V to the rounding of y (1e-15 of the swimmer's size, over dt = 1e-6),
    # 1e-8 absolute next to velocities of order 1.
    s, f, fl = small_scene
    dt = 1e-6
    run = ms.Stepper(s, f, fl, method="explicit", dt=dt)
    y0 = s.positions
    v0 = run.evaluate().vel
    run.step()
    v, w = run.last_velocities()
    assert np.abs(v).max() > 0.1
    np.testing.assert_allclose((s.positions - y0) / dt, v, rtol=0, atol=1e-8)
    np.testing.assert_allclose(v, v0, rtol=0, atol=1e-12 * np.abs(v).max())
    assert run.profile()["total"] > 0 and run.rhs_evals >= 2


def test_creation_refusals_are_explained(small_scene):
    s, f, fl = small_scene
    with pytest.raises(ms.MagswimError) as e:
        ms.Stepper(s, f, fl, method="explicit")
    assert e.value.status is ms.Status.ERR_INVALID and "dt" in e.value.message
    with pytest.raises(ms.MagswimError) as e:
        ms.Stepper(s, f, ms.Fluid([1.0, 1.0]))
    assert e.value.status is ms.Status.ERR_SIZE and "2 particles" in e.value.message
    # the default fluid is the one for the swimmers
    assert ms.Stepper(s, f).fluid.n_particles == s.n_particles

"""The trajectory writer from Python: frames at the fixed output times, read
back from the extended XYZ file with a reader of its own here, equal to the
state in memory (the file keeps 17 significant digits: bit for bit)."""

import numpy as np
import pytest

import magswim as ms
from magswim.trajectory import Fields, Format, Trajectory, TrajectoryParams


def read_xyz(path):
    """(times, frames of (n, 3) positions, species) of an extended XYZ file."""
    times, frames, species = [], [], None
    with open(path) as f:
        while True:
            line = f.readline()
            if not line:
                return times, frames, species
            n = int(line)
            comment = f.readline()
            times.append(float(comment.split("Time=")[1].split()[0]))
            rows = [f.readline().split() for _ in range(n)]
            species = [r[0] for r in rows]
            frames.append(np.array([[float(v) for v in r[1:4]] for r in rows]))


def test_frames_at_fixed_times_equal_the_state(small_scene, tmp_path):
    s, f, fl = small_scene
    run = ms.Stepper(s, f, fl)
    T = f.period
    with Trajectory(run, tmp_path / "run", interval=T / 8, formats="xyz|vtp",
                    fields=Fields.FORCES) as traj:
        traj.advance(T / 2)
        assert traj.frames == 5 and traj.next_time == pytest.approx(5 * T / 8, rel=1e-15)
        last = s.positions
    times, frames, species = read_xyz(tmp_path / "run.xyz")
    np.testing.assert_allclose(times, np.arange(5) * T / 8, rtol=1e-15, atol=1e-15 * T)
    np.testing.assert_array_equal(frames[-1], last)
    assert species == ["B"] * 4 + ["S"]
    assert (tmp_path / "run.pvd").exists() and (tmp_path / "run_000004.vtp").exists()


def test_params_and_refusals(small_scene, tmp_path):
    p = TrajectoryParams()
    assert p.formats == Format.XYZ | Format.VTP and p.fields == 0 and p.interval == 0
    assert "interval" in p.check()
    s, f, fl = small_scene
    run = ms.Stepper(s, f, fl)
    with pytest.raises(ms.MagswimError) as e:
        Trajectory(run, tmp_path / "run")  # no interval
    assert e.value.status is ms.Status.ERR_INVALID and "interval" in e.value.message
    with pytest.raises(ms.MagswimError) as e:
        Trajectory(run, tmp_path / "missing-dir" / "run", interval=1.0)
    assert e.value.status is ms.Status.ERR_IO and "missing-dir" in e.value.message


def test_vtp_encoding_by_name(small_scene, tmp_path):
    """"vtp|vtp_ascii" picks the text arrays; the default is the raw block."""
    s, f, fl = small_scene
    T = f.period
    for formats, marker in (("vtp", b'<AppendedData encoding="raw">'),
                            ("vtp|vtp_ascii", b'Name="Points" NumberOfComponents="3" format="ascii"')):
        run = ms.Stepper(s, f, fl)
        prefix = tmp_path / formats.replace("|", "_")
        with Trajectory(run, prefix, interval=T / 8, formats=formats) as traj:
            traj.advance(T / 8)
        with open(f"{prefix}_000001.vtp", "rb") as fh:
            assert marker in fh.read()
    with pytest.raises(ms.MagswimError) as e:
        Trajectory(ms.Stepper(s, f, fl), tmp_path / "bad", interval=1.0, formats="xyz|vtp_ascii")
    assert e.value.status is ms.Status.ERR_INVALID and "MS_TRAJ_VTP_ASCII" in e.value.message

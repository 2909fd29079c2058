"""The example programs' trajectories, run for real and read back with ASE
and VTK's XML reader.

examples/swim --output: frames fall at the fixed times k T / K of
--frames-per-period=K (under the default adaptive steps too), the format
follows the file name, both formats hold the same numbers, and the last
frame is the state the summary's U was measured on.

fig3_side_rotating_snapshots --trajectory: the frames are the snapshots of
its CSV (the same states, there relative to the spheres' midpoint).

Usage: test_example_trajectories.py PATH/TO/swim PATH/TO/fig3_side_rotating_snapshots
"""
import csv
import os
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

try:
    import numpy as np
    import ase.io
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
except ImportError as e:
    print(f"Bail out! {e}: install python3-ase and python3-vtk9 (.ci/deps.sh)")
    sys.exit(1)

SWIM = None
FIG3 = None
DIR = None
T = 2 * np.pi  # the field period in swim's units (times in 1/omega)


def swim(*args):
    """Runs one period of swim (it never converges in one: status 3) and
    returns its summary as a dict of strings."""
    p = subprocess.run([SWIM, "--periods=1", "--min-periods=2", "--quiet", *args],
                       capture_output=True, text=True, timeout=600)
    if p.returncode != 3:
        raise AssertionError(f"swim {' '.join(args)}: status {p.returncode}: {p.stderr}")
    return dict(line.split(" = ", 1) for line in p.stdout.splitlines())


def pvd_entries(path):
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


def read_vtp(path):
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        raise AssertionError(f"VTK could not read {path}")
    return r.GetOutput()


class SwimOutput(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.both = swim(f"--output={DIR}/both", "--frames-per-period=4",
                        "--output-fields=moments")

    def test_fixed_times_both_formats(self):
        self.assertEqual(self.both["frames"], "5")
        xyz = ase.io.read(f"{DIR}/both.xyz", index=":", format="extxyz")
        entries = pvd_entries(f"{DIR}/both.pvd")
        self.assertEqual(len(xyz), 5)
        self.assertEqual(len(entries), 5)
        for k, (a, (t, name)) in enumerate(zip(xyz, entries)):
            # t0 + k interval as the writer computes it, bit for bit
            self.assertEqual(a.info["Time"], k * (T / 4))
            self.assertEqual(t, a.info["Time"])
            pd = read_vtp(os.path.join(DIR, name))
            # both formats print every double exactly: the same numbers
            np.testing.assert_array_equal(vtk_to_numpy(pd.GetPoints().GetData()), a.positions)
            moment = vtk_to_numpy(pd.GetPointData().GetArray("moment"))
            np.testing.assert_array_equal(moment, a.arrays["moment"])
            # the beads are magnetised by the field (h0 = 1), the sphere not
            self.assertTrue((np.abs(moment[:-1]).max(axis=1) > 0).all())
            np.testing.assert_array_equal(moment[-1], 0.0)

    def test_last_frame_is_the_measured_state(self):
        # U = -(x_end - x_start) / (T L omega) of the sphere, started at the
        # origin: the last frame's sphere gives U to the 7 decimals printed
        last = ase.io.read(f"{DIR}/both.xyz", index=-1, format="extxyz")
        sphere = [i for i, s in enumerate(last.get_chemical_symbols()) if s == "S"]
        self.assertEqual(sphere, [len(last) - 1])
        L = float(self.both["L"])
        U = -last.positions[sphere[0], 0] / (T * L)
        self.assertLessEqual(abs(U - float(self.both["U"])), 0.5e-7 * (1 + 1e-6))

    def test_format_from_the_name(self):
        s = swim(f"--output={DIR}/only.xyz")
        # the default: 20 frames a period, at k T / 20
        self.assertEqual(s["frames"], "21")
        xyz = ase.io.read(f"{DIR}/only.xyz", index=":", format="extxyz")
        self.assertEqual([a.info["Time"] for a in xyz], [k * (T / 20) for k in range(21)])
        swim(f"--output={DIR}/para.pvd", "--frames-per-period=1")
        self.assertEqual([t for t, _ in pvd_entries(f"{DIR}/para.pvd")], [0.0, T])
        made = sorted(f for f in os.listdir(DIR) if f.startswith(("only", "para")))
        self.assertEqual(made, ["only.xyz", "para.pvd", "para_000000.vtp", "para_000001.vtp"])


class SnapshotTrajectory(unittest.TestCase):
    def test_frames_are_the_snapshots(self):
        out = os.path.join(DIR, "fig3")
        os.mkdir(out)
        # the shortest run the program allows: one period of pre-run, two
        # snapshot intervals (about 2 s of CPU)
        p = subprocess.run([FIG3, "--pre=1", "--snapshots=2", "--no-plot", "--quiet",
                            f"--out-dir={out}", f"--trajectory={out}/pair"],
                           capture_output=True, text=True, timeout=900)
        self.assertEqual(p.returncode, 0, p.stderr)
        frames = ase.io.read(f"{out}/pair.xyz", index=":", format="extxyz")
        entries = pvd_entries(f"{out}/pair.pvd")
        self.assertEqual(len(frames), 3)
        self.assertEqual([t for t, _ in entries], [a.info["Time"] for a in frames])
        with open(f"{out}/fig3.csv") as f:
            rows = list(csv.DictReader(f))
        t0 = frames[0].info["Time"]
        for k, a in enumerate(frames):
            # the writer's schedule is the snapshots': T / 2 apart
            self.assertAlmostEqual(a.info["Time"], t0 + k * T / 2, delta=1e-12 * T)
            mine = [r for r in rows if int(r["k"]) == k]
            self.assertEqual(len(mine), len(a))
            self.assertEqual([int(r["swimmer"]) for r in mine], list(a.arrays["swimmer"]))
            self.assertEqual([int(r["particle"]) for r in mine], list(a.arrays["particle"]))
            spheres = a.positions[np.array(a.get_chemical_symbols()) == "S"]
            self.assertEqual(len(spheres), 2)
            rel = a.positions - spheres.mean(axis=0)
            got = np.array([[float(r[c]) for c in "xyz"] for r in mine])
            # the CSV prints 6 decimals: half a unit of the last, plus the
            # rounding of the midpoint subtraction on coordinates of ~50 a
            np.testing.assert_allclose(rel, got, rtol=0, atol=0.5e-6 + 1e-12)
            vtp = read_vtp(os.path.join(out, entries[k][1]))
            np.testing.assert_array_equal(vtk_to_numpy(vtp.GetPoints().GetData()), a.positions)


def main():
    global SWIM, FIG3, DIR
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    SWIM, FIG3 = sys.argv[1:3]
    with tempfile.TemporaryDirectory() as d:
        DIR = d
        prog = unittest.main(argv=[sys.argv[0], "-v"], exit=False)
        return 0 if prog.result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())

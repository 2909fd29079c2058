"""Reads the trajectory files written by test_trajectory_write with readers
that share no code with the library: ASE's extended XYZ reader, VTK's
vtkXMLPolyDataReader, and the .pvd parsed as XML. Every frame is compared
with the state the writer program took from memory through the public
getters. Numbers are printed with 17 significant digits or stored as raw
doubles, so positions, axes, radii, times, moments, velocities and the
hydrodynamic force (minus the evaluated total force) must come back bit for
bit.

Usage: test_trajectory_read.py PATH/TO/test_trajectory_write [periodic|no-periodic]
(no-periodic: the library was built without the periodic backend)
"""
import os
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

try:
    import numpy as np
    import ase.io
    # vtkmodules: python3-vtk9's package, which python3-paraview also ships
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
except ImportError as e:  # a clear reason instead of a traceback
    print(f"Bail out! {e}: install python3-ase and python3-vtk9 (.ci/deps.sh)")
    sys.exit(1)

WRITER = None
DIR = None
PERIODIC = True


def meta(name):
    with open(os.path.join(DIR, name + ".meta")) as f:
        n, frames, status = f.read().split()
    return int(n), int(frames), status


def reference(name):
    """The state in memory per frame, as the writer program dumped it."""
    n, frames, _ = meta(name)
    raw = np.fromfile(os.path.join(DIR, name + ".ref"), dtype=np.float64)
    per = 31 * n + 1
    assert raw.size % per == 0, "reference file is not whole frames"
    out = []
    for k in range(raw.size // per):
        r = raw[k * per:(k + 1) * per]
        t, r = r[0], r[1:]
        cut = np.cumsum([3 * n, 9 * n, n, n, n, n, 3 * n, 3 * n, 3 * n, 3 * n])
        pos, axes, rad, swi, idx, kind, force, mom, vel, rot, _ = np.split(r, cut)
        out.append(dict(t=t, pos=pos.reshape(n, 3), axes=axes.reshape(n, 3, 3), radius=rad,
                        swimmer=swi.astype(int), particle=idx.astype(int),
                        kind=kind.astype(int), force=force.reshape(n, 3),
                        moment=mom.reshape(n, 3), velo=vel.reshape(n, 3),
                        omega=rot.reshape(n, 3)))
    return out


def read_vtp(path):
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        raise AssertionError(f"VTK could not read {path}")
    return r.GetOutput()


def pvd_entries(name):
    """(time, file) pairs of the .pvd, in order."""
    root = ET.parse(os.path.join(DIR, name + ".pvd")).getroot()
    assert root.tag == "VTKFile" and root.get("type") == "Collection"
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


class Trajectories(unittest.TestCase):
    def check_xyz(self, name, fields, box=None):
        ref = reference(name)
        frames = ase.io.read(os.path.join(DIR, name + ".xyz"), index=":", format="extxyz")
        self.assertEqual(len(frames), len(ref))
        for a, r in zip(frames, ref):
            self.assertEqual(a.info["Time"], r["t"])
            np.testing.assert_array_equal(a.positions, r["pos"])
            np.testing.assert_array_equal(a.arrays["radius"], r["radius"])
            np.testing.assert_array_equal(a.arrays["swimmer"], r["swimmer"])
            np.testing.assert_array_equal(a.arrays["particle"], r["particle"])
            # species: B for a bead, S for the tethered sphere
            self.assertEqual(a.get_chemical_symbols(),
                             ["S" if k else "B" for k in r["kind"]])
            for j, ax in enumerate(("axis_t", "axis_p", "axis_q")):
                np.testing.assert_array_equal(a.arrays[ax], r["axes"][:, j, :])
            if box is None:
                self.assertFalse(a.pbc.any())
                self.assertEqual(a.cell.volume, 0.0)
            else:
                self.assertTrue(a.pbc.all())
                np.testing.assert_array_equal(a.cell.array, np.diag(box))
            self.check_fields(a.arrays, r, fields)

    def check_fields(self, arrays, r, fields):
        """The optional columns against the evaluation at the same state."""
        names = {"moment", "f_mag", "f_elas", "f_hydro", "velo", "omega"}
        self.assertEqual(names & set(arrays), set(fields))
        for key in ("moment", "velo", "omega"):
            if key in fields:
                np.testing.assert_array_equal(arrays[key], r[key])
        if "f_hydro" in fields:
            np.testing.assert_array_equal(arrays["f_hydro"], -r["force"])
            # magnetic and elastic parts are evaluated apart; their sum is
            # the total force up to the rounding of one addition of terms of
            # size |f_mag| (a few ulps: 1e-14 of the largest force)
            scale = np.abs(arrays["f_mag"]).max()
            np.testing.assert_allclose(arrays["f_mag"] + arrays["f_elas"], r["force"],
                                       rtol=0, atol=1e-14 * scale)
            # the sphere carries no moment and feels no magnetic force
            np.testing.assert_array_equal(arrays["f_mag"][r["kind"] == 1], 0.0)

    def check_vtk(self, name, fields):
        ref = reference(name)
        entries = pvd_entries(name)
        self.assertEqual(len(entries), len(ref))
        for k, ((t, fname), r) in enumerate(zip(entries, ref)):
            self.assertEqual(t, r["t"])
            self.assertEqual(fname, f"{name}_{k:06d}.vtp")
            pd = read_vtp(os.path.join(DIR, fname))
            n = len(r["radius"])
            self.assertEqual(pd.GetNumberOfPoints(), n)
            self.assertEqual(pd.GetNumberOfVerts(), n)
            # links: within each swimmer, each particle to the next
            self.assertEqual(pd.GetNumberOfLines(), n - (r["swimmer"].max() + 1))
            np.testing.assert_array_equal(vtk_to_numpy(pd.GetPoints().GetData()), r["pos"])
            t_field = pd.GetFieldData().GetArray("TimeValue")
            self.assertEqual(t_field.GetValue(0), r["t"])
            point = pd.GetPointData()
            arrays = {point.GetArrayName(i): vtk_to_numpy(point.GetArray(i))
                      for i in range(point.GetNumberOfArrays())}
            # the glyph filter's defaults: radius the active scalars, axis_t the vectors
            self.assertEqual(point.GetScalars().GetName(), "radius")
            self.assertEqual(point.GetVectors().GetName(), "axis_t")
            np.testing.assert_array_equal(arrays["radius"], r["radius"])
            np.testing.assert_array_equal(arrays["swimmer"], r["swimmer"])
            np.testing.assert_array_equal(arrays["particle"], r["particle"])
            np.testing.assert_array_equal(arrays["kind"], r["kind"])
            for j, ax in enumerate(("axis_t", "axis_p", "axis_q")):
                np.testing.assert_array_equal(arrays[ax], r["axes"][:, j, :])
            self.check_fields(arrays, r, fields)
            lines = vtk_to_numpy(pd.GetLines().GetConnectivityArray()).reshape(-1, 2)
            self.assertTrue((r["swimmer"][lines[:, 0]] == r["swimmer"][lines[:, 1]]).all())
            self.assertTrue((lines[:, 1] == lines[:, 0] + 1).all())

    def test_free_xyz(self):
        self.check_xyz("free", ["moment", "f_mag", "f_elas", "f_hydro", "velo", "omega"])

    def test_free_vtk(self):
        self.check_vtk("free", ["moment", "f_mag", "f_elas", "f_hydro", "velo", "omega"])

    def test_ascii_vtk(self):
        """MS_TRAJ_VTP_ASCII: the same values from ASCII arrays, which the
        default's raw appended block does not use, and the reverse."""
        fields = ["moment", "f_mag", "f_elas", "f_hydro", "velo", "omega"]
        self.check_vtk("ascii", fields)
        with open(os.path.join(DIR, "ascii_000001.vtp"), "rb") as f:
            text = f.read()
        self.assertNotIn(b"AppendedData", text)
        self.assertNotIn(b'format="appended"', text)
        with open(os.path.join(DIR, "free_000001.vtp"), "rb") as f:
            raw = f.read()
        self.assertIn(b'<AppendedData encoding="raw">', raw)
        self.assertEqual(raw.count(b'format="ascii"'), 1)  # the TimeValue only
        self.assertLess(len(raw), len(text))

    def test_frames_at_output_times(self):
        """Frames fall on t0 + k T / 20 as the library computes them."""
        ref = reference("free")
        T = 2 * np.pi
        for k, r in enumerate(ref):
            self.assertEqual(r["t"], 0.375 + k * (T / 20))

    def test_periodic_lattice(self):
        if not PERIODIC:
            self.skipTest("built without the periodic backend")
        self.check_xyz("periodic", [], box=[24.5, 20.25, 20.75])
        self.check_vtk("periodic", [])

    def test_failed_run_keeps_whole_frames(self):
        n, frames, status = meta("failed")
        self.assertEqual(status, "MS_ERR_CALLBACK")
        # the field fails between frames 6 and 7: frames 0..6 stay, whole
        self.assertEqual(frames, 7)
        self.assertEqual(len(reference("failed")), frames)
        self.check_xyz("failed", ["moment"])
        self.check_vtk("failed", ["moment"])
        # no file beyond the frames the index names
        vtps = sorted(f for f in os.listdir(DIR) if f.startswith("failed_"))
        self.assertEqual(vtps, [f"failed_{k:06d}.vtp" for k in range(frames)])


def main():
    global WRITER, DIR, PERIODIC
    if len(sys.argv) not in (2, 3):
        print(__doc__)
        return 2
    WRITER = sys.argv[1]
    PERIODIC = len(sys.argv) < 3 or sys.argv[2] != "no-periodic"
    with tempfile.TemporaryDirectory() as d:
        DIR = d
        subprocess.run([WRITER, d] + sys.argv[2:], check=True)
        prog = unittest.main(argv=[sys.argv[0], "-v"], exit=False)
        return 0 if prog.result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())

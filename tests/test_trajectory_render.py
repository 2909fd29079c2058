"""docs/figures/trajectory_render.py on a short run of examples/swim: the
picture has the asked size and shows the beads (coloured pixels in the
scene's part of the window, not only in the legend), the script reports
every particle and frame, and an array the frames lack is refused by name.

    test_trajectory_render.py SWIM RENDER_SCRIPT XVFB_RUN
"""
import os
import subprocess
import sys
import tempfile

from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.util.numpy_support import vtk_to_numpy


def main():
    swim, script, xvfb = sys.argv[1:4]
    with tempfile.TemporaryDirectory() as d:
        prefix = os.path.join(d, 'run')
        # two periods do not converge the speed: swim's status 3, files whole
        sw = subprocess.run([swim, f'--output={prefix}', '--output-format=vtp',
                             '--output-fields=moments', '--periods=2', '--min-periods=2',
                             '--frames-per-period=8', '--quiet'],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        assert sw.returncode in (0, 3), sw.stderr
        png = os.path.join(d, 'out.png')
        w, h = 600, 350
        run = subprocess.run([xvfb, '-a', sys.executable, script, prefix + '.pvd', png,
                              '--frames=8', f'--size={w}x{h}', '--length-unit=bead radii'],
                             capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        # two periods of 8 frames and frame 0; the paper's swimmer has 15
        # beads and its sphere
        assert 'of 17, 16 particles' in run.stdout, run.stdout

        r = vtkPNGReader()
        r.SetFileName(png)
        r.Update()
        img = r.GetOutput()
        assert img.GetDimensions()[:2] == (w, h), img.GetDimensions()
        px = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3]
        px = px.astype(int)
        # saturated pixels: the beads' colour map and the legend; the rest
        # is white, black text and grey (the sphere, the earlier frames)
        sat = (px.max(axis=2) - px.min(axis=2)) > 100
        scene = sat[:, : int(0.8 * w)].sum()
        # 15 beads of radius 1 in a picture about 60 bead radii wide: each
        # covers some 20 pixels at least; a tenth of that is a safe floor
        assert scene > 15 * 2, scene
        assert sat[:, int(0.86 * w):].sum() > 0, 'no legend'

        bad = subprocess.run([xvfb, '-a', sys.executable, script, prefix + '.pvd', png,
                              '--field=no_such_array'], capture_output=True, text=True)
        assert bad.returncode != 0
        assert "no point array 'no_such_array'" in bad.stderr, bad.stderr
    print('ok')


if __name__ == '__main__':
    main()

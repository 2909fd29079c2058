#!/usr/bin/env python3
"""Renders a trajectory written by the library (a .pvd and its .vtp frames,
as `examples/swim --output=run` writes them) to a PNG, with VTK's own
offscreen rendering (Debian's python3-vtk9), as ParaView's Glyph filter
shows it: one sphere per particle at its radius, coloured by a point array,
the links as tubes, the earlier frames of the last field period as thin grey
lines, x and y axes with their lengths, a colour legend and the frame's time.

    xvfb-run -a python3 docs/figures/trajectory_render.py run.pvd out.png \\
        [--field=moment] [--frames=20] [--size=1200x700] [--length-unit=length]

--field names a point array of the frames (a 3-vector is shown by its
length; default: moment if the frames have it, else particle). --frames is
how many frames back the grey lines reach (a field period at the default 20
frames a period). Lengths are those of the run (bead radii for the paper's
units, as examples/swim uses them: --length-unit names them on the axes).
The tethered sphere, which has no moment, is grey. Debian's VTK draws through X: run it under xvfb-run on a machine
without a display.
"""
import argparse
import math
import os
import sys
import xml.etree.ElementTree as ET

from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkLookupTable
from vtkmodules.vtkFiltersCore import vtkGlyph3D, vtkTubeFilter
from vtkmodules.vtkFiltersSources import vtkSphereSource
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
from vtkmodules.vtkRenderingAnnotation import vtkCubeAxesActor, vtkScalarBarActor
from vtkmodules.vtkRenderingCore import (vtkActor, vtkPolyDataMapper, vtkRenderer,
                                         vtkRenderWindow, vtkTextActor,
                                         vtkWindowToImageFilter)
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the OpenGL back end)
import vtkmodules.vtkRenderingFreeType  # noqa: F401  (text)

UNITS = {'moment': 'field x length^3', 'f_mag': 'force', 'f_elas': 'force',
         'f_hydro': 'force', 'velo': 'length/time', 'omega': '1/time', 'radius': 'length'}


def frames_of(pvd):
    """(time, path) of each data set the .pvd lists, in its order."""
    root = ET.parse(pvd).getroot()
    base = os.path.dirname(os.path.abspath(pvd))
    return [(float(d.get('timestep')), os.path.join(base, d.get('file')))
            for d in root.iter('DataSet')]


def read_vtp(path):
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    poly = r.GetOutput()
    if poly.GetNumberOfPoints() == 0:
        sys.exit(f'trajectory_render: {path} has no points')
    return poly


def colour_array(poly, field):
    """The array to colour by, as one component (a vector's length)."""
    a = poly.GetPointData().GetArray(field)
    if a is None:
        names = [poly.GetPointData().GetArrayName(i)
                 for i in range(poly.GetPointData().GetNumberOfArrays())]
        sys.exit(f"trajectory_render: no point array '{field}' (the frames have {names})")
    out = vtkDoubleArray()
    out.SetName(field if a.GetNumberOfComponents() == 1 else f'|{field}|')
    for i in range(a.GetNumberOfTuples()):
        t = a.GetTuple(i)
        out.InsertNextValue(math.sqrt(sum(c * c for c in t)))
    poly.GetPointData().AddArray(out)
    return out.GetName()


def links_actor(poly, radius, rgb, opacity):
    tube = vtkTubeFilter()
    tube.SetInputData(poly)
    tube.SetRadius(radius)
    tube.SetNumberOfSides(12)
    m = vtkPolyDataMapper()
    m.SetInputConnection(tube.GetOutputPort())
    m.ScalarVisibilityOff()
    a = vtkActor()
    a.SetMapper(m)
    a.GetProperty().SetColor(*rgb)
    a.GetProperty().SetOpacity(opacity)
    return a


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('pvd')
    ap.add_argument('png')
    ap.add_argument('--field', default=None)
    ap.add_argument('--frames', type=int, default=20)
    ap.add_argument('--size', default='1200x700')
    ap.add_argument('--length-unit', default='length')
    args = ap.parse_args()
    width, height = (int(v) for v in args.size.split('x'))
    frames = frames_of(args.pvd)
    if not frames:
        sys.exit(f'trajectory_render: {args.pvd} lists no frames')
    t_last, last_path = frames[-1]
    poly = read_vtp(last_path)
    pd = poly.GetPointData()
    field = args.field or ('moment' if pd.GetArray('moment') is not None else 'particle')
    cname = colour_array(poly, field)
    # the colour range over the beads: the tethered sphere (kind 1) carries
    # no moment and is drawn in grey of its own
    kind = pd.GetArray('kind')
    vals = [pd.GetArray(cname).GetValue(i) for i in range(poly.GetNumberOfPoints())
            if kind is None or kind.GetValue(i) == 0]
    lo, hi = min(vals), max(vals)
    if hi <= lo:
        hi = lo + 1.0
    if kind is not None:
        for i in range(poly.GetNumberOfPoints()):
            if kind.GetValue(i) != 0:
                pd.GetArray(cname).SetValue(i, lo - (hi - lo))

    # the particles: a sphere of radius 1 scaled by each point's radius
    sphere = vtkSphereSource()
    sphere.SetRadius(1.0)
    sphere.SetThetaResolution(32)
    sphere.SetPhiResolution(24)
    glyph = vtkGlyph3D()
    glyph.SetInputData(poly)
    glyph.SetSourceConnection(sphere.GetOutputPort())
    glyph.SetInputArrayToProcess(0, 0, 0, 0, 'radius')  # scale
    glyph.SetInputArrayToProcess(3, 0, 0, 0, cname)     # colour
    glyph.SetScaleModeToScaleByScalar()
    glyph.SetScaleFactor(1.0)
    glyph.SetColorModeToColorByScalar()
    glyph.OrientOff()
    lut = vtkLookupTable()
    lut.SetHueRange(0.667, 0.0)  # blue (low) to red (high)
    lut.SetTableRange(lo, hi)
    lut.SetBelowRangeColor(0.7, 0.7, 0.7, 1.0)
    lut.UseBelowRangeColorOn()
    lut.Build()
    gm = vtkPolyDataMapper()
    gm.SetInputConnection(glyph.GetOutputPort())
    gm.SetLookupTable(lut)
    gm.SetScalarRange(lo, hi)
    gm.SetScalarModeToUsePointFieldData()
    gm.SelectColorArray(cname)
    beads = vtkActor()
    beads.SetMapper(gm)
    beads.GetProperty().SetSpecular(0.3)

    ren = vtkRenderer()
    ren.SetBackground(1, 1, 1)
    # the earlier frames of the last period, thin and grey, under the beads
    glyph.Update()
    b = list(glyph.GetOutput().GetBounds())
    for _, path in frames[-1 - args.frames:-1]:
        earlier = read_vtp(path)
        ren.AddActor(links_actor(earlier, 0.08, (0.55, 0.55, 0.55), 0.6))
        eb = earlier.GetBounds()
        for k in range(3):
            b[2 * k] = min(b[2 * k], eb[2 * k])
            b[2 * k + 1] = max(b[2 * k + 1], eb[2 * k + 1])
    ren.AddActor(links_actor(poly, 0.25, (0.2, 0.2, 0.2), 1.0))
    ren.AddActor(beads)

    bar = vtkScalarBarActor()
    bar.SetLookupTable(lut)
    unit = UNITS.get(field)
    bar.SetTitle(cname + (f'\n({unit})' if unit else ''))
    bar.SetNumberOfLabels(5)
    bar.SetLabelFormat('%.3g')
    bar.SetOrientationToVertical()
    bar.SetPosition(0.86, 0.12)
    bar.SetWidth(0.12)
    bar.SetHeight(0.72)
    bar.UnconstrainedFontSizeOn()
    bar.SetTextPad(6)
    for tp in (bar.GetTitleTextProperty(), bar.GetLabelTextProperty()):
        tp.SetColor(0, 0, 0)
        tp.ItalicOff()
        tp.ShadowOff()
        tp.BoldOff()
    bar.GetTitleTextProperty().SetFontSize(15)
    bar.GetLabelTextProperty().SetFontSize(15)
    ren.AddViewProp(bar)

    title = vtkTextActor()
    title.SetInput(f'{os.path.basename(last_path)}: t = {t_last:.4g}; spheres at their radius, '
                   f'beads coloured by {cname}; grey lines: the '
                   f'{min(args.frames, len(frames) - 1)} frames before')
    title.GetTextProperty().SetColor(0, 0, 0)
    title.GetTextProperty().SetFontSize(16)
    title.SetPosition(10, height - 28)
    ren.AddViewProp(title)

    # the view: down the z axis onto the plane of the beat, parallel projection
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(width, height)
    win.AddRenderer(ren)
    cam = ren.GetActiveCamera()
    cam.ParallelProjectionOn()
    ren.ResetCamera()
    cam.SetViewUp(0, 1, 0)
    ren.ResetCamera()
    # the data in the left three quarters with room for the axes' labels,
    # the legend on the right
    half_h = 0.5 * max((b[3] - b[2]) / 0.72, (b[1] - b[0]) / 0.66 * height / width)
    half_w = half_h * width / height
    cx = b[0] - 0.16 * 2 * half_w + half_w
    cy = 0.5 * (b[2] + b[3]) - 0.03 * 2 * half_h
    cam.SetFocalPoint(cx, cy, 0.5 * (b[4] + b[5]))
    cam.SetPosition(cx, cy, b[5] + 10 * (b[1] - b[0]))
    ren.ResetCameraClippingRange()
    cam.SetParallelScale(half_h)

    # axes with lengths on the swimmer's bounds (x and y; z is the beat's normal)
    axes = vtkCubeAxesActor()
    axes.SetBounds(b)
    axes.SetCamera(cam)
    axes.SetXTitle(f'x ({args.length_unit})')
    axes.SetYTitle(f'y ({args.length_unit})')
    axes.ZAxisVisibilityOff()
    axes.ZAxisLabelVisibilityOff()
    axes.ZAxisTickVisibilityOff()
    axes.ZAxisMinorTickVisibilityOff()
    axes.SetZTitle('')
    axes.SetFlyModeToOuterEdges()
    axes.DrawXGridlinesOff()
    axes.DrawYGridlinesOff()
    axes.SetUse2DMode(1)  # labels as screen text at their font size
    for i in range(3):
        for tp in (axes.GetTitleTextProperty(i), axes.GetLabelTextProperty(i)):
            tp.SetColor(0, 0, 0)
            tp.SetFontSize(15)
    for prop in (axes.GetXAxesLinesProperty(), axes.GetYAxesLinesProperty()):
        prop.SetColor(0, 0, 0)
    ren.AddViewProp(axes)

    win.Render()
    grab = vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.ReadFrontBufferOff()
    grab.Update()
    png = vtkPNGWriter()
    png.SetFileName(args.png)
    png.SetInputConnection(grab.GetOutputPort())
    png.Write()
    print(f'trajectory_render: {args.png}: frame t = {t_last:.6g} of {len(frames)}, '
          f'{poly.GetNumberOfPoints()} particles, {cname} from {lo:.4g} to {hi:.4g}')


if __name__ == '__main__':
    main()

#!/usr/bin/env python3
"""VTK's side of `volmr bench`: vtkFixedPointVolumeRayCastMapper (VTK's CPU ray caster) on the
same raw float32 volume, orbit, image size, sample distance and transfer function as VolMR.

The voxels come from --raw (the bench's per-frame runs) or from --nrrd, a raw NRRD file read by
vtkNrrdReader inside this process (the bench's whole-process runs, timed from outside, from
Python's start to the exit), or from --series, a text file listing raw NRRD files of the same
dims, one a line: frame i reads file i with vtkNrrdReader and renders it (the bench's time
series; the frames are the files, their reading timed with their render).

Prints one JSON object on stdout: {"vtk": version, "threads": n, "first": seconds, "frames": [...]}
(the first frame apart: it builds VTK's tables). Offscreen through EGL (set
VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow); see shared notes on how VTK was measured.

Framing matches VolMR's orthographic views: parallel projection, the volume's bounding sphere
(the box of voxel cells, dims x spacing) fills the image height, focal point at the box centre,
view direction (cos EL cos AZ, cos EL sin AZ, sin EL) turned about +z by orbit * i / frames.
Opacity is per unit distance of one world unit (SetScalarOpacityUnitDistance), as VolMR's
transfer function with unitDistance 1 and spacing 1; colour and opacity share the points.

Shaded DVR (--shade): vtkVolumeProperty ShadeOn with --ambient, --diffuse, --specular and
--specular-power, lit by the renderer's own light, which VTK makes when none is added: a white
headlight of intensity 1 at the camera (the direction of VolMR's default light); --light AZ,EL
replaces it by a camera light turned AZ degrees about the view's up and EL towards it. The
renderer lights both sides of a surface (TwoSidedLighting, VTK's default) unless --one-sided.
A transfer function with "gradientOpacity" points gets them as the property's gradient opacity.
"""
import argparse
import json
import math
import sys
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--raw", help="little-endian float32 voxels, x fastest")
    src.add_argument("--nrrd", help="a raw NRRD file (read by vtkNrrdReader; its dims and spacing win over --dims, --spacing)")
    src.add_argument("--series", help="a text file naming raw NRRD files, one a line: frame i reads and renders file i")
    ap.add_argument("--dims", required=True, help="X,Y,Z")
    ap.add_argument("--spacing", default="1,1,1")
    ap.add_argument("--mode", choices=["mip", "dvr"], required=True)
    ap.add_argument("--frames", type=int, default=36)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--step", type=float, default=1.0, help="sample distance in world units")
    ap.add_argument("--view", default="30,25", help="AZ,EL degrees")
    ap.add_argument("--orbit", type=float, default=360.0)
    ap.add_argument("--tf", required=True, help="VolMR transfer function JSON in value units")
    ap.add_argument("--png", help="also write the first frame to this PNG (to compare the framing with VolMR's)")
    ap.add_argument("--shade", action="store_true", help="shaded DVR (vtkVolumeProperty ShadeOn)")
    ap.add_argument("--ambient", type=float, default=0.1)
    ap.add_argument("--diffuse", type=float, default=0.7)
    ap.add_argument("--specular", type=float, default=0.2)
    ap.add_argument("--specular-power", type=float, default=10.0)
    ap.add_argument("--light", help="AZ,EL degrees relative to the view (default: a headlight)")
    ap.add_argument("--one-sided", action="store_true", help="light only the side of a surface facing the light")
    a = ap.parse_args()

    import numpy as np
    import vtk
    from vtk.util import numpy_support

    dims = [int(v) for v in a.dims.split(",")]
    spacing = [float(v) for v in a.spacing.split(",")]
    series = None
    if a.series:
        with open(a.series) as f:
            series = [line.strip() for line in f if line.strip()]
        if not series:
            sys.exit("%s names no NRRD files" % a.series)
        a.frames = len(series)

    def read_nrrd(path):
        reader = vtk.vtkNrrdReader()
        reader.SetFileName(path)
        reader.Update()
        out = reader.GetOutput()
        d = list(out.GetDimensions())
        if d[0] * d[1] * d[2] <= 0 or out.GetPointData().GetScalars() is None:
            sys.exit("%s: VTK read no voxels" % path)
        out.SetOrigin(0, 0, 0)
        return out

    if a.nrrd or series:
        img = read_nrrd(a.nrrd or series[0])
        dims = list(img.GetDimensions())
        spacing = list(img.GetSpacing())
        value_range = img.GetPointData().GetScalars().GetRange()
    else:
        data = np.fromfile(a.raw, dtype="<f4")
        if data.size != dims[0] * dims[1] * dims[2]:
            sys.exit("%s holds %d floats, dims need %d" % (a.raw, data.size, dims[0] * dims[1] * dims[2]))
        img = vtk.vtkImageData()
        img.SetDimensions(*dims)
        img.SetSpacing(*spacing)
        arr = numpy_support.numpy_to_vtk(data, deep=True, array_type=vtk.VTK_FLOAT)
        arr.SetName("v")
        img.GetPointData().SetScalars(arr)
        value_range = (float(data.min()), float(data.max()))

    with open(a.tf) as f:
        tf = json.load(f)
    if tf.get("space", "value") != "value":
        sys.exit("the bench gives transfer functions in value units")
    opacity = vtk.vtkPiecewiseFunction()
    color = vtk.vtkColorTransferFunction()
    for p in tf["points"]:
        opacity.AddPoint(p["value"], p["opacity"])
        color.AddRGBPoint(p["value"], *p["color"])
    prop = vtk.vtkVolumeProperty()
    prop.SetScalarOpacity(opacity)
    prop.SetColor(color)
    prop.SetInterpolationTypeToLinear()
    if a.shade:
        if a.mode != "dvr":
            sys.exit("--shade is for --mode dvr")
        prop.ShadeOn()
        prop.SetAmbient(a.ambient)
        prop.SetDiffuse(a.diffuse)
        prop.SetSpecular(a.specular)
        prop.SetSpecularPower(a.specular_power)
    else:
        prop.ShadeOff()
    if tf.get("gradientOpacity"):
        gradient = vtk.vtkPiecewiseFunction()
        for p in tf["gradientOpacity"]:
            gradient.AddPoint(p["magnitude"], p["opacity"])
        prop.SetGradientOpacity(gradient)
    if "scalarOpacityUnitDistance" in tf:
        # given in world units, as VTK takes it
        prop.SetScalarOpacityUnitDistance(float(tf["scalarOpacityUnitDistance"]))
    else:
        prop.SetScalarOpacityUnitDistance(float(tf.get("unitDistance", 1.0)) * min(spacing))

    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(img)
    mapper.SetBlendModeToMaximumIntensity() if a.mode == "mip" else mapper.SetBlendModeToComposite()
    mapper.SetAutoAdjustSampleDistances(0)
    mapper.SetLockSampleDistanceToInputSpacing(0)
    mapper.SetSampleDistance(a.step)
    mapper.SetImageSampleDistance(1.0)
    if a.mode == "mip":
        # MIP shows the maximum through a grey map over the value range, as VolMR's PNG does
        lo, hi = value_range
        opacity.RemoveAllPoints()
        opacity.AddPoint(lo, 1.0)
        opacity.AddPoint(hi, 1.0)
        color.RemoveAllPoints()
        color.AddRGBPoint(lo, 0, 0, 0)
        color.AddRGBPoint(hi, 1, 1, 1)

    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    ren = vtk.vtkRenderer()
    ren.AddVolume(volume)
    ren.SetBackground(0, 0, 0)
    rw = vtk.vtkRenderWindow()
    rw.SetOffScreenRendering(1)
    rw.AddRenderer(ren)
    rw.SetSize(a.size, a.size)
    ren.SetTwoSidedLighting(0 if a.one_sided else 1)
    if a.light:
        laz, lel = (math.radians(float(v)) for v in a.light.split(","))
        light = vtk.vtkLight()
        light.SetLightTypeToCameraLight()
        # camera coordinates: +z towards the viewer, +y the view's up
        light.SetPosition(math.cos(lel) * math.sin(laz), math.sin(lel), math.cos(lel) * math.cos(laz))
        light.SetFocalPoint(0, 0, 0)
        ren.AddLight(light)

    lo = [-0.5 * s for s in spacing]
    hi = [(d - 0.5) * s for d, s in zip(dims, spacing)]
    centre = [0.5 * (l + h) for l, h in zip(lo, hi)]
    radius = 0.5 * math.sqrt(sum((h - l) ** 2 for l, h in zip(lo, hi)))
    az0, el = (float(v) for v in a.view.split(","))
    cam = ren.GetActiveCamera()
    cam.ParallelProjectionOn()
    cam.SetParallelScale(radius)

    times = []
    for i in range(a.frames):
        az = math.radians(az0 + a.orbit * i / a.frames)
        e = math.radians(el)
        d = (math.cos(e) * math.cos(az), math.cos(e) * math.sin(az), math.sin(e))
        cam.SetFocalPoint(*centre)
        cam.SetPosition(*(c - 4 * radius * k for c, k in zip(centre, d)))
        cam.SetViewUp(0, 0, 1)
        ren.ResetCameraClippingRange()
        t0 = time.perf_counter()
        if series and i > 0:
            mapper.SetInputData(read_nrrd(series[i]))
        rw.Render()
        rw.WaitForCompletion()
        times.append(time.perf_counter() - t0)
        if i == 0 and a.png:
            grab = vtk.vtkWindowToImageFilter()
            grab.SetInput(rw)
            grab.Update()
            w = vtk.vtkPNGWriter()
            w.SetFileName(a.png)
            w.SetInputConnection(grab.GetOutputPort())
            w.Write()
    lights = ren.GetLights()
    lights.InitTraversal()
    light = lights.GetNextItem()
    lit = None
    if a.shade:
        lit = {"ambient": prop.GetAmbient(), "diffuse": prop.GetDiffuse(), "specular": prop.GetSpecular(),
               "specularPower": prop.GetSpecularPower(), "twoSided": bool(ren.GetTwoSidedLighting()),
               "lights": lights.GetNumberOfItems(),
               "light": "headlight" if light.LightTypeIsHeadlight() else "camera light" if light.LightTypeIsCameraLight()
               else "scene light", "intensity": light.GetIntensity()}
    json.dump({"vtk": vtk.vtkVersion.GetVTKVersion(), "threads": mapper.GetNumberOfThreads(), "first": times[0],
               "frames": times[1:], "shading": lit}, sys.stdout)
    print()


if __name__ == "__main__":
    main()

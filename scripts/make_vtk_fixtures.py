#!/usr/bin/env python3
"""Writes the VTK-made test files of src/test/resources/org/volmr/volume/vtk with VTK's own writers
(vtkXMLImageDataWriter, vtkMetaImageWriter), the oracle for VtiReaderTest and MetaImageReaderTest.

Run with a Python that has vtk and numpy (pip install vtk numpy), from the repository root:
    python3 scripts/make_vtk_fixtures.py
The image is 5 x 4 x 3 points, spacing 0.5 0.75 2, origin 1 2 3; its arrays:
    "density" int16   = x + 10 y + 100 z - 150
    "speed"   float32 = 0.5 x - y + z * z
"""
import os
import numpy as np
import vtk
from vtk.util import numpy_support as ns

out = os.path.join("src", "test", "resources", "org", "volmr", "volume", "vtk")
os.makedirs(out, exist_ok=True)
nx, ny, nz = 5, 4, 3
z, y, x = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
density = (x + 10 * y + 100 * z - 150).astype(np.int16).ravel()
speed = (0.5 * x - y + z * z).astype(np.float32).ravel()


def image(arrays):
    im = vtk.vtkImageData()
    im.SetDimensions(nx, ny, nz)
    im.SetSpacing(0.5, 0.75, 2)
    im.SetOrigin(1, 2, 3)
    for i, (name, data) in enumerate(arrays):
        a = ns.numpy_to_vtk(data, deep=1)
        a.SetName(name)
        if i == 0:
            im.GetPointData().SetScalars(a)
        else:
            im.GetPointData().AddArray(a)
    return im


def vti(name, arrays, mode, compress=False, encode=True, uint64=False, big=False):
    w = vtk.vtkXMLImageDataWriter()
    w.SetInputData(image(arrays))
    w.SetFileName(os.path.join(out, name))
    {"ascii": w.SetDataModeToAscii, "binary": w.SetDataModeToBinary, "appended": w.SetDataModeToAppended}[mode]()
    w.SetEncodeAppendedData(encode)
    if compress:
        w.SetCompressorTypeToZLib()
        w.SetBlockSize(64)  # several blocks and a partial last one
    else:
        w.SetCompressorTypeToNone()
    if uint64:
        w.SetHeaderTypeToUInt64()
    if big:
        w.SetByteOrderToBigEndian()
    assert w.Write() == 1, name


both = [("density", density), ("speed", speed)]
vti("ascii.vti", both, "ascii")
vti("binary.vti", both, "binary")
vti("binary-zlib.vti", both, "binary", compress=True)
vti("appended-raw.vti", both, "appended", encode=False)
vti("appended-base64.vti", both, "appended")
vti("appended-zlib-uint64.vti", both, "appended", compress=True, encode=False, uint64=True)
vti("appended-raw-bigendian.vti", both, "appended", encode=False, big=True)
vti("density-only.vti", [("density", density)], "appended", compress=True, encode=False)

# a turned grid: the Direction matrix's first column (0 1 0) is the x axis, as VTK maps indices
im = image([("density", density)])
im.SetDirectionMatrix(0, -1, 0, 1, 0, 0, 0, 0, 1)
p = [0.0, 0.0, 0.0]
im.TransformContinuousIndexToPhysicalPoint(1, 0, 0, p)
assert p == [1.0, 2.5, 3.0], p  # origin + 0.5 * (0, 1, 0)
w = vtk.vtkXMLImageDataWriter()
w.SetInputData(im)
w.SetFileName(os.path.join(out, "direction.vti"))
w.SetDataModeToAppended()
w.SetEncodeAppendedData(False)
w.SetCompressorTypeToNone()
assert w.Write() == 1

for name, compress in (("density.mhd", False), ("density-zlib.mhd", True)):
    w = vtk.vtkMetaImageWriter()
    w.SetInputData(image([("density", density)]))
    w.SetFileName(os.path.join(out, name))
    w.SetCompression(compress)
    w.Write()

#!/usr/bin/env python3
"""Writes the ITK-made MetaImage test files of src/test/resources/org/volmr/volume/itk with ITK's own
MetaIO writer (through SimpleITK), the oracle for MetaImageReaderTest's orientation and types.

Run with a Python that has SimpleITK and numpy (pip install SimpleITK numpy), from the repository root:
    python3 scripts/make_itk_fixtures.py
The image is 5 x 4 x 3 voxels, spacing 0.5 0.75 2, origin 1 2 3, direction (row-major)
0 -1 0 / 1 0 0 / 0 0 1; its voxels "density" int16 = x + 10 y + 100 z - 150 (as the VTK fixtures).
"""
import os
import numpy as np
import SimpleITK as sitk

out = os.path.join("src", "test", "resources", "org", "volmr", "volume", "itk")
os.makedirs(out, exist_ok=True)
nx, ny, nz = 5, 4, 3
z, y, x = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
density = (x + 10 * y + 100 * z - 150).astype(np.int16)
im = sitk.GetImageFromArray(density)  # numpy z, y, x: ITK x fastest
im.SetSpacing((0.5, 0.75, 2))
im.SetOrigin((1, 2, 3))
im.SetDirection((0, -1, 0, 1, 0, 0, 0, 0, 1))
# ITK maps index (1, 0, 0) to origin + 0.5 * the direction matrix's first column (0, 1, 0)
assert im.TransformIndexToPhysicalPoint((1, 0, 0)) == (1.0, 2.5, 3.0)
sitk.WriteImage(im, os.path.join(out, "turned.mha"))
sitk.WriteImage(im, os.path.join(out, "turned-zlib.mhd"), useCompression=True)
sitk.WriteImage(sitk.Cast(im, sitk.sitkFloat64), os.path.join(out, "turned-double.mha"))

#!/usr/bin/env python3
"""Writes VolMR's transfer-function presets from 3D Slicer's volume-rendering presets.

  scripts/slicer_presets.py [PRESETS_XML [OUT_DIR]]

PRESETS_XML is Slicer's Modules/Loadable/VolumeRendering/Resources/presets.xml (default: the copy
in src/test/resources/org/volmr/scene/slicer-presets.xml); OUT_DIR defaults to
src/main/resources/org/volmr/scene/presets. For each VolumeProperty it writes NAME.json, NAME its
name in lower case (CT-Bone -> ct-bone.json). index.json (names, units, sources, descriptions) is
kept by hand; the script says which presets it lacks.

Slicer's functions are flat lists: "N x0 y0 x1 y1 ..." for the scalar and gradient opacity and
"N x0 r0 g0 b0 ..." for colour, N the count of numbers that follow; Slicer fills VTK's functions
from them with the default midpoint 0.5 and sharpness 0 (linear between nodes) and clamps beyond
the ends, as VolMR's transfer functions do. VolMR's points carry colour and opacity together, so
the points are the union of both functions' nodes, each function interpolated (linearly) at the
other's nodes and taken constant beyond its ends; where a function has several nodes at one value
(a jump; Slicer nudges each later one up by the smallest double step), as many points share the
value, in order, the function with fewer nodes there repeating its last. The opacity unit
distance is vtkVolumeProperty's, which Slicer leaves at its default: 1 world unit (mm). Numbers
given in the file are written as read; interpolated ones as Python's shortest repr of the double."""

import json
import os
import sys
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
XML = os.path.join(ROOT, "src/test/resources/org/volmr/scene/slicer-presets.xml")
OUT = os.path.join(ROOT, "src/main/resources/org/volmr/scene/presets")


def nodes(text, width, what):
    """The nodes of a flat list: tuples of `width` numbers."""
    tok = text.split()
    n = int(tok[0])
    if n != len(tok) - 1 or n % width:
        sys.exit(f"{what}: says {n} numbers, holds {len(tok) - 1} (expected a multiple of {width})")
    v = [float(t) for t in tok[1:]]
    out = [tuple(v[i:i + width]) for i in range(0, n, width)]
    for a, b in zip(out, out[1:]):
        if b[0] < a[0]:
            sys.exit(f"{what}: node at {b[0]} after {a[0]}")
    return out


def at(fn, x):
    """Values of a piecewise-linear function (nodes (x, y...)) at x: constant beyond its ends."""
    if x <= fn[0][0]:
        return fn[0][1:]
    if x >= fn[-1][0]:
        return fn[-1][1:]
    for a, b in zip(fn, fn[1:]):
        if a[0] <= x < b[0]:
            t = (x - a[0]) / (b[0] - a[0])
            return tuple(ya + (yb - ya) * t for ya, yb in zip(a[1:], b[1:]))
    raise AssertionError(x)


def merged(color, opacity):
    """VolMR points (value, (r, g, b), a) giving both functions."""
    xs = sorted({n[0] for n in color} | {n[0] for n in opacity})
    out = []
    for x in xs:
        c = [n[1:] for n in color if n[0] == x]
        o = [n[1:] for n in opacity if n[0] == x]
        for j in range(max(len(c), len(o))):
            rgb = c[min(j, len(c) - 1)] if c else at(color, x)
            a = o[min(j, len(o) - 1)] if o else at(opacity, x)
            out.append((x, rgb, a[0]))
    return out


def convert(e):
    name = e.get("name")
    color = nodes(e.get("colorTransfer"), 4, name + " colorTransfer")
    opacity = nodes(e.get("scalarOpacity"), 2, name + " scalarOpacity")
    gradient = nodes(e.get("gradientOpacity"), 2, name + " gradientOpacity")
    if e.get("interpolation") != "1":
        sys.exit(f"{name}: interpolation {e.get('interpolation')}, VolMR's presets assume linear (1)")
    if e.get("shade") not in ("0", "1"):
        sys.exit(f"{name}: shade {e.get('shade')}, expected 0 or 1")
    tf = {
        "space": "value",
        "scalarOpacityUnitDistance": 1.0,
        "shade": e.get("shade") == "1",
        "shading": {k: float(e.get(k)) for k in ("ambient", "diffuse", "specular", "specularPower")},
        "gradientOpacity": [{"magnitude": g, "opacity": o} for g, o in gradient],
        "points": [{"value": x, "color": list(rgb), "opacity": a} for x, rgb, a in merged(color, opacity)],
    }
    return name.lower(), tf


def write(path, tf):
    """One field a line, one point a line."""
    lines = []
    for k, v in tf.items():
        if k in ("points", "gradientOpacity"):
            rows = ",\n".join("  " + json.dumps(p) for p in v)
            lines.append(f'"{k}": [\n{rows}\n]')
        else:
            lines.append(f'"{k}": {json.dumps(v)}')
    with open(path, "w", encoding="utf-8") as f:
        f.write("{\n" + ",\n".join(lines) + "\n}\n")


def main(argv):
    xml = argv[1] if len(argv) > 1 else XML
    out = argv[2] if len(argv) > 2 else OUT
    names = []
    for e in ET.parse(xml).getroot().iter("VolumeProperty"):
        name, tf = convert(e)
        write(os.path.join(out, name + ".json"), tf)
        names.append(name)
        print(f"{name}: {len(tf['points'])} points, shade {tf['shade']}")
    index = os.path.join(out, "index.json")
    if os.path.exists(index):
        with open(index, encoding="utf-8") as f:
            listed = {p["name"] for p in json.load(f)}
        missing = [n for n in names if n not in listed]
        if missing:
            print("not in index.json yet: " + ", ".join(missing))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

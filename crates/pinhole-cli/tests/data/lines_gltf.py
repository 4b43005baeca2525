"""Writes lines.gltf: a lit cube on a floor with points and lines over it
(every glTF primitive mode but fans and strips of triangles), for the
golden image `lines.raster.phong` and its ray-traced twin. Run from this
folder: python3 lines_gltf.py"""

import base64
import json
import math
import struct

bin_ = bytearray()
views, accessors, primitives = [], [], []


def add(data, fmt, count, type_, ctype, minmax=None):
    while len(bin_) % 4:
        bin_.append(0)
    raw = struct.pack("<" + fmt * len(data), *data)
    views.append({"buffer": 0, "byteOffset": len(bin_), "byteLength": len(raw)})
    bin_.extend(raw)
    acc = {"bufferView": len(views) - 1, "componentType": ctype, "count": count, "type": type_}
    if minmax:
        acc["min"], acc["max"] = minmax
    accessors.append(acc)
    return len(accessors) - 1


def vec3(points):
    flat = [c for p in points for c in p]
    lo = [min(p[i] for p in points) for i in range(3)]
    hi = [max(p[i] for p in points) for i in range(3)]
    return add(flat, "f", len(points), "VEC3", 5126, (lo, hi))


def colors(cs):
    return add([c for p in cs for c in p], "f", len(cs), "VEC3", 5126)


def indices(ix):
    return add(ix, "H", len(ix), "SCALAR", 5123)


def prim(mode, pos, material, idx=None, color=None, normal=None):
    p = {"attributes": {"POSITION": pos}, "mode": mode, "material": material}
    if idx is not None:
        p["indices"] = idx
    if color is not None:
        p["attributes"]["COLOR_0"] = color
    if normal is not None:
        p["attributes"]["NORMAL"] = normal
    primitives.append(p)


# Floor: a quad in y = 0 (TRIANGLES, indexed, with normals).
floor = [(-2.0, 0.0, -2.0), (-2.0, 0.0, 2.0), (2.0, 0.0, 2.0), (2.0, 0.0, -2.0)]
prim(4, vec3(floor), 0, indices([0, 1, 2, 0, 2, 3]), normal=vec3([(0.0, 1.0, 0.0)] * 4))

# Cube: 24 vertices, 6 faces (TRIANGLES, indexed).
cube, normals, ix = [], [], []
for axis in range(3):
    for sign in (-1.0, 1.0):
        n = [0.0, 0.0, 0.0]
        n[axis] = sign
        u = [0.0, 0.0, 0.0]
        u[(axis + 1) % 3] = 1.0
        v = [0.0, 0.0, 0.0]
        v[(axis + 2) % 3] = 1.0
        base = len(cube)
        for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            cube.append(tuple(0.5 * (n[i] + a * u[i] + b * v[i]) + (0.5 if i == 1 else 0.0) for i in range(3)))
            normals.append(tuple(n))
        quad = [base, base + 1, base + 2, base, base + 2, base + 3]
        if sign < 0:
            quad = [base, base + 2, base + 1, base, base + 3, base + 2]
        ix += quad
prim(4, vec3(cube), 1, indices(ix), normal=vec3(normals))

# The cube's bounding box, a little larger (LINES, indexed).
s = 0.62
box = [(x * s, 0.5 + y * s, z * s) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
edges = []
for i in range(8):
    for bit in (1, 2, 4):
        if not i & bit:
            edges += [i, i | bit]
prim(1, vec3(box), 2, indices(edges))

# A helix around the cube, rainbow-coloured (LINE_STRIP, no indices):
# hidden where it passes behind the cube.
helix, hues = [], []
for k in range(161):
    t = k / 160.0
    a = t * 3 * 2 * math.pi
    helix.append((0.95 * math.cos(a), 0.05 + 1.3 * t, 0.95 * math.sin(a)))
    h = t * 6.0
    rgb = [max(0.0, min(1.0, abs((h + o) % 6.0 - 3.0) - 1.0)) for o in (0.0, 4.0, 2.0)]
    hues.append(tuple(rgb))
prim(3, vec3(helix), 3, color=colors(hues))

# A circle on the floor (LINE_LOOP, indexed).
circle = [(1.6 * math.cos(2 * math.pi * k / 48), 0.001, 1.6 * math.sin(2 * math.pi * k / 48)) for k in range(48)]
prim(2, vec3(circle), 4, indices(list(range(48))))

# A grid of points just above the floor (POINTS, no indices).
dots = [(x * 0.25, 0.002, z * 0.25) for x in range(-7, 8) for z in range(-7, 8)]
prim(0, vec3(dots), 5)

# Points with indices: the box's corners, red.
prim(0, vec3(box), 6, indices(list(range(8))))

doc = {
    "asset": {"version": "2.0", "generator": "pinhole tests/data/lines_gltf.py"},
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"name": "root", "children": [1]}, {"name": "model", "mesh": 0, "rotation": [0.0, math.sin(0.2), 0.0, math.cos(0.2)]}],
    "meshes": [{"name": "lines over triangles", "primitives": primitives}],
    "materials": [
        {"name": "floor", "pbrMetallicRoughness": {"baseColorFactor": [0.1, 0.11, 0.13, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.8}},
        {"name": "cube", "pbrMetallicRoughness": {"baseColorFactor": [0.75, 0.3, 0.2, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5}},
        {"name": "box", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.85, 0.2, 1.0]}},
        {"name": "helix", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0]}},
        {"name": "circle", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.9, 1.0, 1.0]}},
        {"name": "dots", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.95, 0.6, 1.0]}},
        {"name": "corners", "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0]}, "emissiveFactor": [1.0, 0.1, 0.1]},
    ],
    "buffers": [{"byteLength": len(bin_), "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(bin_)).decode()}],
    "bufferViews": views,
    "accessors": accessors,
}
with open("lines.gltf", "w") as f:
    json.dump(doc, f, indent=1)
    f.write("\n")

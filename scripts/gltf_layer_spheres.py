#!/usr/bin/env python3
"""Writes glTF test scenes of spheres for the material extensions that Khronos' sample models
in ../shared/gltf do not cover: KHR_materials_sheen (rows of sheen roughness and colour) and
KHR_materials_iridescence (film thickness across, film index and base down).

    scripts/gltf_layer_spheres.py OUT_DIR

writes OUT_DIR/sheen_spheres.gltf and OUT_DIR/iridescence_spheres.gltf (docs/gltf-materials.md
shows them rendered)."""
import base64
import json
import math
import os
import struct
import sys


def sphere(n_phi=48, n_theta=24):
    pos, nrm, idx = [], [], []
    for i in range(n_theta + 1):
        t = math.pi * i / n_theta
        for j in range(n_phi + 1):
            p = 2 * math.pi * j / n_phi
            v = (math.sin(t) * math.cos(p), math.cos(t), math.sin(t) * math.sin(p))
            pos.append(v)
            nrm.append(v)
    for i in range(n_theta):
        for j in range(n_phi):
            a = i * (n_phi + 1) + j
            b = a + n_phi + 1
            idx += [a, a + 1, b, a + 1, b + 1, b]
    return pos, nrm, idx


def document(materials, columns):
    pos, nrm, idx = sphere()
    blob = b"".join(struct.pack("<3f", *p) for p in pos)
    nrm_off = len(blob)
    blob += b"".join(struct.pack("<3f", *n) for n in nrm)
    idx_off = len(blob)
    blob += b"".join(struct.pack("<I", i) for i in idx)
    doc = {
        "asset": {"version": "2.0", "generator": "durer scripts/gltf_layer_spheres.py"},
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": nrm_off},
                        {"buffer": 0, "byteOffset": nrm_off, "byteLength": idx_off - nrm_off},
                        {"buffer": 0, "byteOffset": idx_off, "byteLength": len(blob) - idx_off}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(pos), "type": "VEC3",
                       "min": [-1, -1, -1], "max": [1, 1, 1]},
                      {"bufferView": 1, "componentType": 5126, "count": len(nrm), "type": "VEC3"},
                      {"bufferView": 2, "componentType": 5125, "count": len(idx), "type": "SCALAR"}],
        "materials": materials,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": m}]}
                   for m in range(len(materials))],
        "nodes": [],
        "scenes": [{"nodes": []}],
        "scene": 0,
    }
    rows = (len(materials) + columns - 1) // columns
    for m in range(len(materials)):
        r, c = divmod(m, columns)
        doc["nodes"].append({"mesh": m, "translation": [2.2 * (c - (columns - 1) / 2), 2.2 * ((rows - 1) / 2 - r), 0]})
        doc["scenes"][0]["nodes"].append(m)
    used = sorted({e for m in materials for e in m.get("extensions", {})})
    doc["extensionsUsed"] = used
    return doc


def sheen_spheres():
    materials = []
    for colour in ([1.0, 1.0, 1.0], [1.0, 0.35, 0.2]):
        for roughness in (0.1, 0.3, 0.5, 0.8, 1.0):
            materials.append({
                "name": f"sheen r{roughness}",
                "pbrMetallicRoughness": {"baseColorFactor": [0.05, 0.05, 0.2, 1], "metallicFactor": 0,
                                         "roughnessFactor": 0.9},
                "extensions": {"KHR_materials_sheen": {"sheenColorFactor": colour,
                                                       "sheenRoughnessFactor": roughness}}})
    return document(materials, 5)


def iridescence_spheres():
    materials = []
    for base, metallic, film_ior in (([0.02, 0.02, 0.02], 0, 1.3), ([0.02, 0.02, 0.02], 0, 1.8),
                                     ([0.6, 0.6, 0.6], 1, 1.5)):
        for thickness in (0, 200, 300, 400, 600):
            materials.append({
                "name": f"film {thickness} nm ior {film_ior}",
                "pbrMetallicRoughness": {"baseColorFactor": base + [1], "metallicFactor": metallic,
                                         "roughnessFactor": 0.15},
                "extensions": {"KHR_materials_iridescence": {
                    "iridescenceFactor": 1.0, "iridescenceIor": film_ior,
                    "iridescenceThicknessMaximum": thickness}}})
    return document(materials, 5)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "."
    os.makedirs(out, exist_ok=True)
    for name, doc in (("sheen_spheres", sheen_spheres()), ("iridescence_spheres", iridescence_spheres())):
        with open(os.path.join(out, name + ".gltf"), "w") as f:
            json.dump(doc, f)


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Writes the height-field meshes of the ingest figures (docs/measurements.md, "Ingest speed"):
an N x N grid of vertices, 2 (N - 1)^2 triangles, as ASCII PLY, binary PLY, OBJ and glb.

    /usr/bin/python3 scripts/make_ingest_meshes.py 1415 OUT/grid4m      # 4.0 M triangles
    /usr/bin/python3 scripts/make_ingest_meshes.py 2237 OUT/grid10m     # 10.0 M triangles

Writes OUT/grid4m_ascii.ply, OUT/grid4m.ply, OUT/grid4m.obj and OUT/grid4m.glb.
"""
import array
import json
import math
import struct
import sys


def grid(n):
    verts = array.array("f")
    for j in range(n):
        for i in range(n):
            x, y = i / (n - 1), j / (n - 1)
            verts.extend((x, y, 0.05 * math.sin(20 * x) * math.sin(20 * y)))
    idx = array.array("I")
    for j in range(n - 1):
        for i in range(n - 1):
            a = j * n + i
            idx.extend((a, a + 1, a + n + 1, a, a + n + 1, a + n))
    return verts, idx


def ply_header(kind, vertices, faces):
    return (f"ply\nformat {kind} 1.0\nelement vertex {vertices}\nproperty float x\nproperty float y\n"
            f"property float z\nelement face {faces}\nproperty list uchar int vertex_indices\nend_header\n").encode()


def main():
    n, base = int(sys.argv[1]), sys.argv[2]
    verts, idx = grid(n)
    faces = len(idx) // 3
    with open(base + ".ply", "wb") as f:
        f.write(ply_header("binary_little_endian", n * n, faces))
        f.write(verts.tobytes())
        for k in range(0, len(idx), 3 * 4096):
            chunk = idx[k:k + 3 * 4096]
            f.write(b"".join(struct.pack("<Biii", 3, chunk[t], chunk[t + 1], chunk[t + 2]) for t in range(0, len(chunk), 3)))
    with open(base + "_ascii.ply", "wb") as f:
        f.write(ply_header("ascii", n * n, faces))
        f.write("".join(f"{verts[k]:.6g} {verts[k + 1]:.6g} {verts[k + 2]:.6g}\n" for k in range(0, len(verts), 3)).encode())
        f.write("".join(f"3 {idx[k]} {idx[k + 1]} {idx[k + 2]}\n" for k in range(0, len(idx), 3)).encode())
    with open(base + ".obj", "w") as f:
        f.write("".join(f"v {verts[k]:.6g} {verts[k + 1]:.6g} {verts[k + 2]:.6g}\n" for k in range(0, len(verts), 3)))
        f.write("".join(f"f {idx[k] + 1} {idx[k + 1] + 1} {idx[k + 2] + 1}\n" for k in range(0, len(idx), 3)))
    vb, ib = verts.tobytes(), idx.tobytes()
    doc = {"asset": {"version": "2.0"}, "buffers": [{"byteLength": len(vb) + len(ib)}],
           "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(vb)},
                           {"buffer": 0, "byteOffset": len(vb), "byteLength": len(ib)}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": n * n, "type": "VEC3",
                          "min": [0, 0, -0.05], "max": [1, 1, 0.05]},
                         {"bufferView": 1, "componentType": 5125, "count": len(idx), "type": "SCALAR"}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
           "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    binary = vb + ib + b"\0" * (-(len(vb) + len(ib)) % 4)
    with open(base + ".glb", "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(js) + 8 + len(binary)))
        f.write(struct.pack("<II", len(js), 0x4E4F534A) + js)
        f.write(struct.pack("<II", len(binary), 0x004E4942) + binary)


if __name__ == "__main__":
    main()

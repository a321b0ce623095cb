#!/usr/bin/env python3
"""Side by side for the docs: the peer's reference, durer's render, and durer diff's heat map.

    .peers/venv/bin/python scripts/peers/figure.py SCENE DURER_EXR HEATMAP_PNG OUT_PNG [--peer mitsuba|cycles]

DURER_EXR and HEATMAP_PNG are what `compare.py SCENE --keep DIR` leaves in DIR
(<scene>_durer_<integrator>.exr and <scene>_diff_noise_aware.png). Images are shown as sRGB,
clipped at 1, each scaled up 2x with nearest neighbours so pixels stay visible.
"""
import argparse
import os

import numpy as np

import mitsuba as mi  # noqa: E402

mi.set_variant("scalar_rgb")
HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "..", "tests", "data", "peers")


def srgb(linear):
    c = np.clip(linear, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)


def load_exr(path):
    return srgb(np.array(mi.Bitmap(path), dtype=np.float64)[..., :3])


def load_png(path):
    b = mi.Bitmap(path).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, srgb_gamma=True)
    return np.array(b, dtype=np.float64)[..., :3]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("durer_exr")
    ap.add_argument("heatmap_png")
    ap.add_argument("out_png")
    ap.add_argument("--peer", default="mitsuba")
    a = ap.parse_args()
    panels = [load_exr(os.path.join(DATA, f"{a.scene}_{a.peer}.exr")), load_exr(a.durer_exr), load_png(a.heatmap_png)]
    h = max(p.shape[0] for p in panels)
    gap = np.ones((h, 4, 3))
    row = []
    for p in panels:
        row += [p, gap]
    image = np.concatenate(row[:-1], axis=1)
    image = np.repeat(np.repeat(image, 2, axis=0), 2, axis=1)
    out = mi.Bitmap(image.astype(np.float32), mi.Bitmap.PixelFormat.RGB)
    out.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.UInt8, srgb_gamma=False).write(a.out_png)
    print(a.out_png)


if __name__ == "__main__":
    main()

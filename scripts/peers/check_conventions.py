#!/usr/bin/env python3
"""Checks by rendering that durer and Mitsuba read scripts/peers/scenes.py the same way.

  .peers/venv/bin/python scripts/peers/check_conventions.py DURER_BINARY

On small, quick renders of cornell_direct (Phong materials for durer, as today's Whitted
integrator reads them):
  - quad emission side: with edge_u and edge_v swapped the light, which fills a hole in the
    ceiling, faces out of the box, and the image must go dark in both renderers;
  - image orientation: the red wall (x = -1) is on the left of both images, the green one on
    the right;
  - framing: the two images' column and row profiles (each channel summed over the other
    axis, normalised) agree, which they would not with a different field of view or axis;
    checked on the square box and on rough_materials (2:1, the fov across the shorter axis)
    with every material made diffuse.
Prints what it measured; exit 1 if a check fails.
"""

import copy
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

SIZE = 48
SPP = 64


def flipped(s):
    f = copy.deepcopy(s)
    for light in f.lights:
        light.edge_u, light.edge_v = light.edge_v, light.edge_u
    return f


def main():
    import numpy as np
    import render_mitsuba
    import scenes

    if len(sys.argv) != 2:
        sys.exit(__doc__)
    durer = sys.argv[1]
    mi = render_mitsuba.import_mitsuba()
    work = tempfile.mkdtemp(prefix="durer-peers-check-")
    base = scenes.cornell_direct()
    base.width = base.height = SIZE

    def mitsuba(s):
        return render_mitsuba.render(mi, s, SPP, SIZE, SIZE, 1)[0].astype(np.float64)

    def durer_render(s, tag):
        path = os.path.join(work, tag + ".json")
        with open(path, "w") as f:
            json.dump(scenes.phong_scene(s), f)
        out = os.path.join(work, tag + ".exr")
        subprocess.run([durer, "render", path, "-o", out, "--spp", str(SPP)], check=True, capture_output=True)
        bitmap = mi.Bitmap(out)
        return np.array(bitmap, dtype=np.float64)[..., :3]

    failures = []
    images = {}
    for who, render in (("mitsuba", mitsuba), ("durer", lambda s: durer_render(s, "check"))):
        img = render(base)
        # Phong durer lacks 1/pi: compare shapes, not levels.
        images[who] = img
        dark = render(flipped(base)) if who == "mitsuba" else durer_render(flipped(base), "flipped")
        ratio = dark.mean() / img.mean()
        print(f"{who}: light turned to face out of the box: image mean {ratio:.5f} times that with it facing in")
        if ratio > 0.001:
            failures.append(f"{who}: the quad light does not emit from the side cross(edge_u, edge_v) only")
        third = SIZE // 3
        left, right = img[:, :third].reshape(-1, 3).mean(0), img[:, -third:].reshape(-1, 3).mean(0)
        print(f"{who}: left third RGB {left.round(4)}, right third RGB {right.round(4)}")
        if not (left[0] / left[1] > 1.5 and right[1] / right[0] > 1.5):
            failures.append(f"{who}: the red wall is not on the left and the green one on the right")

    def compare_profiles(pair, what):
        for axis, label in ((0, "columns"), (1, "rows")):
            profiles = [pair[w].sum(axis=axis) / pair[w].sum() for w in ("mitsuba", "durer")]
            worst = float(np.abs(profiles[0] - profiles[1]).max() / profiles[0].mean())
            print(f"{what} {label}: largest difference of the normalised profiles, over their mean: {worst:.3f}")
            if worst > 0.25:
                failures.append(f"{what}: the image {label} do not line up: framing differs")

    compare_profiles(images, "cornell_direct")
    wide = scenes.rough_materials()
    wide.width, wide.height = 2 * SIZE, SIZE
    wide.materials = {name: {"type": "diffuse", "reflectance": [0.5, 0.5, 0.5]} for name in wide.materials}
    wide.integrator, wide.emitters_visible = "direct", False  # what durer's Whitted integrator does
    wide_images = {"mitsuba": render_mitsuba.render(mi, wide, SPP, 2 * SIZE, SIZE, 1)[0].astype(np.float64),
                   "durer": durer_render(wide, "wide")}
    compare_profiles(wide_images, "rough_materials, all diffuse")

    for f in failures:
        print("FAIL: " + f)
    print("conventions match" if not failures else f"{len(failures)} check(s) failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

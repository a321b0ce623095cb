#!/usr/bin/env python3
"""Renders a peer scene with Blender's Cycles (scripts/peers/install-blender), as linear EXR.

  .peers/venv/bin/python scripts/peers/render_cycles.py SCENE [SCENE ...] [--spp 4096]
      [--size H] [--passes 16] [--variance] [--out DIR]

Blender builds and renders the scene (scripts/peers/cycles_scene.py, which says what is and
is not matched) in --passes independent passes; this script averages them with numpy and
writes <scene>_cycles.exr (and with --variance <scene>_cycles_variance.exr, the variance of
each pixel's estimate). Scenes whose materials Cycles 3.4 has or approximates (cycles_scene.py says how): cornell_direct, cornell_gi, environment_objects.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)


def main():
    import numpy as np
    import compare
    import scenes

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenes", nargs="+")
    ap.add_argument("--spp", type=int, default=4096)
    ap.add_argument("--size", type=int, help="image height (the width keeps the scene's aspect)")
    ap.add_argument("--passes", type=int, default=16)
    ap.add_argument("--variance", action="store_true")
    ap.add_argument("--out", default=os.path.join(REPO, "tests", "data", "peers"))
    ap.add_argument("--blender", default="blender")
    args = ap.parse_args()
    if args.spp % args.passes:
        sys.exit(f"--spp {args.spp} is not a multiple of --passes {args.passes}")
    per_pass = args.spp // args.passes
    os.makedirs(args.out, exist_ok=True)
    for name in args.scenes:
        s = scenes.scene(name)
        width, height = s.width, s.height
        if args.size:
            width, height = s.width * args.size // s.height, args.size
        suffix = "" if (width, height) == (s.width, s.height) else f"_{width}x{height}"
        with tempfile.TemporaryDirectory(prefix="durer-cycles-") as work:
            prefix = os.path.join(work, "pass_")
            seeds = [str(k) for k in range(args.passes)]
            start = time.monotonic()
            run = subprocess.run([args.blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                                  os.path.join(HERE, "cycles_scene.py"), "--", name, str(width), str(height),
                                  str(per_pass), *seeds, prefix], capture_output=True, text=True)
            seconds = time.monotonic() - start
            if run.returncode != 0:
                print((run.stdout + run.stderr)[-3000:], file=sys.stderr)
                sys.exit(f"render_cycles: blender exited {run.returncode}")
            passes = np.stack([compare.read_exr(f"{prefix}{k}.exr") for k in seeds])
        mean = passes.mean(axis=0)
        path = os.path.join(args.out, f"{name}_cycles{suffix}.exr")
        compare.write_exr(path, mean)
        if args.variance and args.passes > 1:
            compare.write_exr(os.path.join(args.out, f"{name}_cycles{suffix}_variance.exr"),
                              passes.var(axis=0, ddof=1) / args.passes)
        m = mean.reshape(-1, 3).mean(axis=0)
        version = next((line for line in run.stdout.splitlines() if line.startswith("Blender ")), "Blender")
        print(f"{name}: {width}x{height}, {args.spp} spp in {args.passes} passes, Cycles CPU ({version.strip()}): "
              f"{seconds:.1f} s wall; mean RGB {m[0]:.6f} {m[1]:.6f} {m[2]:.6f} -> {path}", flush=True)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Renders the Mitsuba 3 reference of a peer scene (scripts/peers/scenes.py) as linear EXR.

  .peers/venv/bin/python scripts/peers/render_mitsuba.py SCENE [SCENE ...] [--spp 4096]
      [--size 128 | --width W --height H] [--passes 16] [--out tests/data/peers] [--variance]

SCENE is a name from scenes.py or "all". The spp are split over --passes independent passes
(seeds 0 .. passes-1); the image is their mean, and with --variance the per-pixel variance of
that mean, estimated from the spread of the passes, goes to <scene>_mitsuba_variance.exr.
Writes <scene>_mitsuba.exr (at the scene's own size) or <scene>_mitsuba_<W>x<H>.exr.
Install Mitsuba first with scripts/peers/install-mitsuba.
"""

import argparse
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)

VARIANT = "llvm_ad_rgb"


def debian_libllvm():
    """Debian's libLLVM 19, which Dr.Jit's LLVM backend loads at run time."""
    try:
        files = subprocess.run(["dpkg", "-L", "libllvm19"], capture_output=True, text=True, check=True).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        return None
    libs = [f for f in files if os.path.basename(f).startswith("libLLVM") and ".so" in f and os.path.exists(f)]
    return sorted(libs, key=len)[-1] if libs else None


def import_mitsuba():
    # Must be set before drjit loads: with several libLLVMs installed it would pick its own.
    if "DRJIT_LIBLLVM_PATH" not in os.environ:
        lib = debian_libllvm()
        if lib:
            os.environ["DRJIT_LIBLLVM_PATH"] = lib
    try:
        import mitsuba as mi
    except ImportError:
        sys.exit("render_mitsuba: mitsuba is not importable: run scripts/peers/install-mitsuba and use "
                 ".peers/venv/bin/python")
    mi.set_variant(VARIANT)
    return mi


def render(mi, s, spp, width, height, passes):
    """Mean image and per-pixel variance of that mean, as numpy arrays (H, W, 3)."""
    import numpy as np
    import scenes

    if spp % passes:
        raise SystemExit(f"--spp {spp} is not a multiple of --passes {passes}")
    per_pass = spp // passes
    scene = mi.load_dict(scenes.mitsuba_scene(s, spp=per_pass, width=width, height=height))
    total = None
    total_sq = None
    for k in range(passes):
        img = np.array(mi.render(scene, spp=per_pass, seed=k), dtype=np.float64)
        total = img if total is None else total + img
        total_sq = img * img if total_sq is None else total_sq + img * img
    mean = total / passes
    if passes > 1:
        # Sample variance of the pass means, divided by the number of passes: the variance of
        # the final mean.
        variance = np.maximum(total_sq / passes - mean * mean, 0.0) * passes / (passes - 1) / passes
    else:
        variance = np.zeros_like(mean)
    return mean.astype(np.float32), variance.astype(np.float32)


def write_exr(mi, path, array):
    mi.Bitmap(array, mi.Bitmap.PixelFormat.RGB).write(path)


def main():
    import scenes

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenes", nargs="+", help=f"scene names ({', '.join(scenes.SCENES)}) or 'all'")
    ap.add_argument("--spp", type=int, default=4096)
    ap.add_argument("--size", type=int, help="scale the scene's size so that its height is this (e.g. 512)")
    ap.add_argument("--width", type=int)
    ap.add_argument("--height", type=int)
    ap.add_argument("--passes", type=int, default=16, help="independent passes the spp are split over (default 16)")
    ap.add_argument("--variance", action="store_true", help="also write <scene>_mitsuba_variance.exr")
    ap.add_argument("--out", default=os.path.join(REPO, "tests", "data", "peers"))
    args = ap.parse_args()

    names = list(scenes.SCENES) if args.scenes == ["all"] else args.scenes
    mi = import_mitsuba()
    os.makedirs(args.out, exist_ok=True)
    for name in names:
        s = scenes.scene(name)
        width, height = s.width, s.height
        if args.size:
            width, height = s.width * args.size // s.height, args.size
        if args.width or args.height:
            width, height = args.width or width, args.height or height
        suffix = "" if (width, height) == (s.width, s.height) else f"_{width}x{height}"
        start, start_cpu = time.monotonic(), time.process_time()
        mean, variance = render(mi, s, args.spp, width, height, args.passes)
        seconds, cpu_seconds = time.monotonic() - start, time.process_time() - start_cpu
        path = os.path.join(args.out, f"{name}_mitsuba{suffix}.exr")
        write_exr(mi, path, mean)
        if args.variance:
            write_exr(mi, os.path.join(args.out, f"{name}_mitsuba{suffix}_variance.exr"), variance)
        means = mean.reshape(-1, 3).mean(axis=0)
        print(f"{name}: {width}x{height}, {args.spp} spp in {args.passes} passes, {VARIANT}, "
              f"mitsuba {mi.__version__}: {seconds:.1f} s wall, {cpu_seconds:.1f} s CPU; mean RGB {means[0]:.6f} {means[1]:.6f} {means[2]:.6f} "
              f"-> {path}", flush=True)


if __name__ == "__main__":
    main()

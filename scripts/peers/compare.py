#!/usr/bin/env python3
"""Renders a peer scene with durer and compares it with the peer's reference.

  .peers/venv/bin/python scripts/peers/compare.py DURER_BINARY SCENE [--integrator whitted|path]
      [--spp N] [--max-depth D] [--phong] [--peer mitsuba|cycles] [--scene-file F.json]
      [--reference R.exr] [--scale S] [--keep DIR]

SCENE is a name from scripts/peers/scenes.py. durer renders tests/data/peers/SCENE.json (or
SCENE_phong.json with --phong: the same scene in the Phong materials today's Whitted integrator
reads) at the reference's size, with --variance-image. Reported: each channel's image mean
for both, durer / reference, the relative difference, the RMSE, then `durer diff` in its
threshold mode and in its noise-aware mode (z-tests of equal means; the variance of the
difference is durer's per-sample variance / spp plus the reference's variance image (R_variance.exr),
or, without that file, durer's per-sample variance with --test-spp and --reference-spp).

Exit status: 0 when every channel mean is within --mean-tolerance (default 0.5%, the
target) of the reference's, 1 otherwise, 2 on a usage or render error.
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
DATA = os.path.join(REPO, "tests", "data", "peers")
sys.path.insert(0, HERE)

REFERENCE_SPP = 4096  # of the committed references (tests/data/peers/README.md)


def read_exr(path):
    """An (H, W, 3) float64 numpy array of a linear image's RGB: through OpenImageIO's Python
    module where it is installed, else through Mitsuba's Bitmap (the peers' venv)."""
    import numpy as np
    try:
        import OpenImageIO as oiio
        inp = oiio.ImageInput.open(path)
        if inp is None:
            raise SystemExit(f"compare: cannot read {path}: {oiio.geterror()}")
        pixels = inp.read_image(format="float")
        inp.close()
        return np.asarray(pixels, dtype=np.float64)[..., :3]
    except ImportError:
        pass
    try:
        import mitsuba as mi
    except ImportError:
        raise SystemExit("compare: reading EXR needs OpenImageIO's Python module or Mitsuba (.peers/venv/bin/python)")
    if mi.variant() is None:
        mi.set_variant("scalar_rgb")
    bitmap = mi.Bitmap(path)
    return np.array(bitmap, dtype=np.float64)[..., :3]


def write_exr(path, array):
    import numpy as np
    array = np.ascontiguousarray(array, dtype=np.float32)
    try:
        import OpenImageIO as oiio
        out = oiio.ImageOutput.create(path)
        out.open(path, oiio.ImageSpec(array.shape[1], array.shape[0], 3, "float"))
        out.write_image(array)
        out.close()
        return
    except ImportError:
        pass
    import mitsuba as mi
    if mi.variant() is None:
        mi.set_variant("scalar_rgb")
    mi.Bitmap(array, mi.Bitmap.PixelFormat.RGB).write(path)


def main():
    import numpy as np
    import scenes

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("durer", help="the durer binary")
    ap.add_argument("scene", help=f"peer scene ({', '.join(scenes.SCENES)})")
    ap.add_argument("--integrator", choices=["whitted", "path"],
                    help="durer's integrator (default: whitted for direct-light scenes, path for the others)")
    ap.add_argument("--spp", type=int, default=1024, help="durer's samples per pixel (default 1024)")
    ap.add_argument("--max-depth", type=int,
                    help="passed to durer as --max-depth (default with --integrator path: the scene's "
                         "Mitsuba max_depth minus one, since durer counts bounces)")
    ap.add_argument("--phong", action="store_true", help="render SCENE_phong.json (durer's Phong materials)")
    ap.add_argument("--scene-file", help="durer scene to render instead of tests/data/peers/SCENE.json")
    ap.add_argument("--peer", choices=["mitsuba", "cycles"], default="mitsuba",
                    help="whose reference: tests/data/peers/SCENE_PEER.exr (default mitsuba)")
    ap.add_argument("--reference", help="reference image (default tests/data/peers/SCENE_PEER.exr)")
    ap.add_argument("--reference-spp", type=int, default=REFERENCE_SPP)
    ap.add_argument("--threads", type=int, help="passed to durer render --threads")
    ap.add_argument("--mean-tolerance", type=float, default=0.005,
                    help="largest relative difference of a channel mean that passes (default 0.005)")
    ap.add_argument("--scale", type=float, default=1.0,
                    help="multiply durer's image by this (its variance by the square) before comparing: "
                         "1/pi (0.3183099) shows whether a missing 1/pi is the whole difference")
    ap.add_argument("--keep", help="folder to keep durer's image, variance and diff heat maps in")
    args = ap.parse_args()

    s = scenes.scene(args.scene)
    integrator = args.integrator or ("whitted" if s.integrator == "direct" else "path")
    scene_file = args.scene_file or os.path.join(DATA, s.name + ("_phong" if args.phong else "") + ".json")
    reference = args.reference or os.path.join(DATA, f"{s.name}_{args.peer}.exr")
    for p in (args.durer, scene_file, reference):
        if not os.path.exists(p):
            print(f"compare: {p}: not found", file=sys.stderr)
            return 2

    ref = read_exr(reference)
    height, width = ref.shape[:2]
    work = args.keep or tempfile.mkdtemp(prefix="durer-peers-")
    os.makedirs(work, exist_ok=True)
    image = os.path.join(work, f"{s.name}_durer_{integrator}.exr")
    variance = os.path.join(work, f"{s.name}_durer_{integrator}_variance.exr")
    command = [args.durer, "render", scene_file, "-o", image, "--spp", str(args.spp), "--integrator", integrator,
               "--width", str(width), "--height", str(height), "--pixel-sampling", "uniform",
               "--filter", "box", "--variance-image", variance]
    # durer's path max_depth counts bounces; Mitsuba's max_depth counts vertices, one more.
    max_depth = args.max_depth if args.max_depth is not None else (s.max_depth - 1 if integrator == "path" else None)
    if max_depth is not None:
        command += ["--max-depth", str(max_depth)]
    if args.threads is not None:
        command += ["--threads", str(args.threads)]
    print("$ " + " ".join(command), flush=True)
    run = subprocess.run(command, capture_output=True, text=True)
    if run.returncode != 0:
        print(run.stdout + run.stderr, file=sys.stderr, end="")
        print(f"compare: durer render exited {run.returncode}", file=sys.stderr)
        return 2
    for line in (run.stdout + run.stderr).splitlines():
        if line.strip():
            print("  " + line)

    test = read_exr(image)
    if args.scale != 1.0:
        test = test * args.scale
        image = os.path.splitext(image)[0] + "_scaled.exr"
        write_exr(image, test)
        scaled_variance = os.path.splitext(variance)[0] + "_scaled.exr"
        write_exr(scaled_variance, read_exr(variance) * args.scale ** 2)
        variance = scaled_variance
        print(f"  durer's image scaled by {args.scale:g}")
    if test.shape != ref.shape:
        print(f"compare: durer's image is {test.shape}, the reference {ref.shape}", file=sys.stderr)
        return 2
    ref_mean = ref.reshape(-1, 3).mean(axis=0)
    test_mean = test.reshape(-1, 3).mean(axis=0)
    rmse = np.sqrt(((test - ref) ** 2).reshape(-1, 3).mean(axis=0))
    print(f"\n{s.name}: durer {integrator} {args.spp} spp ({os.path.relpath(scene_file, REPO)}) against "
          f"{os.path.relpath(reference, REPO)}, {width}x{height}"
          + (f", durer scaled by {args.scale:g}" if args.scale != 1.0 else ""))
    print(f"  {'channel':8} {'reference':>12} {'durer':>12} {'durer/ref':>10} {'rel. diff':>10} {'RMSE':>10}")
    passed = True
    for c, name in enumerate("RGB"):
        ratio = test_mean[c] / ref_mean[c] if ref_mean[c] != 0 else float("nan")
        rel = ratio - 1
        ok = abs(rel) <= args.mean_tolerance
        passed &= ok
        print(f"  {name:8} {ref_mean[c]:12.6f} {test_mean[c]:12.6f} {ratio:10.5f} {rel:+10.4%} {rmse[c]:10.6f}"
              f"{'' if ok else '  (beyond ' + format(args.mean_tolerance, '.1%') + ')'}")
    print(f"  image mean {'within' if passed else 'NOT within'} {args.mean_tolerance:.1%} per channel")

    # The noise-aware test needs each render's own noise. The reference's variance image (of its
    # pixel estimate, from its independent passes) and durer's (of one sample) make the
    # variance of the difference; without the former, durer diff is told the reference's spp
    # and takes durer's per-sample variance for it too, which is wrong wherever the two
    # renderers' estimators differ (durer's stratified light samples are far less noisy
    # than one emitter sample of Mitsuba's).
    reference_variance = os.path.splitext(reference)[0] + "_variance.exr"
    noise_args = ["--variance", variance, "--test-spp", str(args.spp), "--reference-spp", str(args.reference_spp)]
    if os.path.exists(reference_variance):
        combined = os.path.join(work, f"{s.name}_difference_variance.exr")
        write_exr(combined, read_exr(variance) / args.spp + read_exr(reference_variance))
        noise_args = ["--variance", combined]
        print(f"  noise-aware variance: durer's per-sample variance / {args.spp} + "
              f"{os.path.relpath(reference_variance, REPO)}")
    diffs = [
        ("threshold", [args.durer, "diff", reference, image,
                       "--diff-image", os.path.join(work, f"{s.name}_diff_threshold.png")]),
        ("noise-aware", [args.durer, "diff", reference, image, "--noise-aware", *noise_args,
                         "--diff-image", os.path.join(work, f"{s.name}_diff_noise_aware.png")]),
    ]
    for label, cmd in diffs:
        print(f"\n$ {' '.join(cmd)}", flush=True)
        d = subprocess.run(cmd, capture_output=True, text=True)
        print((d.stdout + d.stderr).rstrip())
        print(f"  (durer diff {label}: exit {d.returncode})")
    if args.keep:
        print(f"\nkept in {work}")
    else:
        shutil.rmtree(work, ignore_errors=True)
    return 0 if passed else 1


if __name__ == "__main__":
    sys.exit(main())

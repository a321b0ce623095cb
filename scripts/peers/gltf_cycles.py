"""durer's path tracer against Cycles on Khronos glTF models lit by the same environment.

Runs inside Blender (it drives durer itself):
  blender -b --factory-startup --python scripts/peers/gltf_cycles.py -- \
      --durer build/bin/durer --gltf-dir /path/to/glTF-Sample-Models --out /tmp/gltf_cycles \
      [--size 128] [--spp 256] [--images docs/images] [--appendix-b] [MODEL ...]

For each model (default: DamagedHelmet MetalRoughSpheresNoTextures), read from
GLTF_DIR/MODEL/glTF-Binary/MODEL.glb:
  1. imports it with Blender's glTF importer (glTF (x, y, z) -> Blender (x, -z, y)), frames it
     with one camera (computed from the imported bounds, in glTF coordinates), lights it only by
     assets/environments/sky_sun.exr (intensity 1) and renders it with Cycles (CPU, box filter
     1 px, no denoising, no clamping, no glossy filter, no light threshold, no adaptive sampling,
     view transform Standard, linear float EXR);
  2. writes a durer JSON scene with the same camera and environment: the model as a mesh shape
     from the file, which brings its materials but not its lights, so durer's three-point-light
     rig (added to an `include_gltf` scene without lights) is not there;
  3. renders it with durer's path integrator at the same size and samples per pixel;
  4. compares the channel means and writes Cycles | durer | heat map of the per-pixel relative
     difference (IMAGES/gltf_cycles_<model>.png when --images is given).

Environment mapping: durer's is Mitsuba 3's envmap (image top = +Y, u = 0 looking along -Z,
u = 1/4 along +X); Cycles' equirectangular lookup has u = 0 along -X, u = 1/4 along +Y, top = +Z.
With the importer's axis change, durer's mapping is Cycles' with the lookup direction turned
+90 degrees about Blender's Z (a Mapping node on the Generated coordinates). `--check-env`
renders the bare environment in six axis directions with both renderers to show it.
`--appendix-b` gives Cycles glTF's Appendix B material model built from nodes in place of the
importer's Principled BSDFs (untextured ones only: MetalRoughSpheresNoTextures), to separate
the material models' difference from the rest.

Depth: durer's --max-depth counts bounces with 1 = direct light only (pbrt-v4); Cycles'
max_bounces 0 is direct light only, so Cycles gets durer's max_depth minus one.
Environment lookups: nearest texel in both (Cycles' image node set to Closest); Cycles'
world importance map at the image's full resolution.
"""

import argparse
import array
import json
import math
import os
import subprocess
import sys
import time

import bpy
from mathutils import Matrix, Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cycles_settings import environment_world, unbiased_cycles  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ENV = os.path.join(REPO, "assets", "environments", "sky_sun.exr")
DURER_DEPTH = 8  # durer's default --max-depth


def gltf_to_blender(v):
    return Vector((v[0], -v[2], v[1]))


def blender_to_gltf(v):
    return [v[0], v[2], -v[1]]


def clear_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)


def set_world():
    # The lookup direction turned +90 degrees about Blender's Z (the module's docstring says why).
    scene = bpy.context.scene
    image = bpy.data.images.load(ENV, check_existing=True)
    scene.world = environment_world(ENV, (0.0, 0.0, math.radians(90.0)), interpolation="Closest",
                                    map_resolution=max(image.size[0], 1))


def set_camera(cam_from, cam_at, fov_deg):
    """cam_from, cam_at in glTF coordinates; up = glTF +Y = Blender +Z."""
    scene = bpy.context.scene
    cam_data = bpy.data.cameras.new("compare_camera")
    cam_data.lens_unit = "FOV"
    w, h = scene.render.resolution_x, scene.render.resolution_y
    cam_data.sensor_fit = "VERTICAL" if h <= w else "HORIZONTAL"
    cam_data.angle = math.radians(fov_deg)
    cam_data.clip_start = 1e-3
    cam_data.clip_end = 1e5
    cam = bpy.data.objects.new("compare_camera", cam_data)
    scene.collection.objects.link(cam)
    eye, target, up = gltf_to_blender(cam_from), gltf_to_blender(cam_at), Vector((0, 0, 1))
    forward = (target - eye).normalized()
    right = forward.cross(up).normalized()
    true_up = right.cross(forward)
    m = Matrix((right, true_up, -forward)).transposed().to_4x4()
    m.translation = eye
    cam.matrix_world = m
    scene.camera = cam


def set_render(size, spp, seed=0):
    scene = unbiased_cycles(size, size, spp, DURER_DEPTH - 1, seed)
    scene.render.threads_mode = "FIXED"
    scene.render.threads = 2


def render_cycles(path):
    bpy.context.scene.render.filepath = path
    t = time.time()
    bpy.ops.render.render(write_still=True)
    return time.time() - t


def import_model(glb):
    # Blender 3.4's importer uses numpy's old type aliases (np.bool), gone since numpy 1.24
    # (Debian 12 has 1.24): put them back for it.
    import numpy
    for name, t in (("bool", bool), ("int", int), ("float", float), ("object", object)):
        if name not in numpy.__dict__:
            setattr(numpy, name, t)
    bpy.ops.import_scene.gltf(filepath=glb)
    lo, hi = [1e30] * 3, [-1e30] * 3
    for obj in bpy.context.scene.objects:
        if obj.type == "LIGHT":
            obj.hide_render = True
        if obj.type != "MESH":
            continue
        for corner in obj.bound_box:
            p = obj.matrix_world @ Vector(corner)
            g = blender_to_gltf(p)
            lo = [min(a, b) for a, b in zip(lo, g)]
            hi = [max(a, b) for a, b in zip(hi, g)]
    return lo, hi


def appendix_b_materials():
    """Replaces each untextured Principled BSDF by glTF 2.0 Appendix B built from Cycles nodes:
    mix(metallic, dielectric, metal) with metal = Principled metallic 1 (GGX, Schlick's Fresnel
    on the base colour, as glTF's conductor_fresnel) and dielectric = mix(Fresnel(1.5), Lambert,
    white GGX) (the Fresnel node takes N.V where glTF takes V.H). Returns how many it replaced."""
    done = 0
    for mat in bpy.data.materials:
        if not mat.use_nodes:
            continue
        nodes, links = mat.node_tree.nodes, mat.node_tree.links
        for p in [n for n in nodes if n.type == "BSDF_PRINCIPLED"]:
            ins = p.inputs
            if any(ins[k].is_linked for k in ("Base Color", "Metallic", "Roughness", "Normal")):
                continue
            base = tuple(ins["Base Color"].default_value)
            metallic, rough = ins["Metallic"].default_value, ins["Roughness"].default_value
            outs = [l.to_socket for l in p.outputs["BSDF"].links]
            metal = nodes.new("ShaderNodeBsdfPrincipled")
            metal.inputs["Base Color"].default_value = base
            metal.inputs["Metallic"].default_value = 1.0
            metal.inputs["Roughness"].default_value = rough
            metal.distribution = "GGX"
            diff = nodes.new("ShaderNodeBsdfDiffuse")
            diff.inputs["Color"].default_value = base
            diff.inputs["Roughness"].default_value = 0.0
            gloss = nodes.new("ShaderNodeBsdfGlossy")
            gloss.distribution = "GGX"
            gloss.inputs["Color"].default_value = (1, 1, 1, 1)
            gloss.inputs["Roughness"].default_value = rough
            fres = nodes.new("ShaderNodeFresnel")
            fres.inputs["IOR"].default_value = 1.5
            diel = nodes.new("ShaderNodeMixShader")
            links.new(fres.outputs["Fac"], diel.inputs["Fac"])
            links.new(diff.outputs["BSDF"], diel.inputs[1])
            links.new(gloss.outputs["BSDF"], diel.inputs[2])
            final = nodes.new("ShaderNodeMixShader")
            final.inputs["Fac"].default_value = metallic
            links.new(diel.outputs["Shader"], final.inputs[1])
            links.new(metal.outputs["BSDF"], final.inputs[2])
            for sock in outs:
                links.new(final.outputs["Shader"], sock)
            nodes.remove(p)
            done += 1
    return done


def frame(lo, hi, fov_deg):
    """A camera in front (+Z), a little above and to the right, the bounding sphere filling the view."""
    c = [(a + b) / 2 for a, b in zip(lo, hi)]
    r = 0.5 * math.sqrt(sum((b - a) ** 2 for a, b in zip(lo, hi)))
    d = Vector((0.25, 0.3, 1.0)).normalized()
    dist = 0.8 * r / math.sin(math.radians(fov_deg) / 2)
    return [c[i] + dist * d[i] for i in range(3)], c


def read_exr(path):
    img = bpy.data.images.load(path, check_existing=False)
    w, h = img.size
    px = array.array("f", [0.0]) * (w * h * 4)
    img.pixels.foreach_get(px)
    bpy.data.images.remove(img)
    return w, h, px


def channel_means(w, h, px, mask=None):
    s, n = [0.0, 0.0, 0.0], 0
    for i in range(w * h):
        if mask is not None and not mask[i]:
            continue
        n += 1
        for k in range(3):
            s[k] += px[4 * i + k]
    return [v / max(n, 1) for v in s], n


def coverage_mask(path):
    """Pixels the model covers entirely: Cycles' alpha with a transparent film (primary rays only)."""
    scene = bpy.context.scene
    c = scene.cycles
    saved = (scene.render.film_transparent, c.samples, c.max_bounces)
    scene.render.film_transparent, c.samples, c.max_bounces = True, 64, 0
    render_cycles(path)
    scene.render.film_transparent, c.samples, c.max_bounces = saved
    w, h, px = read_exr(path)
    return [px[4 * i + 3] >= 0.999 for i in range(w * h)]


def srgb(v):
    v = min(max(v, 0.0), 1.0)
    return 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055


def heat(t):
    """Diverging map for t in [-1, 1]: blue (durer darker), white, red (durer brighter)."""
    t = min(max(t, -1.0), 1.0)
    if t >= 0:
        return (1.0, 1.0 - t, 1.0 - t)
    return (1.0 + t, 1.0 + t, 1.0)


def write_figure(path, w, h, ref, test, scale_range=0.5):
    """Cycles | durer | heat map of (durer - Cycles) / mean of the two, by luminance, +-scale_range."""
    gap = 2
    W = 3 * w + 2 * gap
    out = array.array("f", [1.0]) * (W * h * 4)
    lum = lambda p, i: 0.2126 * p[4 * i] + 0.7152 * p[4 * i + 1] + 0.0722 * p[4 * i + 2]
    for y in range(h):
        for x in range(w):
            i = y * w + x
            for panel, img in ((0, ref), (1, test)):
                o = 4 * (y * W + panel * (w + gap) + x)
                for k in range(3):
                    out[o + k] = srgb(img[4 * i + k])
                out[o + 3] = 1.0
            a, b = lum(ref, i), lum(test, i)
            rel = (b - a) / max(0.5 * (a + b), 1e-3)
            o = 4 * (y * W + 2 * (w + gap) + x)
            out[o:o + 3] = array.array("f", heat(rel / scale_range))
            out[o + 3] = 1.0
    img = bpy.data.images.new("figure", W, h, alpha=False, float_buffer=False)
    img.pixels.foreach_set(out)
    img.filepath_raw = path
    img.file_format = "PNG"
    img.save()
    bpy.data.images.remove(img)


def run_durer(durer, scene_json, out_exr, size, spp):
    cmd = ["nice", durer, "render", scene_json, "--integrator", "path", "--spp", str(spp),
           "--width", str(size), "--height", str(size), "--threads", "2", "-o", out_exr]
    t = time.time()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.time() - t, cmd


def check_env(args):
    """The bare environment seen along +-X, +-Y, +-Z (glTF axes) by both renderers."""
    rows = []
    for name, d in (("+X", (1, 0, 0)), ("-X", (-1, 0, 0)), ("+Y", (0, 1, 0.001)), ("-Y", (0, -1, 0.001)),
                    ("+Z", (0, 0, 1)), ("-Z", (0, 0, -1))):
        clear_scene()
        set_render(16, 16)
        bpy.context.scene.cycles.max_bounces = 0
        set_world()
        set_camera([0, 0, 0], list(d), 60.0)
        cyc = os.path.join(args.out, f"env_{name}_cycles.exr")
        render_cycles(cyc)
        up = [0, 0, 1] if abs(d[1]) > 0.5 else [0, 1, 0]
        scene = {"camera": {"from": [0, 0, 0], "at": list(d), "up": up, "fov": 60.0},
                 "environment": {"file": ENV, "intensity": 1}}
        js = os.path.join(args.out, f"env_{name}.json")
        with open(js, "w") as f:
            json.dump(scene, f)
        dur = os.path.join(args.out, f"env_{name}_durer.exr")
        run_durer(args.durer, js, dur, 16, 16)
        mc, md = channel_means(*read_exr(cyc))[0], channel_means(*read_exr(dur))[0]
        rows.append((name, mc, md))
    for name, mc, md in rows:
        print(f"ENV {name}: cycles " + " ".join(f"{v:.4f}" for v in mc) + " | durer " + " ".join(f"{v:.4f}" for v in md))


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="gltf_cycles.py")
    p.add_argument("models", nargs="*", default=["DamagedHelmet", "MetalRoughSpheresNoTextures"])
    p.add_argument("--durer", default=os.path.join(REPO, "build", "bin", "durer"))
    p.add_argument("--gltf-dir", default="/work/shared/gltf")
    p.add_argument("--out", default="/tmp/gltf_cycles")
    p.add_argument("--images", default="", help="folder for gltf_cycles_<model>.png")
    p.add_argument("--size", type=int, default=128)
    p.add_argument("--spp", type=int, default=256)
    p.add_argument("--fov", type=float, default=40.0)
    p.add_argument("--check-env", action="store_true")
    p.add_argument("--appendix-b", action="store_true",
                   help="Cycles with glTF's Appendix B from nodes in place of untextured Principled BSDFs")
    args = p.parse_args(argv)
    args.durer = os.path.abspath(args.durer)
    os.makedirs(args.out, exist_ok=True)
    if args.check_env:
        check_env(args)
        return
    results = []
    for model in args.models:
        glb = os.path.join(args.gltf_dir, model, "glTF-Binary", model + ".glb")
        clear_scene()
        set_render(args.size, args.spp)
        lo, hi = import_model(glb)
        cam_from, cam_at = frame(lo, hi, args.fov)
        if args.appendix_b:
            print(f"RESULT {model}: {appendix_b_materials()} Principled BSDFs replaced by Appendix B nodes", flush=True)
        set_world()
        set_camera(cam_from, cam_at, args.fov)
        cyc = os.path.join(args.out, f"{model}_cycles.exr")
        t_cycles = render_cycles(cyc)
        mask = coverage_mask(os.path.join(args.out, f"{model}_mask.exr"))
        scene = {"camera": {"from": cam_from, "at": cam_at, "up": [0, 1, 0], "fov": args.fov},
                 "environment": {"file": ENV, "intensity": 1},
                 "shapes": [{"type": "mesh", "file": glb}]}
        js = os.path.join(args.out, f"{model}.json")
        with open(js, "w") as f:
            json.dump(scene, f, indent=1)
        dur = os.path.join(args.out, f"{model}_durer.exr")
        t_durer, cmd = run_durer(args.durer, js, dur, args.size, args.spp)
        w, h, pc = read_exr(cyc)
        _, _, pd = read_exr(dur)
        (mc, _), (md, _) = channel_means(w, h, pc), channel_means(w, h, pd)
        (oc, n), (od, _) = channel_means(w, h, pc, mask), channel_means(w, h, pd, mask)
        rel = [(b - a) / a for a, b in zip(mc, md)]
        orel = [(b - a) / a for a, b in zip(oc, od)]
        results.append({"model": model, "camera_from": cam_from, "camera_at": cam_at, "fov": args.fov,
                        "cycles": mc, "durer": md, "relative": rel,
                        "model_pixels": n, "cycles_model": oc, "durer_model": od, "relative_model": orel,
                        "seconds_cycles": t_cycles, "seconds_durer": t_durer, "durer_command": " ".join(cmd)})
        if args.images:
            os.makedirs(args.images, exist_ok=True)
            suffix = "_appendix_b" if args.appendix_b else ""
            write_figure(os.path.join(args.images, f"gltf_cycles_{model}{suffix}.png"), w, h, pc, pd)
        print(f"RESULT {model}: cycles " + " ".join(f"{v:.5f}" for v in mc) + " | durer " +
              " ".join(f"{v:.5f}" for v in md) + " | (durer-cycles)/cycles " +
              " ".join(f"{100 * v:+.2f}%" for v in rel) + f" | {t_cycles:.0f} s, {t_durer:.0f} s", flush=True)
        print(f"RESULT {model} model pixels only ({n}): cycles " + " ".join(f"{v:.5f}" for v in oc) + " | durer " +
              " ".join(f"{v:.5f}" for v in od) + " | (durer-cycles)/cycles " +
              " ".join(f"{100 * v:+.2f}%" for v in orel), flush=True)
    with open(os.path.join(args.out, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    worst = max(abs(v) for r in results for v in r["relative"])
    worst_model = max(abs(v) for r in results for v in r["relative_model"])
    print(f"RESULT worst channel difference on the model's pixels {100 * worst_model:.2f}%")
    print(f"RESULT worst channel difference {100 * worst:.2f}% ({'within' if worst <= 0.02 else 'outside'} 2%)")


main()

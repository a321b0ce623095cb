"""Builds a peer scene (scripts/peers/scenes.py) in Blender and renders it with Cycles.

Runs inside Blender; scripts/peers/render_cycles.py calls it as
  blender -b --factory-startup --python scripts/peers/cycles_scene.py -- [--threads N] SCENE W H SPP SEED... OUT_PREFIX
and writes OUT_PREFIX<seed>.exr (linear RGBA float) for each seed.

What is matched and what is not (Cycles in Blender 3.4):
  - camera: angle = the scene's fov, sensor fit along the shorter image axis; box filter 1 px.
  - quads: a mesh face each; a quad light is a face with an Emission shader of strength 1 and
    colour = radiance (Cycles' mesh emission is radiance; it emits from both sides, which the
    scenes' lights, with nothing behind them, do not show). Hidden from camera rays where the
    scene says so.
  - diffuse: Diffuse BSDF, roughness 0 (Lambert). Glass: Glass BSDF, sharp, IOR as given;
    rough glass: Glass BSDF, GGX, roughness sqrt(alpha) (Cycles squares its roughness).
  - conductors with a complex index: Cycles 3.4 has none. They become a Principled BSDF,
    metallic 1, single-scattering GGX of roughness sqrt(alpha), base colour the conductor's
    reflectance at normal incidence ((n-1)^2 + k^2) / ((n+1)^2 + k^2) per channel: the same at
    normal incidence, but Principled's Fresnel towards grazing is its own (not the complex
    Fresnel), so gold at grazing angles differs. The speed comparison measures Cycles against
    its own converged image for this reason.
  - environment: the World's Environment Texture (equirectangular, linear, bilinear), its
    direction rotated by a Mapping node so that each world direction reads the texel durer and
    Mitsuba read (see world()); Background strength 1; Cycles' own world importance sampling.
  - spheres: UV spheres, 256 segments x 128 rings, smooth shaded: Cycles 3.4 has no analytic
    sphere for a mesh object, so silhouettes and refraction differ a little from the others'.
  - light transport: no clamping, no glossy filter, no light threshold, no adaptive sampling,
    no denoising; "direct" scenes: 0 bounces; "path": max_depth - 1 bounces of every kind.
"""

import math
import os
import sys
import time

import bpy
from mathutils import Matrix, Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import scenes  # noqa: E402
from cycles_settings import environment_world, unbiased_cycles  # noqa: E402


def material(name, m, emission=None):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    if emission is not None:
        node = nodes.new("ShaderNodeEmission")
        node.inputs["Color"].default_value = (*emission, 1.0)
        node.inputs["Strength"].default_value = 1.0
    elif m["type"] == "diffuse":
        node = nodes.new("ShaderNodeBsdfDiffuse")
        node.inputs["Color"].default_value = (*m["reflectance"], 1.0)
        node.inputs["Roughness"].default_value = 0.0
    elif m["type"] == "dielectric" and not m.get("alpha"):
        node = nodes.new("ShaderNodeBsdfGlass")
        node.distribution = "SHARP"
        node.inputs["IOR"].default_value = m["ior"]
        node.inputs["Color"].default_value = (1, 1, 1, 1)
    elif m["type"] == "dielectric":
        node = nodes.new("ShaderNodeBsdfGlass")
        node.distribution = "GGX"
        node.inputs["Roughness"].default_value = math.sqrt(m["alpha"])
        node.inputs["IOR"].default_value = m["ior"]
        node.inputs["Color"].default_value = (1, 1, 1, 1)
    elif m["type"] == "conductor" and "eta" in m and not m.get("alpha_u"):
        node = nodes.new("ShaderNodeBsdfPrincipled")
        node.distribution = "GGX"
        f0 = [((n - 1) ** 2 + k * k) / ((n + 1) ** 2 + k * k) for n, k in zip(m["eta"], m["k"])]
        node.inputs["Base Color"].default_value = (*f0, 1.0)
        node.inputs["Metallic"].default_value = 1.0
        node.inputs["Roughness"].default_value = math.sqrt(m.get("alpha", 0.0))
    else:
        raise SystemExit(f"cycles_scene: no Cycles 3.4 equivalent for material {name} ({m})")
    links.new(node.outputs[0], out.inputs["Surface"])
    return mat


def quad_object(name, corner, edge_u, edge_v, mat):
    c, u, v = Vector(corner), Vector(edge_u), Vector(edge_v)
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([c, c + u, c + u + v, c + v], [], [(0, 1, 2, 3)])
    mesh.materials.append(mat)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def world(s):
    """The scene's equirectangular environment as Cycles' World.

    durer and Mitsuba read world direction w at e = Rx(angle)^-1 w (the environment's frame, +Y
    up), at u = atan2(e.x, -e.z) / 2pi, v = acos(e.y) / pi from the image's top. Cycles' Environment
    Texture reads vector b at u = 1/2 - atan2(b.y, b.x) / 2pi, v = acos(b.z) / pi from the top. The
    two agree when b = (e.z, e.x, e.y), a cyclic permutation (a rotation), so the Mapping node
    rotates w by P * Rx(angle)^-1."""
    permute = Matrix(((0, 0, 1), (1, 0, 0), (0, 1, 0)))
    rotate = Matrix.Rotation(math.radians(s.environment_rotation_x), 3, "X").transposed()
    return environment_world(os.path.join(scenes.REPO, s.environment_file), (permute @ rotate).to_euler("XYZ"))


def build(s, width, height, spp, threads=0):
    scene = bpy.context.scene
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    scene.world = world(s) if s.environment_file else None  # None: a black background

    mats = {name: material(name, m) for name, m in s.materials.items()}
    for q in s.quads:
        quad_object(q.name, q.corner, q.edge_u, q.edge_v, mats[q.material])
    for i, sp in enumerate(s.spheres):
        bpy.ops.mesh.primitive_uv_sphere_add(segments=256, ring_count=128, radius=sp.radius, location=sp.center)
        obj = bpy.context.object
        obj.name = f"sphere_{i}"
        bpy.ops.object.shade_smooth()
        obj.data.materials.append(mats[sp.material])
    for i, l in enumerate(s.lights):
        obj = quad_object(f"light_{i}", l.corner, l.edge_u, l.edge_v, material(f"light_{i}", None, l.radiance))
        obj.visible_camera = s.emitters_visible

    cam_data = bpy.data.cameras.new("camera")
    cam_data.lens_unit = "FOV"
    cam_data.sensor_fit = "VERTICAL" if height <= width else "HORIZONTAL"
    cam_data.angle = math.radians(s.camera.fov)
    cam_data.clip_start = 1e-3
    cam = bpy.data.objects.new("camera", cam_data)
    scene.collection.objects.link(cam)
    eye, target, up = Vector(s.camera.origin), Vector(s.camera.target), Vector(s.camera.up)
    forward = (target - eye).normalized()
    right = forward.cross(up).normalized()
    true_up = right.cross(forward)
    # Blender's camera looks along its -Z, +Y up, +X right.
    m = Matrix((right, true_up, -forward)).transposed().to_4x4()
    m.translation = eye
    cam.matrix_world = m
    scene.camera = cam

    # Cycles' 0 bounces is direct light only; durer's max_depth counts one more.
    unbiased_cycles(width, height, spp, 0 if s.integrator == "direct" else s.max_depth - 1)
    if threads:
        scene.render.threads_mode = "FIXED"
        scene.render.threads = threads


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    threads = 0
    if argv[:1] == ["--threads"]:
        threads, argv = int(argv[1]), argv[2:]
    name, width, height, spp = argv[0], int(argv[1]), int(argv[2]), int(argv[3])
    seeds, prefix = [int(a) for a in argv[4:-1]], argv[-1]
    build(scenes.scene(name), width, height, spp, threads)
    for seed in seeds:
        bpy.context.scene.cycles.seed = seed
        bpy.context.scene.render.filepath = f"{prefix}{seed}.exr"
        # The render alone (Cycles' scene sync, BVH build and sampling; the EXR write is after it),
        # for scripts/peers/speed.py; process_time counts every thread of this process.
        start, start_cpu = time.monotonic(), time.process_time()
        bpy.ops.render.render(write_still=False)
        wall, cpu = time.monotonic() - start, time.process_time() - start_cpu
        bpy.data.images["Render Result"].save_render(bpy.context.scene.render.filepath)
        print(f"cycles_scene: seed {seed} render {wall:.3f} s (CPU {cpu:.3f} s)", flush=True)


main()

"""Builds a peer scene (scripts/peers/scenes.py) in Blender and renders it with Cycles.

Runs inside Blender; scripts/peers/render_cycles.py calls it as
  blender -b --factory-startup --python scripts/peers/cycles_scene.py -- SCENE W H SPP SEED... OUT_PREFIX
and writes OUT_PREFIX<seed>.exr (linear RGBA float) for each seed.

What is matched and what is not (Cycles in Blender 3.4):
  - camera: angle = the scene's fov, sensor fit along the shorter image axis; box filter 1 px.
  - quads: a mesh face each; a quad light is a face with an Emission shader of strength 1 and
    colour = radiance (Cycles' mesh emission is radiance; it emits from both sides, which the
    scenes' lights, with nothing behind them, do not show). Hidden from camera rays where the
    scene says so.
  - diffuse: Diffuse BSDF, roughness 0 (Lambert). Glass: Glass BSDF, sharp, IOR as given.
  - spheres: UV spheres, 256 segments x 128 rings, smooth shaded: Cycles 3.4 has no analytic
    sphere for a mesh object, so silhouettes and refraction differ a little from the others'.
  - conductors with a complex index: none in Cycles 3.4; scenes with them are refused.
  - light transport: no clamping, no glossy filter, no light threshold, no adaptive sampling,
    no denoising; "direct" scenes: 0 bounces; "path": max_depth - 1 bounces of every kind.
"""

import math
import os
import sys

import bpy
from mathutils import Matrix, Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import scenes  # noqa: E402
from cycles_settings import unbiased_cycles  # noqa: E402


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


def build(s, width, height, spp):
    scene = bpy.context.scene
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    scene.world = None  # black background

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


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    name, width, height, spp = argv[0], int(argv[1]), int(argv[2]), int(argv[3])
    seeds, prefix = [int(a) for a in argv[4:-1]], argv[-1]
    build(scenes.scene(name), width, height, spp)
    for seed in seeds:
        bpy.context.scene.cycles.seed = seed
        bpy.context.scene.render.filepath = f"{prefix}{seed}.exr"
        bpy.ops.render.render(write_still=True)


main()

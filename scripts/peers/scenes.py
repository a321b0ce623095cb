#!/usr/bin/env python3
"""Scenes for comparing durer with physically based peers, each written once here.

Every scene is a plain description (camera, materials, quads, spheres, quad lights, how it is
integrated) that two emitters turn into the same scene for two renderers:

  durer_scene(scene)    -> durer's JSON scene (a dict), with its typed materials
                           ("type": "diffuse" | "conductor" | "dielectric")
  phong_scene(scene)    -> the same in durer's older Phong materials ({"kd": 1, "color": ...}),
                           for the Whitted integrator before physical units; diffuse scenes only
  mitsuba_scene(scene)  -> a dict for Mitsuba 3's mi.load_dict (needs mitsuba imported and a
                           variant set)

Conventions matched (checked against io/json_scene_reader.cpp and renderer/camera.cpp):
  camera   durer's "fov" is the full angle, edge to edge, across the shorter image axis;
           Mitsuba's perspective sensor gets the same angle with fov_axis "smaller". Both look
           from `from` to `at` with `up`, image x to the viewer's right.
  quads    a quad is corner + s*edge_u + t*edge_v, s, t in [0, 1]. durer gets two triangles
           (corner, +u, +u+v) and (corner, +u+v, +v), so its geometric normal is
           cross(edge_u, edge_v); Mitsuba gets a `rectangle` whose to_world maps its [-1, 1]^2
           onto the quad, so its +z normal is the same cross(edge_u, edge_v).
  lights   a quad light emits radiance `radiance` from the side cross(edge_u, edge_v) points
           to, in durer (AreaLight.normal) and in Mitsuba (a rectangle's area emitter emits
           along its normal). In Mitsuba the light's rectangle is also a surface; it gets a
           black diffuse BSDF so that it reflects nothing. The scenes put their lights where
           nothing lies behind them (the box's light fills a hole in the ceiling), so that
           the light blocking rays in Mitsuba and not in durer makes no difference.
  spheres  analytic in both (durer's Sphere, Mitsuba's `sphere`).
  diffuse  Lambert, ρ/π; Mitsuba's diffuse is wrapped in `twosided` because durer shades
           both sides of a surface.
  filter   a box filter one pixel wide in both.

Run as a script to write the durer scenes into tests/data/peers/ (and print where they went).
"""

import json
import math
import os
import sys
from dataclasses import dataclass, field

# Gold as RGB complex index (eta + i k), given explicitly so that both renderers use the same
# numbers rather than each its own spectral table.
GOLD_ETA = [0.143119, 0.374957, 1.44248]
GOLD_K = [3.98316, 2.38572, 1.60322]


REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


@dataclass
class Camera:
    origin: list
    target: list
    up: list
    fov: float  # degrees, full angle across the shorter image axis


@dataclass
class Quad:
    corner: list
    edge_u: list
    edge_v: list
    material: str
    name: str = ""


@dataclass
class Sphere:
    center: list
    radius: float
    material: str


@dataclass
class QuadLight:
    corner: list
    edge_u: list
    edge_v: list
    radiance: list


@dataclass
class PeerScene:
    name: str
    camera: Camera
    materials: dict  # name -> durer material (the issue-18 schema)
    quads: list
    spheres: list
    lights: list
    # "direct": light reflected once (Mitsuba `direct`); "path": full global illumination.
    integrator: str
    max_depth: int  # Mitsuba's meaning: 1 = emitters seen directly, 2 = direct light, ...
    # Whether the camera sees the area lights themselves. False: Mitsuba hides them
    # (hide_emitters), as durer's Whitted integrator never shows an area light.
    emitters_visible: bool
    width: int = 128
    height: int = 128
    description: str = ""
    extra: dict = field(default_factory=dict)
    # An equirectangular environment: the image (relative to the repository), its intensity,
    # and a rotation about +X in degrees (Mitsuba's envmap and durer's share the mapping).
    environment_file: str = ""
    environment_rotation_x: float = 0.0


def _sub(a, b):
    return [x - y for x, y in zip(a, b)]


def _add(a, b):
    return [x + y for x, y in zip(a, b)]


def _scale(a, s):
    return [x * s for x in a]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _normalize(a):
    n = math.sqrt(sum(x * x for x in a))
    return [x / n for x in a]


# ------------------------------------------------------------------------------------------
# The scenes

# The Cornell box of assets/scenes/cornell_area.json: [-1, 1] x [-1, 1] x [0, 2], open towards
# the camera at y = -1, every wall's normal pointing into the box. The light fills a hole in
# the ceiling, in the ceiling's plane, as in the real Cornell box: nothing lies behind it, so
# whether a renderer's area light also blocks rays (Mitsuba's does, durer's Whitted lights do
# not) changes nothing, and a ray through the hole sees the light's front or black.
BOX_CAMERA = Camera(origin=[0, -3.9, 1], target=[0, 0, 1], up=[0, 0, 1], fov=40)
# 0.5 (x) by 0.4 (y), emitting downwards: cross(edge_u, edge_v) = -z.
BOX_LIGHT = QuadLight(corner=[-0.25, -0.2, 2], edge_u=[0, 0.4, 0], edge_v=[0.5, 0, 0], radiance=[15, 15, 15])
BOX_WALLS = [
    Quad([-1, -1, 0], [2, 0, 0], [0, 2, 0], "white", "floor"),
    # The ceiling around the light's hole, its normals down.
    Quad([-1, -1, 2], [0, 0.8, 0], [2, 0, 0], "white", "ceiling_front"),
    Quad([-1, 0.2, 2], [0, 0.8, 0], [2, 0, 0], "white", "ceiling_back"),
    Quad([-1, -0.2, 2], [0, 0.4, 0], [0.75, 0, 0], "white", "ceiling_left"),
    Quad([0.25, -0.2, 2], [0, 0.4, 0], [0.75, 0, 0], "white", "ceiling_right"),
    Quad([-1, 1, 0], [2, 0, 0], [0, 0, 2], "white", "back"),
    Quad([-1, -1, 0], [0, 2, 0], [0, 0, 2], "red", "left"),
    Quad([1, -1, 0], [0, 0, 2], [0, 2, 0], "green", "right"),
]
BOX_MATERIALS = {
    "white": {"type": "diffuse", "reflectance": [0.73, 0.73, 0.73]},
    "red": {"type": "diffuse", "reflectance": [0.63, 0.065, 0.05]},
    "green": {"type": "diffuse", "reflectance": [0.14, 0.45, 0.091]},
    "blue": {"type": "diffuse", "reflectance": [0.1, 0.2, 0.7]},
}


def cornell_direct():
    return PeerScene(
        name="cornell_direct",
        description="Cornell box, diffuse walls and two diffuse spheres, direct light only, light not seen",
        camera=BOX_CAMERA,
        materials=dict(BOX_MATERIALS),
        quads=list(BOX_WALLS),
        spheres=[Sphere([-0.4, 0.3, 0.4], 0.4, "blue"), Sphere([0.42, -0.3, 0.35], 0.35, "white")],
        lights=[BOX_LIGHT],
        integrator="direct",
        max_depth=2,
        emitters_visible=False,
    )


def cornell_direct_path():
    # The same direct light through the path integrator, which shows the light to the camera.
    s = cornell_direct()
    s.name = "cornell_direct_path"
    s.description = "Cornell box, diffuse surfaces, direct light only through durer's path integrator; light seen"
    s.integrator = "path"
    s.emitters_visible = True
    return s


def cornell_gi():
    materials = dict(BOX_MATERIALS)
    materials["glass"] = {"type": "dielectric", "ior": 1.5}
    return PeerScene(
        name="cornell_gi",
        description="Cornell box with a blue diffuse sphere and a glass sphere (index 1.5), full global illumination",
        camera=BOX_CAMERA,
        materials=materials,
        quads=list(BOX_WALLS),
        spheres=[Sphere([-0.4, 0.3, 0.4], 0.4, "blue"), Sphere([0.42, -0.3, 0.35], 0.35, "glass")],
        lights=[BOX_LIGHT],
        integrator="path",
        max_depth=16,
        emitters_visible=True,
    )


def rough_materials():
    materials = {
        "floor": {"type": "diffuse", "reflectance": [0.5, 0.5, 0.5]},
        "gold_005": {"type": "conductor", "alpha": 0.05, "eta": GOLD_ETA, "k": GOLD_K},
        "gold_020": {"type": "conductor", "alpha": 0.2, "eta": GOLD_ETA, "k": GOLD_K},
        "gold_050": {"type": "conductor", "alpha": 0.5, "eta": GOLD_ETA, "k": GOLD_K},
        "glass_010": {"type": "dielectric", "ior": 1.5, "alpha": 0.1},
        "glass_030": {"type": "dielectric", "ior": 1.5, "alpha": 0.3},
    }
    names = ["gold_005", "gold_020", "gold_050", "glass_010", "glass_030"]
    radius = 0.4
    spheres = [Sphere([-2.0 + i * 1.0, 0, radius], radius, n) for i, n in enumerate(names)]
    return PeerScene(
        name="rough_materials",
        description="GGX conductors (gold, alpha 0.05, 0.2, 0.5) and rough dielectrics (ior 1.5, alpha 0.1, 0.3) "
        "on a diffuse floor under a quad light",
        camera=Camera(origin=[0, -6, 2.2], target=[0, 0, 0.4], up=[0, 0, 1], fov=32),
        materials=materials,
        quads=[Quad([-4, -4, 0], [8, 0, 0], [0, 8, 0], "floor", "floor")],
        spheres=spheres,
        # 3 x 1.6 above the row on the camera's side, out of the camera's view, facing the spheres:
        # cross(edge_u, edge_v) = (0, 1.8, -4.5).
        lights=[QuadLight(corner=[-1.5, -1.5, 3.0], edge_u=[0, 1.5, 0.6], edge_v=[3.0, 0, 0], radiance=[6, 6, 6])],
        integrator="path",
        max_depth=16,
        emitters_visible=True,
        width=256,
        height=128,
    )


def environment_objects():
    materials = {
        "floor": {"type": "diffuse", "reflectance": [0.5, 0.5, 0.5]},
        "clay": {"type": "diffuse", "reflectance": [0.8, 0.5, 0.3]},
        "gold_020": {"type": "conductor", "alpha": 0.2, "eta": GOLD_ETA, "k": GOLD_K},
        "glass_030": {"type": "dielectric", "ior": 1.5, "alpha": 0.3},
    }
    radius = 0.45
    names = ["clay", "gold_020", "glass_030"]
    return PeerScene(
        name="environment_objects",
        description="a diffuse, a rough gold and a rough glass sphere on a diffuse floor, lit only by the "
        "procedural sky with its sun (assets/environments/sky_sun.exr), seen behind them",
        camera=Camera(origin=[0, -5, 1.6], target=[0, 0, 0.5], up=[0, 0, 1], fov=36),
        materials=materials,
        quads=[Quad([-3, -3, 0], [6, 0, 0], [0, 6, 0], "floor", "floor")],
        spheres=[Sphere([-1.2 + i * 1.2, 0, radius], radius, n) for i, n in enumerate(names)],
        lights=[],
        integrator="path",
        max_depth=16,
        emitters_visible=True,
        width=192,
        height=128,
        environment_file="assets/environments/sky_sun.exr",
        environment_rotation_x=90.0,
    )


SCENES = {s.name: s for s in (cornell_direct(), cornell_direct_path(), cornell_gi(), rough_materials(),
                              environment_objects())}


def scene(name):
    if name not in SCENES:
        raise SystemExit(f"unknown scene '{name}' ({', '.join(SCENES)})")
    return SCENES[name]


# ------------------------------------------------------------------------------------------
# durer

def _durer_document(s, materials):
    doc = {
        "camera": {"from": s.camera.origin, "at": s.camera.target, "up": s.camera.up, "fov": s.camera.fov},
        # No "integrator": scripts/peers/compare.py passes --integrator (whitted for the
        # direct-light scene, path for the others).
        "render": {"width": s.width, "height": s.height, "spp": 16},
        "background": [0, 0, 0],
        "materials": materials,
        "lights": [
            {"type": "quad", "corner": l.corner, "edge_u": l.edge_u, "edge_v": l.edge_v, "radiance": l.radiance}
            for l in s.lights
        ],
        "shapes": [],
    }
    if s.environment_file:
        doc["environment"] = {"file": os.path.relpath(os.path.join(REPO, s.environment_file), os.path.join(REPO, "tests", "data", "peers")),
                              "intensity": 1,
                              "rotation": {"axis": [1, 0, 0], "angle": s.environment_rotation_x}}
    if s.integrator == "path":
        # durer's max_depth counts bounces (pbrt-v4's meaning), Mitsuba's path vertices: one less.
        doc["render"]["integrator"] = "path"
        doc["render"]["max_depth"] = s.max_depth - 1
    for q in s.quads:
        p0, p1 = q.corner, _add(q.corner, q.edge_u)
        p2, p3 = _add(p1, q.edge_v), _add(q.corner, q.edge_v)
        doc["shapes"].append({"type": "mesh", "name": q.name, "positions": p0 + p1 + p2 + p3,
                              "indices": [0, 1, 2, 0, 2, 3], "material": q.material})
    for sp in s.spheres:
        doc["shapes"].append({"type": "sphere", "center": sp.center, "radius": sp.radius, "material": sp.material})
    return doc


def durer_scene(s):
    """The scene in durer's JSON, materials in the issue-18 schema."""
    return _durer_document(s, s.materials)


def phong_scene(s):
    """The scene with durer's Phong materials (kd 1, colour = reflectance): what today's Whitted
    integrator reads. Only diffuse materials have an equivalent."""
    materials = {}
    for name, m in s.materials.items():
        if m["type"] != "diffuse":
            raise ValueError(f"{s.name}: material '{name}' ({m['type']}) has no Phong equivalent")
        materials[name] = {"kd": 1.0, "color": m["reflectance"]}
    return _durer_document(s, materials)


# ------------------------------------------------------------------------------------------
# Mitsuba 3

def _rgb(v):
    return {"type": "rgb", "value": list(v)}


def mitsuba_bsdf(m):
    t = m["type"]
    if t == "diffuse":
        return {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": _rgb(m["reflectance"])}}
    if t == "conductor":
        alpha = m.get("alpha", 0.0)
        b = {"type": "conductor", "eta": _rgb(m["eta"]), "k": _rgb(m["k"])}
        if alpha > 0:
            b.update(type="roughconductor", distribution="ggx", alpha=alpha, sample_visible=True)
        return b
    if t == "dielectric":
        alpha = m.get("alpha", 0.0)
        # ext_ior 1 (vacuum): Mitsuba's default is air's 1.000277, durer's outside is 1.
        b = {"type": "dielectric", "int_ior": m["ior"], "ext_ior": 1.0}
        if alpha > 0:
            b.update(type="roughdielectric", distribution="ggx", alpha=alpha, sample_visible=True)
        return b
    raise ValueError(f"no Mitsuba equivalent for material type '{t}'")


def _rectangle_to_world(mi, corner, edge_u, edge_v):
    """The affine map taking Mitsuba's rectangle ([-1, 1]^2 at z = 0, normal +z) onto the quad
    corner + s edge_u + t edge_v, its z axis along cross(edge_u, edge_v)."""
    centre = _add(corner, _scale(_add(edge_u, edge_v), 0.5))
    n = _normalize(_cross(edge_u, edge_v))
    a, b = _scale(edge_u, 0.5), _scale(edge_v, 0.5)
    return mi.ScalarTransform4f([[a[0], b[0], n[0], centre[0]],
                                 [a[1], b[1], n[1], centre[1]],
                                 [a[2], b[2], n[2], centre[2]],
                                 [0, 0, 0, 1]])


def mitsuba_scene(s, spp=4096, width=None, height=None, seed=0):
    """A dict for mi.load_dict (mitsuba imported, variant set)."""
    import mitsuba as mi

    if s.integrator == "direct":
        integrator = {"type": "direct", "hide_emitters": not s.emitters_visible}
    else:
        integrator = {"type": "path", "max_depth": s.max_depth, "hide_emitters": not s.emitters_visible}
    d = {
        "type": "scene",
        "integrator": integrator,
        "sensor": {
            "type": "perspective",
            "fov": s.camera.fov,
            "fov_axis": "smaller",
            "to_world": mi.ScalarTransform4f().look_at(origin=s.camera.origin, target=s.camera.target, up=s.camera.up),
            "sampler": {"type": "independent", "sample_count": spp, "seed": seed},
            "film": {"type": "hdrfilm", "width": width or s.width, "height": height or s.height,
                     "pixel_format": "rgb", "rfilter": {"type": "box"}},
        },
    }
    for name, m in s.materials.items():
        d["bsdf_" + name] = dict(mitsuba_bsdf(m), id="bsdf_" + name)
    for i, q in enumerate(s.quads):
        d[f"quad_{i}_{q.name}"] = {"type": "rectangle", "to_world": _rectangle_to_world(mi, q.corner, q.edge_u, q.edge_v),
                                   "bsdf": {"type": "ref", "id": "bsdf_" + q.material}}
    for i, sp in enumerate(s.spheres):
        d[f"sphere_{i}"] = {"type": "sphere", "center": sp.center, "radius": sp.radius,
                            "bsdf": {"type": "ref", "id": "bsdf_" + sp.material}}
    if s.environment_file:
        d["environment"] = {"type": "envmap", "filename": os.path.join(REPO, s.environment_file),
                            "to_world": mi.ScalarTransform4f().rotate([1, 0, 0], s.environment_rotation_x)}
    for i, l in enumerate(s.lights):
        d[f"light_{i}"] = {"type": "rectangle", "to_world": _rectangle_to_world(mi, l.corner, l.edge_u, l.edge_v),
                           "bsdf": {"type": "diffuse", "reflectance": _rgb([0, 0, 0])},
                           "emitter": {"type": "area", "radiance": _rgb(l.radiance)}}
    return d


# ------------------------------------------------------------------------------------------

def write_durer_scenes(folder):
    os.makedirs(folder, exist_ok=True)
    written = []

    def put(filename, doc):
        path = os.path.join(folder, filename)
        with open(path, "w") as f:
            json.dump(doc, f, indent=1)
            f.write("\n")
        written.append(path)

    for s in SCENES.values():
        put(s.name + ".json", durer_scene(s))
        if all(m["type"] == "diffuse" for m in s.materials.values()):
            put(s.name + "_phong.json", phong_scene(s))
    return written


if __name__ == "__main__":
    repo = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
    folder = sys.argv[1] if len(sys.argv) > 1 else os.path.join(repo, "tests", "data", "peers")
    for p in write_durer_scenes(folder):
        print(p)

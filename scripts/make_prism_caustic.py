#!/usr/bin/env python3
"""Writes assets/scenes/prism_caustic.json (docs/rendering.md, "Spectral rendering"): a thin SF11
prism that a tall slit of white light shines through at the angle of minimum deviation, throwing
its spectrum onto a diffuse wall, for the path integrator.

Layout, in the plane z = 0 (the prism is extruded along z, which is up): an equilateral prism of
side A, apex towards +y; the slit's centre L before the middle of the near face, along the ray
that crosses the prism parallel to its base at the d line; the wall D beyond the middle of the
far face, facing back along that ray. The slit subtends ALPHA radians from the prism (the blur
of each wavelength's band); the narrow prism keeps the beam narrow. The slit also faces the
prism's base, which is blackened (a black plate just outside it, as prisms in spectroscopes
have), so that light entering there cannot reach the wall by another way. The slit emits on one side
only, and is turned away from the wall until the whole wall lies behind its plane, so the wall
is lit only through the glass."""
import json, math, os

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "assets", "scenes", "prism_caustic.json")

A = 0.16          # prism side
N_D = 1.78472     # SF11 at the d line (the layout's ray only; the renderer uses the Sellmeier fit)
L, D = 1.0, 1.0   # slit to prism, prism to wall
ALPHA = 0.1      # the slit's width as seen from the prism, radians
WALL_W, WALL_H = 0.6, 0.8
HALF_HEIGHT = 1.5  # prism and slit: z in [-1.5, 1.5]


def rot(v, a):
    return (v[0] * math.cos(a) - v[1] * math.sin(a), v[0] * math.sin(a) + v[1] * math.cos(a))


def main():
    apex_angle = math.radians(60)
    i = math.asin(N_D * math.sin(apex_angle / 2))  # incidence at minimum deviation
    h = A / math.sqrt(3)
    tri = [(0.0, h), (-A / 2, -h / 2), (A / 2, -h / 2)]
    m1, m2 = (-A / 4, h / 4), (A / 4, h / 4)  # the middles of the near and far faces
    ang = i - apex_angle / 2
    d_in, d_out = (math.cos(ang), math.sin(ang)), (math.cos(-ang), math.sin(-ang))
    slit = (m1[0] - L * d_in[0], m1[1] - L * d_in[1])
    wall = (m2[0] + D * d_out[0], m2[1] + D * d_out[1])
    axis = (-d_out[1], d_out[0])
    wall_ends = [(wall[0] + s * WALL_W / 2 * axis[0], wall[1] + s * WALL_W / 2 * axis[1]) for s in (-1, 1)]
    # The smallest turn of the slit's normal away from the beam that leaves the wall 0.1 behind it.
    for deg in range(0, 90):
        normal = rot(d_in, math.radians(deg))
        behind = max((p[0] - slit[0]) * normal[0] + (p[1] - slit[1]) * normal[1] for p in wall_ends)
        if behind < -0.1:
            break
    tilt = math.radians(deg)
    width = ALPHA * L / math.cos(tilt)
    eu = (-normal[1] * width, normal[0] * width, 0.0)
    ev = (0.0, 0.0, 2 * HALF_HEIGHT)
    if eu[0] * 0 + (eu[1] * ev[2]) * normal[0] + (-eu[0] * ev[2]) * normal[1] < 0:  # emit along +normal
        eu = tuple(-x for x in eu)
    corner = (slit[0] - eu[0] / 2, slit[1] - eu[1] / 2, -HALF_HEIGHT)
    positions = []
    for z in (-HALF_HEIGHT, HALF_HEIGHT):
        for p in tri:
            positions += [p[0], p[1], z]
    gap = 1e-3  # the plate's distance below the base
    b0, b1 = (tri[1][0] - 0.01, tri[1][1] - gap), (tri[2][0] + 0.01, tri[2][1] - gap)
    plate = [b0[0], b0[1], -HALF_HEIGHT, b1[0], b1[1], -HALF_HEIGHT, b1[0], b1[1], HALF_HEIGHT, b0[0], b0[1], HALF_HEIGHT]
    w0, w1 = wall_ends
    wall_positions = [w0[0], w0[1], -WALL_H / 2, w1[0], w1[1], -WALL_H / 2, w1[0], w1[1], WALL_H / 2, w0[0], w0[1], WALL_H / 2]
    eye_dir = rot((-d_out[0], -d_out[1]), math.radians(-35))
    eye = (wall[0] + 1.2 * eye_dir[0], wall[1] + 1.2 * eye_dir[1], 0.25)
    r = lambda v: [round(x, 6) for x in v]
    scene = {
        "camera": {"from": r(eye), "at": r((wall[0], wall[1], 0.0)), "up": [0, 0, 1], "fov": 22},
        "render": {"width": 240, "height": 160, "spp": 1024, "max_depth": 6, "integrator": "path"},
        "background": [0, 0, 0],
        "environment": {"color": [0.04, 0.04, 0.04]},
        "materials": {
            "sf11": {"type": "dielectric", "dispersion": {"sellmeier": "SF11"}},
            "wall": {"type": "diffuse", "reflectance": [0.8, 0.8, 0.8]},
            "black": {"type": "diffuse", "reflectance": [0, 0, 0]},
        },
        "lights": [{"type": "quad", "corner": r(corner), "edge_u": r(eu), "edge_v": list(ev),
                    "radiance": [150, 150, 150]}],
        "shapes": [
            {"type": "mesh", "name": "prism", "material": "sf11", "positions": r(positions),
             "indices": [0, 2, 1, 3, 4, 5, 0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4, 2, 0, 3, 2, 3, 5]},
            {"type": "mesh", "name": "base plate", "material": "black", "positions": r(plate),
             "indices": [0, 1, 2, 0, 2, 3]},
            {"type": "mesh", "name": "wall", "material": "wall", "positions": r(wall_positions),
             "indices": [0, 1, 2, 0, 2, 3]},
        ],
    }
    with open(OUT, "w") as f:
        json.dump(scene, f, indent=1)
        f.write("\n")
    print(f"wrote {OUT}: slit turned {deg} degrees, {width:.4f} wide")


if __name__ == "__main__":
    main()

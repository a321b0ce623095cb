#!/usr/bin/env python3
"""Writes the dispersion and absorption showcase scenes into assets/scenes/ (described in
docs/rendering.md, "Spectral rendering"): a prism before a white stripe, a diamond sphereflake,
and coloured glass whose absorption grows with thickness."""
import json, math, os

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "assets", "scenes")


def quad(corner, eu, ev, material, name):
    p0 = corner
    p1 = [corner[i] + eu[i] for i in range(3)]
    p2 = [corner[i] + eu[i] + ev[i] for i in range(3)]
    p3 = [corner[i] + ev[i] for i in range(3)]
    return {"type": "mesh", "name": name, "positions": p0 + p1 + p2 + p3, "indices": [0, 1, 2, 0, 2, 3],
            "material": material}


def prism_mesh(half_length, tri, material, name):
    """A triangular prism along x with cross-section `tri` [(y, z)] (counter-clockwise seen from +x)."""
    pos = []
    for x in (-half_length, half_length):
        for y, z in tri:
            pos += [x, y, z]
    idx = [0, 2, 1, 3, 4, 5]  # end caps, outward
    for i in range(3):
        j = (i + 1) % 3
        idx += [i, j, 3 + j, i, 3 + j, 3 + i]
    return orient_outward({"type": "mesh", "name": name, "positions": pos, "indices": idx, "material": material})


def box(lo, hi, material, name):
    pos = []
    for i in range(8):
        pos += [hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1], hi[2] if i & 4 else lo[2]]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    idx = []
    for a, b, c, d in faces:
        idx += [a, b, c, a, c, d]
    return orient_outward({"type": "mesh", "name": name, "positions": pos, "indices": idx, "material": material})


def orient_outward(mesh):
    """Winds every triangle of a convex mesh so that its normal points away from the centre:
    the integrator tells entering from leaving by the geometric normal."""
    pos, idx = mesh["positions"], mesh["indices"]
    pts = [pos[i:i + 3] for i in range(0, len(pos), 3)]
    c = [sum(p[k] for p in pts) / len(pts) for k in range(3)]
    for t in range(0, len(idx), 3):
        a, b, d = pts[idx[t]], pts[idx[t + 1]], pts[idx[t + 2]]
        e1 = [b[k] - a[k] for k in range(3)]; e2 = [d[k] - a[k] for k in range(3)]
        n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]]
        m = [(a[k] + b[k] + d[k]) / 3 - c[k] for k in range(3)]
        if sum(n[k] * m[k] for k in range(3)) < 0:
            idx[t + 1], idx[t + 2] = idx[t + 2], idx[t + 1]
    return mesh


def write(name, scene):
    with open(os.path.join(OUT, name), "w") as f:
        json.dump(scene, f, indent=1)
        f.write("\n")


# 1. A 60° SF11 prism, axis vertical, seen against a narrow, bright white slit. Every ray the
# camera sends through the prism is bent by about 66°, by an amount that depends on its
# wavelength; the slit stands where the d-line ray goes, so the prism shows it spread into a
# band of colours. A second slit straight ahead shows it undispersed.
def sellmeier_sf11(lam_nm):
    b = (1.73759695, 0.313747346, 1.89878101); c = (0.013188707, 0.0623068142, 155.23629)
    l2 = (lam_nm / 1000) ** 2
    return math.sqrt(1 + sum(bi * l2 / (l2 - ci) for bi, ci in zip(b, c)))


def refract2(d, n, eta):
    cos_i = -(d[0] * n[0] + d[1] * n[1])
    k = 1 - eta * eta * (1 - cos_i * cos_i)
    ct = math.sqrt(k)
    return (eta * d[0] + (eta * cos_i - ct) * n[0], eta * d[1] + (eta * cos_i - ct) * n[1])


centre, size = (0.0, 3.0), 0.9
nd = sellmeier_sf11(587.56)
theta1 = math.asin(nd * math.sin(math.radians(30)))  # incidence of minimum deviation
# Entry face: its outward normal at theta1 from the ray's reverse (0, -1), turned to −x...
phi = -math.pi / 2 + theta1
n_entry = (math.cos(phi), math.sin(phi))
# ...the exit face's normal turned by the apex angle, the base opposite the apex.
phi2 = phi + math.radians(120)
n_exit = (math.cos(phi2), math.sin(phi2))
# Equilateral cross-section: vertices at the centre + r·(direction between the face normals).
r = size
apex_dir = (n_entry[0] + n_exit[0], n_entry[1] + n_exit[1])
la = math.hypot(*apex_dir); apex_dir = (apex_dir[0] / la, apex_dir[1] / la)
def rot(v, a):
    return (v[0] * math.cos(a) - v[1] * math.sin(a), v[0] * math.sin(a) + v[1] * math.cos(a))
verts = [rot(apex_dir, k * 2 * math.pi / 3) for k in range(3)]
verts = [(centre[0] + r * v[0], centre[1] + r * v[1]) for v in verts]
d_in = (0.0, 1.0)
d_mid = refract2(d_in, n_entry, 1 / nd)
d_out = refract2(d_mid, (-n_exit[0], -n_exit[1]), nd)
dist = 5.0
slit = (centre[0] + dist * d_out[0], centre[1] + dist * d_out[1])
# The slit: a vertical strip facing back along −d_out, 0.1 wide.
t = (-d_out[1], d_out[0])
w = 0.05
pos = []
for (sx, sz) in [(-w, -1.5), (w, -1.5), (w, 1.5), (-w, 1.5)]:
    pos += [slit[0] + sx * t[0], slit[1] + sx * t[1], sz]
slit_quad = orient_outward({"type": "mesh", "name": "slit", "material": "slit", "positions": pos,
                            "indices": [0, 1, 2, 0, 2, 3]})
# Wind it to face the prism: its normal must point along −d_out.
p0, p1, p2 = [pos[0:3], pos[3:6], pos[6:9]]
e1 = [p1[k] - p0[k] for k in range(3)]; e2 = [p2[k] - p0[k] for k in range(3)]
nrm = (e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2])
if nrm[0] * -d_out[0] + nrm[1] * -d_out[1] < 0:
    slit_quad["indices"] = [0, 2, 1, 0, 3, 2]
prism = []
for z in (-1.2, 1.2):
    for x, y in verts:
        prism += [x, y, z]
idx = [0, 1, 2, 3, 4, 5]
for i in range(3):
    j = (i + 1) % 3
    idx += [i, j, 3 + j, i, 3 + j, 3 + i]
direct = {"type": "mesh", "name": "slit ahead", "material": "slit",
          "positions": [1.6, 9, -1.5, 1.7, 9, -1.5, 1.7, 9, 1.5, 1.6, 9, 1.5], "indices": [0, 2, 1, 0, 3, 2]}
write("prism_spectrum.json", {
    "camera": {"from": [0, -2.5, 0], "at": [0.3, 3, 0], "up": [0, 0, 1], "fov": 36},
    "render": {"width": 240, "height": 180, "spp": 128, "max_depth": 6},
    "background": [0, 0, 0],
    "materials": {
        "sf11": {"kd": 0, "transmittance": 1, "dispersion": {"sellmeier": "SF11"}},
        "slit": {"kd": 0, "emission": [4, 4, 4]},
    },
    "shapes": [orient_outward({"type": "mesh", "name": "prism", "positions": prism, "indices": idx,
                               "material": "sf11"}), slit_quad, direct],
})

# 2. A sphereflake (level 2, 91 spheres) of diamond (n_d 2.417, V_d 55.3 by the KHR Abbe
# form) over a striped floor under emitting panels, whose reflections and refractions fire.
def flake(center, radius, level, dir_, out):
    out.append({"type": "sphere", "center": center, "radius": radius, "material": "diamond"})
    if level == 0:
        return
    # 9 children: 6 around the equator, 3 above, each 1/3 the radius, touching the parent.
    up = dir_
    a = [1, 0, 0] if abs(up[0]) < 0.9 else [0, 1, 0]
    u = [up[1] * a[2] - up[2] * a[1], up[2] * a[0] - up[0] * a[2], up[0] * a[1] - up[1] * a[0]]
    nu = math.sqrt(sum(x * x for x in u)); u = [x / nu for x in u]
    v = [up[1] * u[2] - up[2] * u[1], up[2] * u[0] - up[0] * u[2], up[0] * u[1] - up[1] * u[0]]
    dirs = []
    for k in range(6):
        t = 2 * math.pi * k / 6
        dirs.append([math.cos(t) * u[i] + math.sin(t) * v[i] for i in range(3)])
    for k in range(3):
        t = 2 * math.pi * k / 3 + math.pi / 6
        e = math.radians(55)
        dirs.append([math.cos(e) * (math.cos(t) * u[i] + math.sin(t) * v[i]) + math.sin(e) * up[i] for i in range(3)])
    r = radius / 3
    for d in dirs:
        c = [center[i] + d[i] * (radius + r) for i in range(3)]
        flake(c, r, level - 1, d, out)

spheres = []
flake([0, 0, 1.0], 1.0, 2, [0, 0, 1], spheres)
floor = []
for k in range(-8, 8):
    floor.append(quad([k * 0.5, -6, 0], [0.5, 0, 0], [0, 12, 0], "light_floor" if k % 2 else "dark_floor", f"floor{k}"))
write("diamond_sphereflake.json", {
    "camera": {"from": [3.2, -4.2, 3.0], "at": [0, 0, 1.0], "up": [0, 0, 1], "fov": 38},
    "render": {"width": 240, "height": 240, "spp": 16, "max_depth": 6},
    "background": [0.02, 0.02, 0.03],
    "materials": {
        "diamond": {"kd": 0, "transmittance": 1, "ior": 2.417, "dispersion": {"abbe": 55.3}},
        "light_floor": {"color": [0.9, 0.9, 0.9], "kd": 0.8},
        "dark_floor": {"color": [0.08, 0.08, 0.1], "kd": 0.8},
        "panel": {"kd": 0, "emission": [5, 5, 5]},
    },
    "lights": [{"type": "point", "position": [-3, -3, 6], "intensity": 0.8},
               {"type": "point", "position": [4, -1, 5], "intensity": 0.5}],
    "shapes": spheres + floor + [
        quad([-4, 3, 0.5], [8, 0, 0], [0, 0, 0.3], "panel", "panel low"),
        quad([-4, 3, 2.0], [8, 0, 0], [0, 0, 0.3], "panel", "panel high"),
        quad([-2, -2, 5], [0, 4, 0], [4, 0, 0], "panel", "panel over"),
    ],
})

# 3. Coloured glass: four slabs of the same green glass (attenuation colour (0.35, 0.8, 0.45)
# at 1 unit: KHR_materials_volume) 0.25, 0.5, 1 and 2 units thick, and a wedge, before a
# white emitting wall. RGB rendering (nothing disperses), Beer–Lambert over the path inside.
shapes = [quad([-8, 3, -4], [16, 0, 0], [0, 0, 10], "wall", "wall")]
for i, t in enumerate([0.25, 0.5, 1.0, 2.0]):
    x0 = -2.6 + i * 1.3
    shapes.append(box([x0, -t / 2, 0.4], [x0 + 1.0, t / 2, 1.6], "green_glass", f"slab {t}"))
wedge = {"type": "mesh", "name": "wedge", "material": "green_glass",
         "positions": [-2.6, -0.05, -0.8, 2.6, -0.05, -0.8, 2.6, -0.05, 0.0, -2.6, -0.05, 0.0,
                       -2.6, 0.05, -0.8, 2.6, 2.0, -0.8, 2.6, 2.0, 0.0, -2.6, 0.05, 0.0],
         "indices": [0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 3, 7, 6, 3, 6, 2,
                     0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5]}
shapes.append(orient_outward(wedge))
write("coloured_glass.json", {
    "camera": {"from": [0, -7, 0.5], "at": [0, 0, 0.4], "up": [0, 0, 1], "fov": 45},
    "render": {"width": 320, "height": 240, "spp": 4, "max_depth": 8},
    "background": [0, 0, 0],
    "materials": {
        "green_glass": {"kd": 0, "transmittance": 1, "ior": 1.5,
                        "attenuation_color": [0.35, 0.8, 0.45], "attenuation_distance": 1.0},
        "wall": {"kd": 0, "emission": [1, 1, 1]},
    },
    "shapes": shapes,
})

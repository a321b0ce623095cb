#!/usr/bin/env python3
"""Writes assets/environments/sky_sun.exr: a procedural equirectangular sky for trying the
environment light (renderer/environment.h's mapping, Mitsuba 3's envmap: row 0 is +Y up,
u = 0 looks along -Z, u = 1/4 along +X, u = 1/2 along +Z, u = 3/4 along -X).

A blue sky brightening towards the horizon, a brown ground, a sun disk (angular radius 3
degrees, radiance 40) at u = 0.45, 35 degrees above the horizon, and two markers on the
horizon to tell the orientation by: a red pillar along +X and a green one along -X.
Writes a PFM with the standard library, then converts it with oiiotool (openimageio-tools).
Usage: scripts/make_sky_environment.py [width]   (height = width / 2, default 512)
"""
import math
import os
import struct
import subprocess
import sys
import tempfile


def radiance(u, v):
    phi, theta = 2 * math.pi * u, math.pi * v
    d = (math.sin(theta) * math.sin(phi), math.cos(theta), -math.sin(theta) * math.cos(phi))
    elevation = math.pi / 2 - theta
    if elevation >= 0:
        t = elevation / (math.pi / 2)
        h = (1 - t) ** 3
        c = [0.10 + 0.75 * h, 0.25 + 0.65 * h, 0.85 + 0.15 * h]
    else:
        t = -elevation / (math.pi / 2)
        c = [0.20 - 0.12 * t, 0.14 - 0.08 * t, 0.08 - 0.05 * t]
    # Markers: pillars 6 degrees wide up to 20 degrees above the horizon.
    azimuth = math.degrees(math.atan2(d[0], -d[2]))  # from -Z towards +X
    for centre, colour in ((90, [0.9, 0.05, 0.05]), (-90, [0.05, 0.8, 0.05])):
        if abs(azimuth - centre) < 3 and -2 < math.degrees(elevation) < 20:
            c = colour
    sun_u, sun_elevation = 0.45, math.radians(35)
    sp, st = 2 * math.pi * sun_u, math.pi / 2 - sun_elevation
    s = (math.sin(st) * math.sin(sp), math.cos(st), -math.sin(st) * math.cos(sp))
    if sum(a * b for a, b in zip(d, s)) > math.cos(math.radians(3)):
        c = [40.0, 36.0, 30.0]
    return c


def main():
    width = int(sys.argv[1]) if len(sys.argv) > 1 else 512
    height = width // 2
    here = os.path.dirname(os.path.abspath(__file__))
    out = os.path.join(here, "..", "assets", "environments", "sky_sun.exr")
    rows = []
    for y in range(height):
        row = []
        for x in range(width):
            # The mean of 2 x 2 samples per texel: the sun's edge is not a staircase of one texel.
            acc = [0.0, 0.0, 0.0]
            for j in (0.25, 0.75):
                for i in (0.25, 0.75):
                    c = radiance((x + i) / width, (y + j) / height)
                    acc = [a + b / 4 for a, b in zip(acc, c)]
            row.extend(acc)
        rows.append(row)
    with tempfile.TemporaryDirectory() as tmp:
        pfm = os.path.join(tmp, "sky.pfm")
        with open(pfm, "wb") as f:
            f.write(b"PF\n%d %d\n-1.0\n" % (width, height))
            for row in reversed(rows):  # PFM stores the bottom row first
                f.write(struct.pack("<%df" % len(row), *row))
        subprocess.run(["oiiotool", pfm, "-d", "half", "--compression", "zip", "-o", out], check=True)
    print(out)


if __name__ == "__main__":
    main()

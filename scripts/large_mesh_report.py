#!/usr/bin/python3
"""The large-mesh figures in one run: every durer-mesh-bench measurement the large-mesh targets
name, taken in rounds (each measurement once per round, in the same order, so that a
neighbour's load on the shared cores falls on all of them alike), each in a process of its
own (peak RSS is the process's), reported as medians in one Markdown table and one JSON file.

- triangle tests per ray: --triangles auto (durer's default), embree (Embree's own) and
  watertight, on the Stanford dragon and on generated bumpy UV spheres of 10 k to 10 M
  triangles, 1024², 1 spp, 2 threads, by render CPU time per ray; with RSS and bytes per
  triangle all told;
- the instanced ladder: the dragon placed 1, 10, 100 and 1,000 times;
- textures: DamagedHelmet with the texture cache bounded (16 MB) and unbounded;
- ingest MB/s: ASCII PLY, binary PLY, OBJ and glb of a 4 M-triangle height field, and the
  10 M-triangle binary PLY.

    /usr/bin/python3 scripts/large_mesh_report.py OUT_DIR [--rounds 3] [--quick]

Needs build/bin/durer-mesh-bench, the dragon (scripts/fetch-dragon) and the Khronos
DamagedHelmet (../shared/gltf, or --helmet FILE). --quick: one round, spheres up to 1 M
triangles, 10 placements at most, no 10 M PLY.
"""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
BENCH = ROOT / "build" / "bin" / "durer-mesh-bench"
TESTS = ["auto", "embree", "watertight"]


def run(args):
    out = subprocess.run([str(BENCH)] + args, check=True, capture_output=True, text=True).stdout
    # The JSON object follows any log lines the scene's reader printed.
    return json.loads(out[out.index("\n{") + 1:] if not out.startswith("{") else out)


def median(runs, key):
    return statistics.median(r[key] for r in runs)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--dragon", default=os.path.expanduser("~/.cache/durer/dragon/dragon_vrip.ply"))
    parser.add_argument("--helmet", default=str(ROOT.parent / "shared" / "gltf" / "DamagedHelmet" / "glTF-Binary" /
                                                "DamagedHelmet.glb"))
    a = parser.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rounds = 1 if a.quick else a.rounds
    spheres = [10_000, 100_000, 1_000_000] + ([] if a.quick else [10_000_000])
    placements = [1, 10] if a.quick else [1, 10, 100, 1000]

    # The ingest files, generated once.
    maker = ROOT / "scripts" / "make_ingest_meshes.py"
    grids = [("grid4m", 1415)] + ([] if a.quick else [("grid10m", 2237)])
    for name, n in grids:
        if not (out / f"{name}.ply").exists():
            subprocess.run([sys.executable, str(maker), str(n), str(out / name)], check=True)
    ingest = [("ASCII PLY", out / "grid4m_ascii.ply"), ("binary PLY", out / "grid4m.ply"),
              ("OBJ (tinyobjloader)", out / "grid4m.obj"), ("glb (one buffer)", out / "grid4m.glb")]
    if not a.quick:
        ingest.append(("binary PLY, 10 M", out / "grid10m.ply"))

    jobs = []  # (key, args)
    for t in TESTS:
        jobs.append((("triangles", "dragon", t), ["--triangles", t, "load", "--render", a.dragon]))
        for n in spheres:
            jobs.append((("triangles", f"sphere {n}", t), ["--triangles", t, "grid", str(n)]))
    for c in placements:
        jobs.append((("instances", c), ["instances", a.dragon, str(c)]))
    jobs.append((("instances", "3 copies"), ["instances", a.dragon, "3", "--copies"]))
    for bound in (16, 1048576):
        jobs.append((("textures", bound), ["textures", a.helmet, "--texture-cache-mb", str(bound)]))
    for label, path in ingest:
        jobs.append((("ingest", label), ["load", str(path)]))

    results = {key: [] for key, _ in jobs}
    for r in range(rounds):
        for key, args in jobs:
            results[key].append(run(args))
        print(f"round {r + 1} of {rounds} done", file=sys.stderr)

    lines = [f"Medians of {rounds} round(s); durer-mesh-bench, 2 threads, 1024², 1 spp.", ""]
    lines += ["| mesh | triangles | test | CPU ns per ray | ÷ embree | render s | peak RSS MB | RSS bytes per triangle | BVH bytes per triangle |",
              "|---|---:|---|---:|---:|---:|---:|---:|---:|"]
    report = {"rounds": rounds, "triangles": [], "instances": [], "textures": [], "ingest": []}
    for mesh in ["dragon"] + [f"sphere {n}" for n in spheres]:
        base = results[("triangles", mesh, "embree")]
        for t in TESTS:
            runs = results[("triangles", mesh, t)]
            tri = runs[0]["triangles"]
            # The ratio is taken round by round (the same round's embree run), then the median.
            ratio = statistics.median(x["cpu_ns_per_ray"] / b["cpu_ns_per_ray"] for x, b in zip(runs, base))
            row = {"mesh": mesh, "triangles": tri, "test": t, "cpu_ns_per_ray": median(runs, "cpu_ns_per_ray"),
                   "over_embree": ratio, "render_s": median(runs, "render_s"), "peak_rss_mb": median(runs, "peak_rss_mb"),
                   "bvh_bytes_per_triangle": median(runs, "bvh_bytes_per_triangle")}
            row["rss_bytes_per_triangle"] = row["peak_rss_mb"] * 1048576 / tri
            report["triangles"].append(row)
            lines.append(f"| {mesh} | {tri:,} | {t} | {row['cpu_ns_per_ray']:.0f} | {ratio:.2f} | {row['render_s']:.2f} | "
                         f"{row['peak_rss_mb']:.0f} | {row['rss_bytes_per_triangle']:.0f} | {row['bvh_bytes_per_triangle']:.1f} |")
    lines += ["", "| dragon placements | triangles placed | BVH build s | BVH bytes per mesh triangle | peak RSS MB | Mrays/s |",
              "|---:|---:|---:|---:|---:|---:|"]
    for c in placements + ["3 copies"]:
        runs = results[("instances", c)]
        row = {"placements": c, "triangles_placed": runs[0]["triangles_placed"],
               **{k: median(runs, k) for k in ["bvh_build_s", "bvh_bytes_per_triangle", "peak_rss_mb", "mrays_per_s"]}}
        report["instances"].append(row)
        lines.append(f"| {c if isinstance(c, str) else f'{c:,}'} | {row['triangles_placed'] / 1e6:,.1f} M | {row['bvh_build_s']:.2f} | "
                     f"{row['bvh_bytes_per_triangle']:.1f} | {row['peak_rss_mb']:.0f} | {row['mrays_per_s']:.2f} |")
    lines += ["", "| DamagedHelmet, texture cache | peak RSS MB | cache bytes after render MB | render s |", "|---|---:|---:|---:|"]
    for bound in (16, 1048576):
        runs = results[("textures", bound)]
        row = {"cache_mb": bound, "peak_rss_mb": median(runs, "peak_rss_mb"),
               "cache_mb_after_render": median(runs, "texture_cache_bytes_after_render") / 1048576,
               "render_s": median(runs, "render_s")}
        report["textures"].append(row)
        lines.append(f"| {'unbounded' if bound == 1048576 else f'{bound} MB'} | {row['peak_rss_mb']:.0f} | "
                     f"{row['cache_mb_after_render']:.1f} | {row['render_s']:.2f} |")
    lines += ["", "| file | triangles | MB | load s | MB/s |", "|---|---:|---:|---:|---:|"]
    for label, path in ingest:
        runs = results[("ingest", label)]
        row = {"file": label, "triangles": runs[0]["triangles"], "file_mb": runs[0]["file_mb"],
               "load_s": median(runs, "load_s"), "mb_per_s": median(runs, "ingest_mb_per_s")}
        report["ingest"].append(row)
        lines.append(f"| {label} | {row['triangles']:,} | {row['file_mb']:.0f} | {row['load_s']:.2f} | {row['mb_per_s']:.0f} |")
    (out / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    (out / "report.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

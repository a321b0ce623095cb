#!/usr/bin/env python3
"""Time to reach a given error: durer's path integrator against Mitsuba 3's llvm_ad_rgb and,
with --cycles, Blender's Cycles, all on 2 threads, measured in interleaved rounds, every
renderer in the same run.

  .peers/venv/bin/python scripts/peers/speed.py DURER_BINARY [SCENE ...] [--spp 4 16 64 256]
      [--rounds 3] [--threads 2] [--size H] [--cycles] [--out docs/measurements/peer_speed]

SCENE is a name from scenes.py (default cornell_gi). Without --size it is rendered at the size
of its committed reference tests/data/peers/SCENE_mitsuba.exr (4096 spp); with --size H at
height H (the width keeps the scene's aspect) against .peers/refs/SCENE_mitsuba_WxH.exr, which
  .peers/venv/bin/python scripts/peers/render_mitsuba.py SCENE --size H --variance --out .peers/refs
makes (4096 spp). Each round renders every renderer at every spp once; the renderers' order
rotates from round to round. Reported per (renderer, spp): the median over the rounds of the
wall time and of the CPU time, and two errors:

  RMSE       against the Mitsuba reference, over every pixel and channel (its own noise, the
             floor sqrt(mean(variance image)), is reported, and taken out in a column beside);
  noise RMSE the image's RMSE about its own expectation, from pairs of rounds: the two renders
             of one spp in rounds i and j have independent seeds, so mean((A - B)^2) / 2 is an
             unbiased estimate of one render's mean squared noise; the mean over all pairs of
             rounds, square-rooted. It needs no reference, so it compares renderers whose
             scenes differ a little (Cycles' UV spheres and Principled gold), and it leaves out
             any bias. Needs 2 rounds or more.

  durer    a whole `durer render` process per measurement (wall, and the child's CPU time,
           RUSAGE_CHILDREN), plus the render time and CPU time durer prints ("... 0.2 s (CPU 0.150 s)").
           Seed = round.
  Mitsuba  one process (this one) holds the loaded scene; at each spp a warm-up render (its
           JIT compile included: reported separately as the first render) precedes the timed
           renders, which time mi.render until its image is evaluated (dr.eval, dr.sync_thread);
           CPU time is this process's. Dr.Jit's kernel cache starts empty (HOME an empty folder)
           unless --warm-kernel-cache. Seed 100 + round for the timed render, 200 + spp for the
           warm-up: never the reference's seeds 0..15 (its 16 passes), whose samples the
           reference already holds.
  Cycles   a Blender process per measurement (scripts/peers/cycles_scene.py, --threads), which
           builds the scene and times bpy.ops.render.render (scene sync, BVH build and
           sampling, not the EXR write) in wall and CPU time (the process's, every thread);
           beside it the whole process (Blender's start-up and the scene build included).
           Seed 100 + round.

The ratio durer / peer at equal error interpolates log(time) linearly in log(error) between
each renderer's ladder points (median times, median errors), at every ladder error of either
renderer inside both curves' range.

Writes OUT.json, OUT.png (error against time, log-log) and OUT.md (tables).

  .peers/venv/bin/python scripts/peers/speed.py --report OUT.json
rewrites OUT.png and OUT.md (and the JSON's ratio tables) from a measurement's JSON, measuring nothing.
"""

import argparse
import datetime
import json
import math
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
DATA = os.path.join(REPO, "tests", "data", "peers")
sys.path.insert(0, HERE)

import compare  # noqa: E402  (read_exr)
import render_mitsuba  # noqa: E402  (import_mitsuba, VARIANT)
import scenes  # noqa: E402

DURER_ENV = None  # durer's environment: this process's, before --warm-kernel-cache's HOME change
DURER_TIME = re.compile(r"(?:([0-9]+) min )?([0-9.]+) s \(CPU ([0-9.]+) s\)")


def loadavg():
    with open("/proc/loadavg") as f:
        return [float(x) for x in f.read().split()[:3]]


RENDERERS = ("durer", "mitsuba", "cycles")
LABEL = {"durer": "durer path", "mitsuba": "Mitsuba 3 llvm_ad_rgb", "cycles": "Cycles (Blender 3.4, CPU)"}
# Each renderer's own render time (what the renderer says it spent rendering), and its process's.
RENDER_WALL = {"durer": "median_printed_render_s", "mitsuba": "median_wall_s", "cycles": "median_render_wall_s"}
RENDER_CPU = {"durer": "median_printed_cpu_s", "mitsuba": "median_cpu_s", "cycles": "median_render_cpu_s"}
PROCESS_WALL = {"durer": "median_wall_s", "mitsuba": "median_wall_s", "cycles": "median_wall_s"}
PROCESS_CPU = {"durer": "median_cpu_s", "mitsuba": "median_cpu_s", "cycles": "median_cpu_s"}


def rmse(a, b):
    import numpy as np
    return float(np.sqrt(np.mean((np.asarray(a, dtype=np.float64) - b) ** 2)))


def durer_command(durer, s, spp, width, height, threads, out, seed=0):
    scene_file = os.path.join(DATA, s.name + ".json")
    return [durer, "render", scene_file, "-o", out, "--spp", str(spp), "--integrator", "path",
            "--width", str(width), "--height", str(height), "--pixel-sampling", "uniform",
            "--filter", "box", "--max-depth", str(s.max_depth - 1), "--threads", str(threads),
            "--seed", str(seed)]


def run_durer(durer, s, spp, width, height, threads, seed, work):
    out = os.path.join(work, f"{s.name}_durer_{spp}.exr")
    cmd = durer_command(durer, s, spp, width, height, threads, out, seed)
    start = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=DURER_ENV)
    stdout, stderr = p.communicate()
    wall = time.monotonic() - start
    # communicate() has reaped the child: timed_child takes its CPU time from RUSAGE_CHILDREN.
    if p.returncode != 0:
        raise SystemExit(f"speed: durer exited {p.returncode}: {stdout}{stderr}")
    m = DURER_TIME.search(stdout + stderr)
    # durer prints "12.3 s (CPU ...)", or "1 min 04 s (CPU ...)" from a minute on.
    printed = 60 * int(m.group(1) or 0) + float(m.group(2)) if m else None
    return {"wall_s": wall, "printed_render_s": printed,
            "printed_cpu_s": float(m.group(3)) if m else None, "seed": seed,
            "image": compare.read_exr(out)[..., :3]}


CYCLES_TIME = re.compile(r"cycles_scene: seed \d+ render ([0-9.]+) s \(CPU ([0-9.]+) s\)")


def cycles_command(blender, s, spp, width, height, threads, seed, prefix):
    return [blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
            os.path.join(HERE, "cycles_scene.py"), "--", "--threads", str(threads), s.name, str(width),
            str(height), str(spp), str(seed), prefix]


def run_cycles(blender, s, spp, width, height, threads, seed, work):
    prefix = os.path.join(work, f"{s.name}_cycles_{spp}_")
    start = time.monotonic()
    p = subprocess.Popen(cycles_command(blender, s, spp, width, height, threads, seed, prefix),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=DURER_ENV)
    stdout, stderr = p.communicate()
    wall = time.monotonic() - start
    if p.returncode != 0:
        raise SystemExit(f"speed: blender exited {p.returncode}: {(stdout + stderr)[-3000:]}")
    m = CYCLES_TIME.search(stdout)
    if not m:
        raise SystemExit(f"speed: no render time in Blender's output: {stdout[-2000:]}")
    return {"wall_s": wall, "render_wall_s": float(m.group(1)), "render_cpu_s": float(m.group(2)), "seed": seed,
            "image": compare.read_exr(f"{prefix}{seed}.exr")[..., :3]}


def timed_child(fn, *args):
    import resource
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = fn(*args)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    r["cpu_s"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return r


def mitsuba_render(mi, dr, scene, spp, seed):
    import numpy as np
    start, start_cpu = time.monotonic(), time.process_time()
    img = mi.render(scene, spp=spp, seed=seed)
    dr.eval(img)
    dr.sync_thread()
    wall, cpu = time.monotonic() - start, time.process_time() - start_cpu
    return np.array(img, dtype=np.float32)[..., :3], wall, cpu


def noise_rmse(images):
    """One render's RMSE about its own expectation, from renders with independent seeds:
    E[(A - B)^2] = 2 Var per pixel, averaged over every pair and pixel."""
    import numpy as np
    pairs = [(a, b) for i, a in enumerate(images) for b in images[i + 1:]]
    if not pairs:
        return None
    msd = [float(np.mean((a.astype(np.float64) - b) ** 2)) for a, b in pairs]
    return math.sqrt(statistics.fmean(msd) / 2)


def interp_time(curve, target):
    """log-log interpolation of time at error target on a curve [(time, error)] (any order);
    None outside its range."""
    pts = sorted((p for p in curve if p[0] and p[1]), key=lambda p: p[1])
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if e0 <= target <= e1:
            if e1 == e0:
                return t0
            f = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0)))
    return None


def ratios(durer_curve, peer_curve):
    levels = sorted({e for _, e in durer_curve if e} | {e for _, e in peer_curve if e}, reverse=True)
    rows = []
    for e in levels:
        td, tp = interp_time(durer_curve, e), interp_time(peer_curve, e)
        if td is not None and tp is not None:
            rows.append({"rmse": e, "durer_s": td, "peer_s": tp, "ratio": td / tp})
    return rows


def reference_path(name, size, refs):
    s = scenes.scene(name)
    if not size:
        return os.path.join(DATA, f"{name}_mitsuba.exr")
    width = s.width * size // s.height
    path = os.path.join(refs, f"{name}_mitsuba_{width}x{size}.exr")
    if not os.path.exists(path):
        raise SystemExit(f"speed: no reference {path}: make it with\n  .peers/venv/bin/python "
                         f"scripts/peers/render_mitsuba.py {name} --size {size} --variance --out {refs}")
    return path


def measure(args, name, mi, dr, work):
    import numpy as np
    s = scenes.scene(name)
    ref_path = reference_path(name, args.size, args.refs)
    ref = compare.read_exr(ref_path)[..., :3]
    height, width = ref.shape[:2]
    threads, spps = args.threads, args.spp
    t0 = time.monotonic()
    scene = mi.load_dict(scenes.mitsuba_scene(s, spp=spps[0], width=width, height=height))
    load_s = time.monotonic() - t0
    who_all = ["durer", "mitsuba"] + (["cycles"] if args.cycles else [])
    first = {}
    raw = {who: {n: [] for n in spps} for who in who_all}
    images = {who: {n: [] for n in spps} for who in who_all}
    for r in range(args.rounds):
        order = who_all[r % len(who_all):] + who_all[:r % len(who_all)]
        for who in order:
            for n in spps:
                if who == "durer":
                    m = timed_child(run_durer, args.durer, s, n, width, height, threads, r, work)
                elif who == "cycles":
                    m = timed_child(run_cycles, args.blender, s, n, width, height, threads, 100 + r, work)
                else:
                    if n not in first:
                        _, w, c = mitsuba_render(mi, dr, scene, n, 200 + n)
                        first[n] = {"wall_s": w, "cpu_s": c}
                    img, w, c = mitsuba_render(mi, dr, scene, n, 100 + r)
                    m = {"wall_s": w, "cpu_s": c, "seed": 100 + r, "image": img}
                img = m.pop("image")
                images[who][n].append(img)
                m["rmse"] = rmse(img, ref)
                m["mean_rgb"] = [float(x) for x in img.reshape(-1, 3).mean(axis=0)]
                m["round"] = r
                raw[who][n].append(m)
                print(f"{name} round {r} {who:7} {n:5} spp: wall {m['wall_s']:.3f} s, CPU {m['cpu_s']:.3f} s"
                      + (f" (render {m['render_wall_s']:.3f} s, CPU {m['render_cpu_s']:.3f} s)" if who == "cycles" else "")
                      + f", RMSE {m['rmse']:.5f}", flush=True)
    summary = []
    for who in who_all:
        for n in spps:
            ms = raw[who][n]
            row = {"renderer": who, "spp": n,
                   "median_wall_s": statistics.median(m["wall_s"] for m in ms),
                   "median_cpu_s": statistics.median(m["cpu_s"] for m in ms),
                   "median_rmse": statistics.median(m["rmse"] for m in ms),
                   "rmse_min": min(m["rmse"] for m in ms), "rmse_max": max(m["rmse"] for m in ms),
                   "noise_rmse": noise_rmse(images[who][n]),
                   "mean_rgb": [float(x) for x in np.mean([m["mean_rgb"] for m in ms], axis=0)]}
            if who == "durer":
                row["median_printed_render_s"] = statistics.median(m["printed_render_s"] for m in ms)
                row["median_printed_cpu_s"] = statistics.median(m["printed_cpu_s"] for m in ms)
            elif who == "cycles":
                row["median_render_wall_s"] = statistics.median(m["render_wall_s"] for m in ms)
                row["median_render_cpu_s"] = statistics.median(m["render_cpu_s"] for m in ms)
            else:
                row["first_render_wall_s"] = first[n]["wall_s"]
                row["first_render_cpu_s"] = first[n]["cpu_s"]
            summary.append(row)
    res = {
        "scene": name, "width": width, "height": height,
        "reference": os.path.relpath(ref_path, REPO), "reference_spp": compare.REFERENCE_SPP,
        "reference_mean_rgb": [float(x) for x in ref.reshape(-1, 3).mean(axis=0)],
        "durer_command": " ".join(durer_command(args.durer, s, "SPP", width, height, threads, "OUT.exr", "ROUND")),
        "mitsuba_scene_load_s": load_s,
        "summary": summary, "raw": raw,
    }
    if args.cycles:
        res["cycles_command"] = " ".join(cycles_command(args.blender, s, "SPP", width, height, threads, "SEED", "OUT_"))
    res["ratio_at_equal_rmse"] = ratio_tables(res)
    return res


def chart(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    panels = (("CPU", "median_rmse"), ("CPU", "noise_rmse"), ("wall", "median_rmse"))
    fig, axes = plt.subplots(len(panels), len(results), figsize=(6 * len(results), 4.5 * len(panels)), squeeze=False)
    for col, res in enumerate(results):
        floor = reference_floor(res)
        present = [w for w in RENDERERS if any(r["renderer"] == w for r in res["summary"])]
        for row, (kind, err) in enumerate(panels):
            ax = axes[row][col]
            for who, style in zip(present, ("o-", "s-", "^-")):
                rows = [r for r in res["summary"] if r["renderer"] == who and r.get(err)]
                if not rows:
                    continue
                key = (RENDER_CPU if kind == "CPU" else RENDER_WALL)[who]
                ax.loglog([r[key] for r in rows], [r[err] for r in rows], style,
                          label=f"{LABEL[who]} (render {kind})")
                for r in rows:
                    ax.annotate(f"{r['spp']}", (r[key], r[err]), textcoords="offset points", xytext=(4, 4), fontsize=7)
                if who != "mitsuba":  # Mitsuba's render is its process's work: no separate curve
                    pkey = PROCESS_CPU[who] if kind == "CPU" else PROCESS_WALL[who]
                    ax.loglog([r[pkey] for r in rows], [r[err] for r in rows], style[0] + ":", alpha=0.45,
                              color=ax.lines[-1].get_color(), label=f"{LABEL[who]} (whole process {kind})")
            if floor and err == "median_rmse":
                ax.axhline(floor, color="grey", ls="--", lw=0.8, label="reference's own noise (RMSE floor)")
            ax.set_xlabel(f"median {kind} time, s ({'2 threads, ' if kind == 'wall' else ''}shared machine)")
            ax.set_ylabel("RMSE against Mitsuba 4096 spp" if err == "median_rmse"
                          else "noise RMSE (about its own mean, from seed pairs)")
            ax.set_title(f"{res['scene']} {res['width']}x{res['height']}: {kind} time; spp labelled", fontsize=10)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def reference_floor(res):
    import numpy as np
    path = os.path.join(REPO, os.path.splitext(res["reference"])[0] + "_variance.exr")
    if not os.path.exists(path):
        return res.get("reference_floor")
    res["reference_floor"] = float(np.sqrt(np.mean(compare.read_exr(path))))
    return res["reference_floor"]


RATIO_KINDS = (("process wall / render wall", PROCESS_WALL, RENDER_WALL),
               ("render wall / render wall", RENDER_WALL, RENDER_WALL),
               ("process CPU / render CPU", PROCESS_CPU, RENDER_CPU),
               ("render CPU / render CPU", RENDER_CPU, RENDER_CPU))


def ratio_tables(res):
    """{error: {peer: {kind: rows}}}: durer's time over the peer's at equal error."""
    summary = res["summary"]

    def curve(who, key, err):
        return [(r.get(key), r.get(err)) for r in summary if r["renderer"] == who]
    peers = [w for w in ("mitsuba", "cycles") if any(r["renderer"] == w for r in summary)]
    out = {}
    for err in ("median_rmse", "noise_rmse"):
        out[err] = {}
        for peer in peers:
            out[err][peer] = {label: ratios(curve("durer", dk["durer"], err), curve(peer, pk[peer], err))
                              for label, dk, pk in RATIO_KINDS}
    return out


def markdown(doc, path, base):
    m, v = doc["machine"], doc["versions"]
    with_cycles = any(r["renderer"] == "cycles" for res in doc["results"] for r in res["summary"])
    lines = [
        "# Speed at equal error: durer path against Mitsuba 3" + (" and Cycles" if with_cycles else ""), "",
        f"Measured {doc['started_utc']} to {doc['finished_utc']} (UTC) by", "",
        "```", doc["command"], "```", "",
        f"Machine: {m['cpus']} cores ({m['cpu']}), shared with other jobs while this ran; load average "
        f"(1, 5, 15 min, /proc/loadavg) {' '.join(map(str, m['loadavg_start']))} at the start, "
        f"{' '.join(map(str, m['loadavg_end']))} at the end. Every renderer on {doc['threads']} threads "
        f"(durer `--threads {doc['threads']}`; Dr.Jit `set_thread_count({doc['threads']})`, thread_count() "
        f"{v['drjit_threads']}" + (f"; Cycles `render.threads = {doc['threads']}`" if with_cycles else "") + ").",
        f"Versions: {v['durer']}; Mitsuba {v['mitsuba']}, Dr.Jit {v['drjit']}, `{v['variant']}`; "
        + (f"{v.get('blender')}; " if with_cycles else "") + f"Python {v['python']}.",
        f"{doc['rounds']} rounds; each renders every renderer at every spp once, the renderers' order "
        "rotating; the tables give medians over the rounds.", "",
        "How each is timed:",
        "- durer: the whole `durer render` process (wall, and its CPU time from the kernel's child "
        "rusage), which includes start-up, scene load and writing the EXR; beside it the render time "
        "durer prints (one decimal) and its CPU time. " + (
            "Seed = round." if doc.get("durer_seed") == "round" else "Seed 0 every round, so its RMSE is the same each round."),
        "- Mitsuba: `mi.render` in one Python process that loaded the scene once, until the image is "
        "evaluated (`dr.eval`, `dr.sync_thread`), after a warm-up render at the same spp (JIT compile "
        "excluded); the warm-up's time is the first-render column. " + (
            "Dr.Jit's on-disk kernel cache (~/.drjit) was warm from earlier runs, so the first render "
            "mostly loads kernels rather than compiling them. " if doc.get("drjit_kernel_cache", "warm").startswith("warm")
            else "Dr.Jit's on-disk kernel cache was empty (HOME an empty folder), so the first render of the "
            "process (the first scene's lowest spp) compiles the kernels; a later first render at another spp "
            "or scene compiles only what differs. ") + "Seed 100 + round (the reference used seeds 0 to 15).",
    ]
    if with_cycles:
        lines.append("- Cycles: a Blender process per render (`blender -b --factory-startup`, "
                     "scripts/peers/cycles_scene.py), timing `bpy.ops.render.render` inside it: Cycles' scene "
                     "sync, BVH build and sampling, not the EXR write (the render columns), and beside it the "
                     "whole process, whose Blender start-up and scene build (UV spheres of 256 x 128 "
                     "segments) take most of 10 s. Seed 100 + round. Cycles' scene is not quite the others' "
                     "(scripts/peers/cycles_scene.py says how: UV spheres; no complex-index Fresnel, so "
                     "gold is a Principled metal), so its RMSE against Mitsuba's image has a bias of its "
                     "own; the noise RMSE leaves bias out and compares all three alike.")
    lines += [
        "",
        ("The images are at the committed references' size, not 512 x 512: the references are 4096 spp "
         "at that size." if not doc.get("size") else
         f"The images are {doc['size']} pixels high (each scene keeps its aspect), against 4096-spp Mitsuba "
         f"references made by `render_mitsuba.py SCENE --size {doc['size']} --variance --out .peers/refs` "
         "(not committed: 3 MB each; the command remakes them)."), "",
        "Two errors, each over every pixel and channel:",
        "- RMSE against Mitsuba's 4096-spp reference. The reference's own noise, sqrt(mean of its "
        "variance image), is a floor under every RMSE; 'RMSE without ref. noise' is sqrt(RMSE^2 - floor^2).",
        "- noise RMSE: a render's RMSE about its own expectation, sqrt(mean over pairs of rounds of "
        "mean((A - B)^2) / 2), the renders A and B of one spp having independent seeds. It needs no "
        "reference and leaves out bias; it is the error that more samples reduce.",
    ]
    if max(m["loadavg_start"][0], m["loadavg_end"][0]) > m["cpus"]:
        lines += ["", "The load average exceeded the core count: the renderers shared the cores with other "
                  "jobs (see each scene's cores-in-use line), so the CPU-time ratios are the steadier "
                  "comparison; the wall times are of this machine in this state."]
    for res in doc["results"]:
        floor = reference_floor(res)
        rm = res.get("reference_mean_rgb")
        lines += ["", f"## {res['scene']}, {res['width']} x {res['height']}", "",
                  f"durer: `{res['durer_command'].replace(REPO + os.sep, '')}`; Mitsuba scene load (`mi.load_dict`) "
                  f"{res['mitsuba_scene_load_s']:.3f} s, not in the times."]
        if res.get("cycles_command"):
            lines.append(f"Cycles: `{res['cycles_command'].replace(REPO + os.sep, '')}`.")
        lines += [(f"Reference noise floor: RMSE {floor:.5f}." if floor else "No reference variance image.")
                  + (f" Reference mean RGB {rm[0]:.4f} {rm[1]:.4f} {rm[2]:.4f}." if rm else ""), "",
                  "| renderer | spp | median process wall s | median process CPU s | render wall s (CPU s) | "
                  "Mitsuba first render wall s (CPU s) | RMSE (median; min-max) | RMSE without ref. noise | noise RMSE | mean RGB / reference's |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for r in res["summary"]:
            e = r["median_rmse"]
            clean = math.sqrt(max(e * e - floor * floor, 0.0)) if floor else float("nan")
            who = r["renderer"]
            render = (f"{r['median_printed_render_s']:.1f} ({r['median_printed_cpu_s']:.3f})" if who == "durer" else
                      f"{r['median_render_wall_s']:.3f} ({r['median_render_cpu_s']:.3f})" if who == "cycles" else
                      f"{r['median_wall_s']:.3f} ({r['median_cpu_s']:.3f})")
            first = (f"{r['first_render_wall_s']:.3f} ({r['first_render_cpu_s']:.3f})" if who == "mitsuba" else "")
            spread = f"; {r['rmse_min']:.5f}-{r['rmse_max']:.5f}" if r["rmse_min"] != r["rmse_max"] else ""
            noise = f"{r['noise_rmse']:.5f}" if r.get("noise_rmse") else ""
            mean = (" ".join(f"{a / b:.4f}" for a, b in zip(r["mean_rgb"], rm)) if rm and r.get("mean_rgb") else "")
            lines.append(f"| {who} | {r['spp']} | {r['median_wall_s']:.3f} | {r['median_cpu_s']:.3f} | "
                         f"{render} | {first} | {e:.5f}{spread} | {clean:.5f} | {noise} | {mean} |")
        tables = res["ratio_at_equal_rmse"]
        for err, title in (("median_rmse", "RMSE against the reference"), ("noise_rmse", "noise RMSE")):
            for peer, kinds in tables.get(err, {}).items():
                if err == "median_rmse" and peer == "cycles":
                    continue  # Cycles' scene differs: its RMSE against Mitsuba's image carries that bias
                lines += ["", f"durer time / {LABEL[peer]} time at equal {title} (log-log interpolation between "
                          "ladder points, medians; > 1: durer slower; in brackets the two interpolated times; "
                          "'render' is each renderer's own render time, 'process' durer's whole process):", "",
                          f"| {title} | " + " | ".join(f"durer {k}" for k in kinds) + " |",
                          "|---|" + "---|" * len(kinds)]
                levels = sorted({x["rmse"] for rows in kinds.values() for x in rows}, reverse=True)
                for e in levels:
                    cells = []
                    for rows in kinds.values():
                        hit = [x for x in rows if x["rmse"] == e]
                        cells.append(f"{hit[0]['ratio']:.2f} ({hit[0]['durer_s']:.2f} s / {hit[0]['peer_s']:.2f} s)"
                                     if hit else "")
                    lines.append(f"| {e:.5f} | " + " | ".join(cells) + " |")
        use = {}
        for who in RENDERERS:
            rows = [r for r in res["summary"] if r["renderer"] == who and r[RENDER_WALL[who]] > 1]
            if rows:
                use[who] = statistics.median(r[RENDER_CPU[who]] / r[RENDER_WALL[who]] for r in rows)
        lines += ["", "Cores in use (median render CPU time / render wall time over the renders longer than 1 s): " +
                  ", ".join(f"{who} {u:.2f}" for who, u in use.items()) + "."]
    lines += ["", f"Data: `{base}.json` (every measurement of every round); chart: `{base}.png`.",
              f"![RMSE against time]({base}.png)", ""]
    with open(path, "w") as f:
        f.write("\n".join(lines))


def report(json_path):
    with open(json_path) as f:
        doc = json.load(f)
    out = os.path.splitext(json_path)[0]
    for res in doc["results"]:  # derived from the medians: recomputed, so that an older JSON gets every table
        reference_floor(res)
        res["ratio_at_equal_rmse"] = ratio_tables(res)
    with open(json_path, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    chart(doc["results"], out + ".png")
    markdown(doc, out + ".md", os.path.basename(out))
    print(f"wrote {out}.png, {out}.md")


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--report":
        return report(sys.argv[2])
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("durer")
    ap.add_argument("scenes", nargs="*", default=["cornell_gi"])
    ap.add_argument("--spp", type=int, nargs="+", default=[4, 16, 64, 256])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--size", type=int, help="image height (the width keeps the scene's aspect); the reference "
                    "is .peers/refs/SCENE_mitsuba_WxH.exr (see --refs)")
    ap.add_argument("--refs", default=os.path.join(REPO, ".peers", "refs"),
                    help="folder of the --size references (default .peers/refs)")
    ap.add_argument("--cycles", action="store_true", help="also time Blender's Cycles (scripts/peers/install-blender)")
    ap.add_argument("--blender", default="blender")
    ap.add_argument("--out", default=os.path.join(REPO, "docs", "measurements", "peer_speed"))
    ap.add_argument("--warm-kernel-cache", action="store_true",
                    help="keep Dr.Jit's on-disk kernel cache ($HOME/.drjit); by default Mitsuba runs with HOME "
                         "set to an empty folder, so that its first render compiles its kernels")
    args = ap.parse_args()
    if args.cycles and args.rounds < 2:
        print("speed: the noise RMSE needs 2 rounds or more", file=sys.stderr)
    for name in args.scenes:  # fail before measuring anything
        reference_path(name, args.size, args.refs)

    global DURER_ENV
    DURER_ENV = dict(os.environ)
    if not args.warm_kernel_cache:
        os.environ["HOME"] = tempfile.mkdtemp(prefix="durer-speed-home-")

    load_start = loadavg()
    started = datetime.datetime.now(datetime.timezone.utc)
    mi = render_mitsuba.import_mitsuba()
    import drjit as dr
    dr.set_thread_count(args.threads)
    work = tempfile.mkdtemp(prefix="durer-speed-")
    version = subprocess.run([args.durer, "--version"], capture_output=True, text=True)
    blender = None
    if args.cycles:
        b = subprocess.run([args.blender, "--version"], capture_output=True, text=True, env=DURER_ENV)
        blender = next((line.strip() for line in b.stdout.splitlines() if line.startswith("Blender ")), "Blender")
    results = [measure(args, n, mi, dr, work) for n in args.scenes]
    load_end = loadavg()
    doc = {
        "started_utc": started.isoformat(timespec="seconds"),
        "finished_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "command": " ".join([os.path.relpath(sys.executable, REPO) if sys.executable.startswith(REPO) else sys.executable,
                             os.path.relpath(os.path.abspath(__file__), REPO)] + sys.argv[1:]),
        "machine": {"cpus": os.cpu_count(), "cpu": platform.processor() or platform.machine(),
                    "loadavg_start": load_start, "loadavg_end": load_end, "shared": True},
        "threads": args.threads, "rounds": args.rounds, "spp": args.spp, "size": args.size,
        "durer_seed": "round",
        "drjit_kernel_cache": "warm ($HOME/.drjit)" if args.warm_kernel_cache else "cold (HOME an empty folder)",
        "versions": {"mitsuba": mi.__version__, "drjit": dr.__version__, "variant": render_mitsuba.VARIANT,
                     "drjit_threads": dr.thread_count(), "blender": blender,
                     "durer": (version.stdout + version.stderr).strip() or None, "python": platform.python_version()},
        "results": results,
    }
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out + ".json", "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    chart(results, args.out + ".png")
    markdown(doc, args.out + ".md", os.path.basename(args.out))
    print(f"load average start {load_start}, end {load_end}")
    for res in results:
        print(f"\n{res['scene']} {res['width']}x{res['height']}")
        print(f"  {'renderer':8} {'spp':>5} {'wall s':>8} {'CPU s':>8} {'RMSE':>9} {'noise':>9}")
        for r in res["summary"]:
            print(f"  {r['renderer']:8} {r['spp']:5} {r['median_wall_s']:8.3f} {r['median_cpu_s']:8.3f} "
                  f"{r['median_rmse']:9.5f} {r['noise_rmse'] or float('nan'):9.5f}")
        for err, peers in res["ratio_at_equal_rmse"].items():
            for peer, kinds in peers.items():
                rows = kinds["render CPU / render CPU"]
                print(f"  {err} durer/{peer} render CPU: " + ", ".join(f"{x['rmse']:.4f}: {x['ratio']:.2f}" for x in rows))
    print(f"\nwrote {args.out}.json, {args.out}.png, {args.out}.md")


if __name__ == "__main__":
    main()

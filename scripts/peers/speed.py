#!/usr/bin/env python3
"""Time to reach a given RMSE against the Mitsuba reference: durer's path integrator against
Mitsuba 3's llvm_ad_rgb, both on 2 threads, measured in interleaved passes, both renderers in the
same run.

  .peers/venv/bin/python scripts/peers/speed.py DURER_BINARY [SCENE ...] [--spp 4 16 64 256]
      [--rounds 3] [--threads 2] [--out docs/measurements/peer_speed]

SCENE is a name from scenes.py (default cornell_gi), rendered at the size of its committed
reference tests/data/peers/SCENE_mitsuba.exr (4096 spp). Each round renders every renderer at
every spp once; the renderers' order alternates from round to round. Reported per (renderer,
spp): the median over the rounds of the wall time and of the CPU time, and the RMSE against
the reference (over every pixel and channel).

  durer    a whole `durer render` process per measurement (wall, and the child's CPU time,
           RUSAGE_CHILDREN), plus the render time and CPU time durer prints ("... 0.2 s (CPU 0.150 s)").
           Seed 0 every round, so its RMSE is the same every round.
  Mitsuba  one process (this one) holds the loaded scene; at each spp a warm-up render (its
           JIT compile included: reported separately as the first render) precedes the timed
           renders, which time mi.render until its image is evaluated (dr.eval, dr.sync_thread);
           CPU time is this process's. Dr.Jit's kernel cache starts empty (HOME an empty folder)
           unless --warm-kernel-cache. Seed 100 + round for the timed render, 200 + spp for the
           warm-up: never the reference's seeds 0..15 (its 16 passes), whose samples the
           reference already holds.

The ratio durer / Mitsuba at equal RMSE interpolates log(time) linearly in log(RMSE) between
each renderer's ladder points (median times, median RMSE), at every ladder RMSE of either
renderer inside both curves' range.

The reference has noise of its own: sqrt(mean(SCENE_mitsuba_variance.exr)), the RMSE of the
reference's mean around its expectation, is a floor under every measured RMSE. The report gives
it, and the RMSE with it taken out, sqrt(RMSE^2 - floor^2), beside the measured one (measured
RMSE^2 = the render's own MSE + the reference's, the two being independent).

Writes OUT.json, OUT.png (RMSE against time, log-log) and OUT.md (tables).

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
DURER_TIME = re.compile(r"([0-9.]+) s \(CPU ([0-9.]+) s\)")


def loadavg():
    with open("/proc/loadavg") as f:
        return [float(x) for x in f.read().split()[:3]]


def rmse(a, b):
    import numpy as np
    return float(np.sqrt(np.mean((np.asarray(a, dtype=np.float64) - b) ** 2)))


def durer_command(durer, s, spp, width, height, threads, out):
    scene_file = os.path.join(DATA, s.name + ".json")
    return [durer, "render", scene_file, "-o", out, "--spp", str(spp), "--integrator", "path",
            "--width", str(width), "--height", str(height), "--pixel-sampling", "uniform",
            "--filter", "box", "--max-depth", str(s.max_depth - 1), "--threads", str(threads)]


def run_durer(durer, s, spp, width, height, threads, ref, work):
    out = os.path.join(work, f"{s.name}_durer_{spp}.exr")
    cmd = durer_command(durer, s, spp, width, height, threads, out)
    start = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=DURER_ENV)
    stdout, stderr = p.communicate()
    wall = time.monotonic() - start
    # communicate() has reaped the child: timed_child takes its CPU time from RUSAGE_CHILDREN.
    if p.returncode != 0:
        raise SystemExit(f"speed: durer exited {p.returncode}: {stdout}{stderr}")
    m = DURER_TIME.search(stdout + stderr)
    return {"wall_s": wall, "printed_render_s": float(m.group(1)) if m else None,
            "printed_cpu_s": float(m.group(2)) if m else None,
            "rmse": rmse(compare.read_exr(out), ref), "log": (stdout + stderr).strip()}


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
    return np.array(img, dtype=np.float64)[..., :3], wall, cpu


def interp_time(curve, target):
    """log-log interpolation of time at RMSE target on a curve [(time, rmse)] (any order);
    None outside its range."""
    pts = sorted(curve, key=lambda p: p[1])
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if e0 <= target <= e1:
            if e1 == e0:
                return t0
            f = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0)))
    return None


def ratios(durer_curve, mitsuba_curve):
    levels = sorted({e for _, e in durer_curve} | {e for _, e in mitsuba_curve}, reverse=True)
    rows = []
    for e in levels:
        td, tm = interp_time(durer_curve, e), interp_time(mitsuba_curve, e)
        if td is not None and tm is not None:
            rows.append({"rmse": e, "durer_s": td, "mitsuba_s": tm, "ratio": td / tm})
    return rows


def measure(durer, name, spps, rounds, threads, mi, dr, work):
    s = scenes.scene(name)
    ref_path = os.path.join(DATA, f"{name}_mitsuba.exr")
    ref = compare.read_exr(ref_path)
    height, width = ref.shape[:2]
    t0 = time.monotonic()
    scene = mi.load_dict(scenes.mitsuba_scene(s, spp=spps[0], width=width, height=height))
    load_s = time.monotonic() - t0
    first = {}
    raw = {"durer": {n: [] for n in spps}, "mitsuba": {n: [] for n in spps}}
    for r in range(rounds):
        order = ["durer", "mitsuba"] if r % 2 == 0 else ["mitsuba", "durer"]
        for who in order:
            for n in spps:
                if who == "durer":
                    m = timed_child(run_durer, durer, s, n, width, height, threads, ref, work)
                    m.pop("log")
                else:
                    if n not in first:
                        _, w, c = mitsuba_render(mi, dr, scene, n, 200 + n)
                        first[n] = {"wall_s": w, "cpu_s": c}
                    img, w, c = mitsuba_render(mi, dr, scene, n, 100 + r)
                    m = {"wall_s": w, "cpu_s": c, "rmse": rmse(img, ref), "seed": 100 + r}
                m["round"] = r
                raw[who][n].append(m)
                print(f"{name} round {r} {who:7} {n:5} spp: wall {m['wall_s']:.3f} s, CPU {m['cpu_s']:.3f} s, "
                      f"RMSE {m['rmse']:.5f}", flush=True)
    summary = []
    for who in ("durer", "mitsuba"):
        for n in spps:
            ms = raw[who][n]
            row = {"renderer": who, "spp": n,
                   "median_wall_s": statistics.median(m["wall_s"] for m in ms),
                   "median_cpu_s": statistics.median(m["cpu_s"] for m in ms),
                   "median_rmse": statistics.median(m["rmse"] for m in ms),
                   "rmse_min": min(m["rmse"] for m in ms), "rmse_max": max(m["rmse"] for m in ms)}
            if who == "durer":
                row["median_printed_render_s"] = statistics.median(m["printed_render_s"] for m in ms)
                row["median_printed_cpu_s"] = statistics.median(m["printed_cpu_s"] for m in ms)
            else:
                row["first_render_wall_s"] = first[n]["wall_s"]
                row["first_render_cpu_s"] = first[n]["cpu_s"]
            summary.append(row)
    return {
        "scene": name, "width": width, "height": height,
        "reference": os.path.relpath(ref_path, REPO), "reference_spp": compare.REFERENCE_SPP,
        "durer_command": " ".join(durer_command(durer, s, "SPP", width, height, threads, "OUT.exr")),
        "mitsuba_scene_load_s": load_s,
        "summary": summary, "raw": raw,
        "ratio_at_equal_rmse": ratio_tables(summary),
    }


def chart(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, len(results), figsize=(6 * len(results), 9), squeeze=False)
    for col, res in enumerate(results):
        floor = reference_floor(res)
        for row, (kind, durer_own) in enumerate((("wall", "median_printed_render_s"), ("CPU", "median_printed_cpu_s"))):
            ax = axes[row][col]
            key = "median_wall_s" if kind == "wall" else "median_cpu_s"
            for who, style, label in (("durer", "o-", f"durer path (process {kind})"),
                                      ("mitsuba", "s-", f"Mitsuba 3 llvm_ad_rgb (mi.render {kind}, warm)")):
                rows = [r for r in res["summary"] if r["renderer"] == who]
                ax.loglog([r[key] for r in rows], [r["median_rmse"] for r in rows], style, label=label)
                for r in rows:
                    ax.annotate(f"{r['spp']}", (r[key], r["median_rmse"]), textcoords="offset points",
                                xytext=(4, 4), fontsize=7)
            rows = [r for r in res["summary"] if r["renderer"] == "durer"]
            ax.loglog([r[durer_own] for r in rows], [r["median_rmse"] for r in rows], "o:",
                      color="C0", alpha=0.5, label=f"durer path (render {kind} it prints)")
            if floor:
                ax.axhline(floor, color="grey", ls="--", lw=0.8, label="reference's own noise (RMSE floor)")
            ax.set_xlabel(f"median {kind} time, s (2 threads, shared machine)")
            ax.set_ylabel("RMSE against Mitsuba 4096 spp")
            ax.set_title(f"{res['scene']} {res['width']}x{res['height']}, {kind} time; spp labelled")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def reference_floor(res):
    import numpy as np
    path = os.path.join(REPO, os.path.splitext(res["reference"])[0] + "_variance.exr")
    if not os.path.exists(path):
        return None
    return float(np.sqrt(np.mean(compare.read_exr(path))))


def ratio_tables(summary):
    def curve(who, key):
        return [(r[key], r["median_rmse"]) for r in summary if r["renderer"] == who]
    return {
        "durer_process_wall_over_mitsuba_render_wall": ratios(curve("durer", "median_wall_s"), curve("mitsuba", "median_wall_s")),
        "durer_printed_render_over_mitsuba_render_wall": ratios(curve("durer", "median_printed_render_s"),
                                                                curve("mitsuba", "median_wall_s")),
        "durer_process_cpu_over_mitsuba_render_cpu": ratios(curve("durer", "median_cpu_s"), curve("mitsuba", "median_cpu_s")),
        "durer_printed_cpu_over_mitsuba_render_cpu": ratios(curve("durer", "median_printed_cpu_s"),
                                                            curve("mitsuba", "median_cpu_s")),
    }


def markdown(doc, path, base):
    m, v = doc["machine"], doc["versions"]
    lines = [
        "# Speed at equal error: durer path against Mitsuba 3", "",
        f"Measured {doc['started_utc']} to {doc['finished_utc']} (UTC) by", "",
        "```", doc["command"], "```", "",
        f"Machine: {m['cpus']} cores ({m['cpu']}), shared with other jobs while this ran; load average "
        f"(1, 5, 15 min, /proc/loadavg) {' '.join(map(str, m['loadavg_start']))} at the start, "
        f"{' '.join(map(str, m['loadavg_end']))} at the end. Both renderers on {doc['threads']} threads "
        f"(durer `--threads {doc['threads']}`; Dr.Jit `set_thread_count({doc['threads']})`, thread_count() "
        f"{v['drjit_threads']}).",
        f"Versions: {v['durer']}; Mitsuba {v['mitsuba']}, Dr.Jit {v['drjit']}, `{v['variant']}`; Python {v['python']}.",
        f"{doc['rounds']} rounds; each renders every renderer at every spp once, the renderers' order "
        "alternating; the tables give medians over the rounds.", "",
        "How each is timed:",
        "- durer: the whole `durer render` process (wall, and its CPU time from the kernel's child "
        "rusage), which includes start-up, scene load and writing the EXR; beside it the render time "
        "durer prints (one decimal) and its CPU time. Seed 0 every round, so its RMSE is the same each round.",
        "- Mitsuba: `mi.render` in one Python process that loaded the scene once, until the image is "
        "evaluated (`dr.eval`, `dr.sync_thread`), after a warm-up render at the same spp (JIT compile "
        "excluded); the warm-up's time is the first-render column. " + (
            "Dr.Jit's on-disk kernel cache (~/.drjit) was warm from earlier runs, so the first render "
            "mostly loads kernels rather than compiling them. " if doc.get("drjit_kernel_cache", "warm").startswith("warm")
            else "Dr.Jit's on-disk kernel cache was empty (HOME an empty folder), so the first render of the "
            "process (the first scene's lowest spp) compiles the kernels; a later first render at another spp "
            "or scene compiles only what differs. ") + "Seed 100 + round (the reference used seeds 0 to 15), so its RMSE varies by round: "
        "the table gives the median and the range.",
        "",
        "The images are at the committed references' size (128 x 128, "
        "rough_materials 256 x 128), not 512 x 512: the references are 4096 spp at that size, and a "
        "512 x 512 4096-spp reference takes too long on 2 shared cores. Cycles is not in this run.", "",
        "RMSE is over every pixel and channel, against tests/data/peers/SCENE_mitsuba.exr (4096 spp). "
        "The reference's own noise, sqrt(mean of its variance image), is a floor under every RMSE; "
        "'RMSE without ref. noise' is sqrt(RMSE^2 - floor^2). durer's RMSE is of one seed; Mitsuba's "
        "spread over its seeds (min-max) shows how far one seed's RMSE may be from the median.",
    ]
    if max(m["loadavg_start"][0], m["loadavg_end"][0]) > m["cpus"]:
        lines += ["", "The load average exceeded the core count: the renderers shared the cores with other "
                  "jobs (see each scene's cores-in-use line), so the CPU-time ratios are the steadier "
                  "comparison; the wall times are of this machine in this state."]
    for res in doc["results"]:
        floor = reference_floor(res)
        lines += ["", f"## {res['scene']}, {res['width']} x {res['height']}", "",
                  f"durer: `{res['durer_command'].replace(REPO + os.sep, '')}`; Mitsuba scene load (`mi.load_dict`) "
                  f"{res['mitsuba_scene_load_s']:.3f} s, not in the times.",
                  (f"Reference noise floor: RMSE {floor:.5f}." if floor else "No reference variance image."), "",
                  "| renderer | spp | median wall s | median CPU s | durer printed render s (CPU s) | "
                  "Mitsuba first render wall s (CPU s) | RMSE (median; min-max) | RMSE without ref. noise |",
                  "|---|---|---|---|---|---|---|---|"]
        for r in res["summary"]:
            e = r["median_rmse"]
            clean = math.sqrt(max(e * e - floor * floor, 0.0)) if floor else float("nan")
            printed = (f"{r['median_printed_render_s']:.1f} ({r['median_printed_cpu_s']:.3f})"
                       if r["renderer"] == "durer" else "")
            first = (f"{r['first_render_wall_s']:.3f} ({r['first_render_cpu_s']:.3f})"
                     if r["renderer"] == "mitsuba" else "")
            spread = f"; {r['rmse_min']:.5f}-{r['rmse_max']:.5f}" if r["rmse_min"] != r["rmse_max"] else ""
            lines.append(f"| {r['renderer']} | {r['spp']} | {r['median_wall_s']:.3f} | {r['median_cpu_s']:.3f} | "
                         f"{printed} | {first} | {e:.5f}{spread} | {clean:.5f} |")
        lines += ["", "Ratio durer time / Mitsuba time at equal RMSE (log-log interpolation between ladder "
                  "points, medians; > 1: durer slower; in brackets the two interpolated times):", "",
                  "| RMSE | durer process wall / Mitsuba render wall | durer printed render / Mitsuba render wall "
                  "| durer process CPU / Mitsuba render CPU | durer printed CPU / Mitsuba render CPU |",
                  "|---|---|---|---|---|"]
        tables = ratio_tables(res["summary"])
        levels = sorted({x["rmse"] for rows in tables.values() for x in rows}, reverse=True)
        for e in levels:
            cells = []
            for rows in tables.values():
                hit = [x for x in rows if x["rmse"] == e]
                cells.append(f"{hit[0]['ratio']:.2f} ({hit[0]['durer_s']:.2f} s / {hit[0]['mitsuba_s']:.2f} s)"
                             if hit else "")
            lines.append(f"| {e:.5f} | " + " | ".join(cells) + " |")
        use = {who: statistics.median(r["median_cpu_s"] / r["median_wall_s"] for r in res["summary"]
                                      if r["renderer"] == who and r["median_wall_s"] > 1)
               for who in ("durer", "mitsuba")
               if any(r["renderer"] == who and r["median_wall_s"] > 1 for r in res["summary"])}
        lines += ["", "Cores in use (median CPU time / wall time over the renders longer than 1 s): " +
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
        res["ratio_at_equal_rmse"] = ratio_tables(res["summary"])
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
    ap.add_argument("--out", default=os.path.join(REPO, "docs", "measurements", "peer_speed"))
    ap.add_argument("--warm-kernel-cache", action="store_true",
                    help="keep Dr.Jit's on-disk kernel cache ($HOME/.drjit); by default Mitsuba runs with HOME "
                         "set to an empty folder, so that its first render compiles its kernels")
    args = ap.parse_args()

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
    results = [measure(args.durer, n, args.spp, args.rounds, args.threads, mi, dr, work) for n in args.scenes]
    load_end = loadavg()
    doc = {
        "started_utc": started.isoformat(timespec="seconds"),
        "finished_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "command": " ".join([os.path.relpath(sys.executable, REPO) if sys.executable.startswith(REPO) else sys.executable,
                             os.path.relpath(os.path.abspath(__file__), REPO)] + sys.argv[1:]),
        "machine": {"cpus": os.cpu_count(), "cpu": platform.processor() or platform.machine(),
                    "loadavg_start": load_start, "loadavg_end": load_end, "shared": True},
        "threads": args.threads, "rounds": args.rounds, "spp": args.spp,
        "drjit_kernel_cache": "warm ($HOME/.drjit)" if args.warm_kernel_cache else "cold (HOME an empty folder)",
        "versions": {"mitsuba": mi.__version__, "drjit": dr.__version__, "variant": render_mitsuba.VARIANT,
                     "drjit_threads": dr.thread_count(),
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
        print(f"  {'renderer':8} {'spp':>5} {'wall s':>8} {'CPU s':>8} {'RMSE':>9}")
        for r in res["summary"]:
            print(f"  {r['renderer']:8} {r['spp']:5} {r['median_wall_s']:8.3f} {r['median_cpu_s']:8.3f} "
                  f"{r['median_rmse']:9.5f}")
        for k, rows in res["ratio_at_equal_rmse"].items():
            print(f"  {k}: " + ", ".join(f"RMSE {x['rmse']:.4f}: {x['ratio']:.2f}" for x in rows))
    print(f"\nwrote {args.out}.json, {args.out}.png, {args.out}.md")


if __name__ == "__main__":
    main()

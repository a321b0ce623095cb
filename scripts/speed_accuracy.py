#!/usr/bin/python3
"""Speed–accuracy chart: error against a converged reference vs. render time, per strategy.

For each sampling strategy and each budget on its ladder, renders the scene with `durer render`
(median of --runs runs, taken in rounds over all the points), compares the EXR with the reference by `durer diff` (RMSE and relative
MSE of linear radiance), and writes a CSV and a log–log chart of error against time.

  scripts/speed_accuracy.py --durer build-chart/bin/durer \
      --scene assets/scenes/sphereflake_area_light.json --reference ref.exr \
      --csv speed_accuracy.csv --chart assets/readme/speed_accuracy.png

Two families of strategies:
  pixels: random, stratified, adaptive-contrast, adaptive-variance (light samples fixed)
  lights: random, stratified, stratified + adaptive penumbra (pixel samples fixed)
The light-sample count is a property of the scene's area light, so the light ladder writes a
copy of the scene per budget (beside a copy of any included NFF file).
"""
import argparse
import csv
import json
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

# (family, strategy label, CLI flags without the budget, ladder of budgets, budget -> flags)
PIXEL_LIGHT_SAMPLES = 4     # shadow rays per area light per pixel sample in the pixel family
LIGHT_FAMILY_SPP = 4        # pixel samples in the light family


def pixel_strategies():
    spp = [1, 4, 16, 64]
    return [
        ("pixels", "random", spp, lambda b: ["--pixel-sampling", "uniform", "--pixel-pattern", "random", "--spp", str(b)]),
        ("pixels", "stratified", spp, lambda b: ["--pixel-sampling", "uniform", "--pixel-pattern", "stratified", "--spp", str(b)]),
        # Whitted's corner subdivision: the budget is the contrast threshold (depth 3 = up to 64 cells).
        ("pixels", "adaptive-contrast", [0.2, 0.1, 0.05, 0.02],
         lambda b: ["--pixel-sampling", "adaptive-contrast", "--contrast-threshold", str(b), "--contrast-max-depth", "3"]),
        # The (0,2)-sequence: stratified at every count (the positions adaptive-variance uses).
        ("pixels", "sobol", spp, lambda b: ["--pixel-sampling", "uniform", "--pixel-pattern", "sobol", "--spp", str(b)]),
        # Batches of 4 until the standard error is under the threshold times the mean; cap 64 spp.
        ("pixels", "adaptive-variance (relative)", [0.2, 0.1, 0.05, 0.02],
         lambda b: ["--pixel-sampling", "adaptive-variance", "--variance-criterion", "relative",
                    "--variance-threshold", str(b), "--variance-min-samples", "4", "--spp", "64"]),
        # Batches of 4 until sigma / n is under the threshold (Neyman allocation); cap 256 spp.
        ("pixels", "adaptive-variance (neyman)", [0.02, 0.01, 0.005, 0.002, 0.001],
         lambda b: ["--pixel-sampling", "adaptive-variance", "--variance-criterion", "neyman",
                    "--variance-threshold", str(b), "--variance-min-samples", "4", "--spp", "256"]),
        # The same with each pixel's cost (mean rays per sample, r): n in proportion to
        # sigma / sqrt(r). Thresholds about neyman's over the typical sqrt(r) of 3.
        ("pixels", "adaptive-variance (neyman-cost)", [0.006, 0.003, 0.0015, 0.0006, 0.0003],
         lambda b: ["--pixel-sampling", "adaptive-variance", "--variance-criterion", "neyman-cost",
                    "--variance-threshold", str(b), "--variance-min-samples", "4", "--spp", "256"]),
    ]


def light_strategies():
    n = [1, 4, 16, 64]
    base = ["--pixel-sampling", "uniform", "--pixel-pattern", "stratified", "--spp", str(LIGHT_FAMILY_SPP)]
    return [
        ("lights", "random", n, lambda b: base + ["--light-sampling", "random"]),
        ("lights", "stratified", n, lambda b: base + ["--light-sampling", "stratified"]),
        ("lights", "stratified+adaptive-penumbra", [4, 16, 64],  # 4 corner rays first: N >= 4
         lambda b: base + ["--light-sampling", "stratified", "--adaptive-penumbra"]),
        # POV-Ray's "adaptive 1": a 3 x 3 grid of rays first (N >= 9).
        ("lights", "stratified+adaptive-penumbra level 1", [16, 64],
         lambda b: base + ["--light-sampling", "stratified", "--adaptive-penumbra", "--adaptive-penumbra-level", "1"]),
        # The same, with the sub-grids taken as wholly lit integrated by Lambert's formula.
        ("lights", "stratified+adaptive-penumbra level 1, exact lit", [16, 64],
         lambda b: base + ["--light-sampling", "stratified", "--adaptive-penumbra-level", "1", "--adaptive-penumbra", "--exact-lit-subgrids"]),
    ]


def scene_with_light_samples(scene_path, samples, workdir):
    """A copy of the scene whose area lights trace `samples` shadow rays each."""
    with open(scene_path) as f:
        scene = json.load(f)
    for light in scene.get("lights", []):
        if light.get("type") in ("quad", "disk", "sphere"):
            light["samples"] = samples
    nff = scene.get("include_nff")
    if nff:
        src = os.path.join(os.path.dirname(os.path.abspath(scene_path)), nff)
        dst = os.path.join(workdir, os.path.basename(nff))
        if not os.path.exists(dst):
            shutil.copy(src, dst)
        scene["include_nff"] = os.path.basename(nff)
    out = os.path.join(workdir, f"scene_n{samples}.json")
    with open(out, "w") as f:
        json.dump(scene, f)
    return out


SUMMARY = re.compile(r"\|\s*([\d.]+)\s*samples/pixel")
SAVED = re.compile(r"(\d+)\s+shadow rays saved")
RAYS = re.compile(r"(\d+) primary, (\d+) shadow, (\d+) secondary rays")
WALL = re.compile(r"on \d+ threads?: ([\d.]+) s")
RENDER_CPU = re.compile(r"\(CPU ([\d.]+) s\)")
# The time axis: CPU seconds of the render itself, as durer reports it (all threads, from the
# first ray to the last). The process's own CPU time (cpu_s_median) adds about 0.4 s of
# start-up that is the same for every strategy (the dynamic loader binding OpenImageIO's
# libraries) and that would push every ratio towards 1 at small budgets.
TIME = "render_cpu_s_median"


def render(durer, scene, flags, out, threads, extra):
    """One render; returns (wall seconds measured here, cpu seconds, durer's summary line)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run([durer, "render", scene, *flags, "--threads", str(threads), *extra, "-o", out],
                       capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        sys.exit(f"durer render failed ({p.returncode}): {' '.join(flags)}\n{p.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    summary = [l for l in p.stderr.splitlines() if "samples/pixel" in l]
    return wall, cpu, summary[-1] if summary else ""


def diff(durer, reference, test):
    p = subprocess.run([durer, "diff", reference, test], capture_output=True, text=True)
    text = p.stdout + p.stderr
    rmse = float(re.search(r"RMSE\s+([\d.eE+-]+|inf|nan)", text).group(1))
    rel = float(re.search(r"relative MSE\s+([\d.eE+-]+|inf|nan)", text).group(1))
    return rmse, rel


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--durer", default="build-chart/bin/durer")
    ap.add_argument("--scene", default="assets/scenes/sphereflake_area_light.json")
    ap.add_argument("--reference", required=True, help="converged EXR of the same scene and size")
    ap.add_argument("--width", type=int, default=0, help="override the scene's width (and height)")
    ap.add_argument("--runs", type=int, default=3, help="runs per point; the time is their median")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--family", choices=["pixels", "lights", "both"], default="both")
    ap.add_argument("--csv", default="speed_accuracy.csv")
    ap.add_argument("--chart", default="assets/readme/speed_accuracy.png")
    ap.add_argument("--plot-only", action="store_true", help="redraw the chart from --csv")
    ap.add_argument("--strategies", nargs="*", default=[],
                    help="measure only the strategies whose names are given (e.g. stratified "
                         "'adaptive-variance (neyman)'); default all of the family")
    args = ap.parse_args()

    if not args.plot_only:
        rows = measure(args)
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
    with open(args.csv) as f:
        rows = list(csv.DictReader(f))
    equal_error_ratios(rows)
    plot(rows, args.chart)


def equal_error_ratios(rows, baseline="stratified"):
    """The equal-error ratio: the time each adaptive point takes over the time the baseline takes to
    reach the same RMSE, the baseline's curve interpolated log-log between its measured points
    (points outside its range are not compared)."""
    import math
    base = sorted(((float(r["rmse"]), float(r[TIME])) for r in rows
                   if r["family"] == "pixels" and r["strategy"] == baseline), reverse=True)
    best = None
    for r in rows:
        if r["family"] != "pixels" or not r["strategy"].startswith("adaptive"):
            continue
        e, t = float(r["rmse"]), float(r[TIME])
        for (e0, t0), (e1, t1) in zip(base, base[1:]):
            if e1 <= e <= e0:
                f = math.log(e / e0) / math.log(e1 / e0)
                t_base = math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0)))
                ratio = t / t_base
                print(f"{r['strategy']} {r['budget']}: RMSE {e:.4g} in {t:.3g} CPU s; {baseline} needs "
                      f"{t_base:.3g} s: {ratio:.2f}x its time")
                if best is None or ratio < best[0]:
                    best = (ratio, r["strategy"], r["budget"])
                break
    if best:
        print(f"best: {best[1]} {best[2]} at {best[0]:.2f}x {baseline}'s time for the same RMSE (target <= 0.5x)")


def measure(args):
    extra = ["--width", str(args.width), "--height", str(args.width)] if args.width else []
    work = tempfile.mkdtemp(prefix="durer-speed-accuracy-")
    strategies = []
    if args.family in ("pixels", "both"):
        strategies += pixel_strategies()
    if args.family in ("lights", "both"):
        strategies += light_strategies()
    if args.strategies:
        strategies = [s for s in strategies if s[1] in args.strategies]
    # Every point once per round, round after round, so that the machine's load drifts over all
    # strategies alike: the equal-error ratios compare times taken minutes apart otherwise (one
    # measurement saw stratified's CPU time move by 24% between two such runs).
    points = []
    for family, name, ladder, flags_of in strategies:
        for budget in ladder:
            n = budget if family == "lights" else PIXEL_LIGHT_SAMPLES
            points.append({"family": family, "name": name, "budget": budget, "n": n, "flags": flags_of(budget),
                           "scene": scene_with_light_samples(args.scene, n, work),
                           "out": os.path.join(work, f"point{len(points)}.exr"),
                           "walls": [], "cpus": [], "render_cpus": [], "summary": ""})
    for round_index in range(args.runs):
        print(f"round {round_index + 1} of {args.runs}: {len(points)} renders", file=sys.stderr, flush=True)
        for p in points:
            wall, cpu, summary = render(args.durer, p["scene"], p["flags"], p["out"], args.threads, extra)
            p["walls"].append(wall)
            p["cpus"].append(cpu)
            c = RENDER_CPU.search(summary)
            p["render_cpus"].append(float(c.group(1)) if c else float("nan"))
            p["summary"] = summary
    rows = []
    for p in points:
        # Same flags and seed: every round writes the same image.
        rmse, rel = diff(args.durer, args.reference, p["out"])
        summary = p["summary"]
        m = SUMMARY.search(summary)
        r = RAYS.search(summary)
        s = SAVED.search(summary)
        d = WALL.search(summary)
        row = {
            "family": p["family"], "strategy": p["name"], "budget": p["budget"], "light_samples": p["n"],
            "wall_s_median": round(statistics.median(p["walls"]), 3),
            "wall_s_runs": " ".join(f"{x:.3f}" for x in p["walls"]),
            "render_s_durer": d.group(1) if d else "",
            "cpu_s_median": round(statistics.median(p["cpus"]), 3),
            "render_cpu_s_median": round(statistics.median(p["render_cpus"]), 3),
            "samples_per_pixel": m.group(1) if m else "",
            "shadow_rays": r.group(2) if r else "", "shadow_rays_saved": s.group(1) if s else "",
            "rmse": rmse, "relative_mse": rel,
        }
        print(",".join(str(v) for v in row.values()), flush=True)
        rows.append(row)
    shutil.rmtree(work, ignore_errors=True)
    return rows


def plot(rows, chart):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
    for col, family in enumerate(["pixels", "lights"]):
        for row_i, (metric, label) in enumerate([("rmse", "RMSE (linear radiance)"),
                                                 ("relative_mse", "relative MSE")]):
            ax = axes[row_i][col]
            for name in dict.fromkeys(r["strategy"] for r in rows if r["family"] == family):
                pts = [r for r in rows if r["family"] == family and r["strategy"] == name]
                pts.sort(key=lambda r: float(r[TIME]))
                ax.plot([float(r[TIME]) for r in pts], [float(r[metric]) for r in pts],
                        "o-", label=name)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.grid(True, which="both", alpha=0.3)
            ax.set_xlabel("render time, CPU seconds of the render (median of runs)")
            ax.set_ylabel(label)
            title = ("pixel sampling (%d light samples)" % PIXEL_LIGHT_SAMPLES if family == "pixels"
                     else "light sampling (%d spp stratified)" % LIGHT_FAMILY_SPP)
            ax.set_title(title)
            ax.legend(fontsize=8)
    fig.suptitle("durer: error vs time, sphereflake + glass sphere + quad area light")
    fig.tight_layout()
    os.makedirs(os.path.dirname(chart) or ".", exist_ok=True)
    fig.savefig(chart, dpi=90)
    print("wrote", chart)


if __name__ == "__main__":
    main()

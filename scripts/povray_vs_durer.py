#!/usr/bin/python3
"""durer against POV-Ray 3.7 on the Cornell box with a glass sphere and a 0.5 x 0.4 area light.

Each renderer is measured against its OWN converged render (their shading models differ), on a
ladder of settings; errors are computed by `durer diff` on the PNGs, i.e. in display space (durer's
PNG goes through its OCIO display transform, POV-Ray's is sRGB-encoded from assumed_gamma 1.0).
Two times are kept: the CPU time of the whole process, and the render's own CPU time as each
renderer reports it (POV-Ray's statistics, "Trace Time ... CPU-seconds total"; durer's summary
line, "(CPU ... s)"), which leaves out start-up, parsing and image output. Writes a CSV and a
chart of error against both times for both renderers.

  scripts/povray_vs_durer.py --durer build-chart/bin/durer --size 512 --csv pov.csv \
      --chart assets/readme/povray_vs_durer.png
"""
import argparse
import csv
import os
import re
import resource
import statistics
import subprocess
import tempfile
import time

POV = "assets/scenes/cornell_povray.pov"
DURER = "assets/scenes/cornell_area.json"

# POV-Ray: (label, antialiasing threshold or None, +R depth, area-light grid N x N, adaptive level)
POV_REFERENCE = ("reference", 0.01, 4, 33, 3)
POV_LADDER = [("no AA, 5x5", None, 3, 5, 1), ("+A0.3, 5x5", 0.3, 3, 5, 1),
              ("+A0.3, 9x9", 0.3, 3, 9, 1), ("+A0.1 +R4, 17x17", 0.1, 4, 17, 2)]
# durer: (label, flags, light samples)
# 256 spp: two independent 16-spp references differ by RMSE 0.0040 (display space), a noise floor
# that would count against every durer setting; at 256 spp it is about 4x lower.
DURER_REFERENCE = ("reference", ["--pixel-sampling", "uniform", "--spp", "256", "--light-sampling", "stratified"], 64)


def durer_reference(spp):
    label, flags, light = DURER_REFERENCE
    flags = list(flags)
    flags[flags.index("--spp") + 1] = str(spp)
    return (label, flags, light)
# Whitted's adaptive supersampling with POV-Ray's measure of contrast; the threshold follows.
# POV-Ray compares colours after its Antialias_Gamma of 2.5 (colour^(1/2.5)), so dark edges are
# refined as a display shows them.
CONTRAST = ["--pixel-sampling", "adaptive-contrast", "--contrast-metric", "sum", "--contrast-gamma", "2.5",
            "--contrast-threshold"]


def regular_light(level):
    """POV-Ray's area light: a regular grid (no jitter), adaptive from (2^level + 1)^2 rays."""
    return ["--light-sampling", "regular", "--adaptive-penumbra", "--adaptive-penumbra-level", str(level)]


EXACT = "--exact-lit-subgrids"


# A second durer reference made as POV-Ray's is: the same adaptive lattice and regular light grid
# at stricter settings (sum 0.01, depth 4, a 32 x 32 grid at adaptive level 3: lights take at most 1,024). Cheap settings then share its
# lattice points at edges, as POV-Ray's share its reference's, so this measure treats both alike.
DURER_LATTICE_REFERENCE = ("lattice reference", [*CONTRAST, "0.01", "--contrast-max-depth", "4", *regular_light(3)], 1024)
DURER_LADDER = [
    ("1 spp, 9 light", ["--spp", "1"], 9),
    ("4 spp, 16 light, penumbra", ["--spp", "4", "--adaptive-penumbra"], 16),
    ("sum 0.3, 81 light, penumbra", [*CONTRAST, "0.3", "--adaptive-penumbra"], 81),
    ("sum 0.1, 81 light, penumbra", [*CONTRAST, "0.1", "--adaptive-penumbra"], 81),
    # Matched to POV-Ray's rows: its antialiasing threshold is the sum |dr| + |dg| + |db|
    # (--contrast-metric sum), +Rn is the depth, and its area light is a regular grid (no
    # jitter) with the same adaptive level.
    ("1 spp, 5x5 regular light, level 1", ["--spp", "1", *regular_light(1)], 25),
    ("sum 0.3, 5x5 regular light, level 1", [*CONTRAST, "0.3", *regular_light(1)], 25),
    ("sum 0.3, 9x9 regular light, level 1", [*CONTRAST, "0.3", *regular_light(1)], 81),
    ("sum 0.1 depth 4, 17x17 regular light, level 2", [*CONTRAST, "0.1", "--contrast-max-depth", "4", *regular_light(2)], 289),
    # The same, with the sub-grids taken as wholly lit integrated by Lambert's formula.
    ("sum 0.3, 5x5 regular light, level 1, exact lit", [*CONTRAST, "0.3", *regular_light(1), EXACT], 25),
    ("sum 0.3, 9x9 regular light, level 1, exact lit", [*CONTRAST, "0.3", *regular_light(1), EXACT], 81),
    ("sum 0.1 depth 4, 17x17 regular light, level 2, exact lit",
     [*CONTRAST, "0.1", "--contrast-max-depth", "4", *regular_light(2), EXACT], 289),
]


# The render's own CPU time, as each renderer reports it.
POV_TRACE_CPU = re.compile(r"Trace Time:.*?with ([0-9.]+) CPU-seconds total", re.S)
DURER_RENDER_CPU = re.compile(r"\(CPU ([0-9.]+) s\)")


def timed(cmd):
    """Wall-clock and CPU seconds of the whole process, and the render's own CPU seconds."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise SystemExit(f"failed: {' '.join(cmd)}\n{p.stderr[-2000:]}")
    text = p.stdout + p.stderr
    found = POV_TRACE_CPU.search(text) or DURER_RENDER_CPU.search(text)
    if not found:
        raise SystemExit(f"no render CPU time in the output of: {' '.join(cmd)}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), float(found.group(1))


def pov_cmd(setting, size, out):
    _, a, r, n, adaptive = setting
    aa = [f"+A{a}", f"+R{r}", "+AM2"] if a is not None else ["-A"]
    # -GD -GR -GW: only the statistics stream (and fatal errors), for the trace time.
    return ["povray", f"+I{POV}", f"+O{out}", f"+W{size}", f"+H{size}", "+WT2", "-D", "-GD", "-GR", "-GW",
            "+FN", f"Declare=LightN={n}", f"Declare=LightAdaptive={adaptive}", *aa]


def durer_scene(n, work):
    import json
    with open(DURER) as f:
        s = json.load(f)
    s["lights"][0]["samples"] = n
    path = os.path.join(work, f"cornell_n{n}.json")
    with open(path, "w") as f:
        json.dump(s, f)
    return path


def durer_cmd(durer, setting, size, out, work):
    _, flags, n = setting
    return [durer, "render", durer_scene(n, work), *flags, "--threads", "2",
            "--width", str(size), "--height", str(size), "-o", out]


def diff(durer, ref, test):
    p = subprocess.run([durer, "diff", ref, test], capture_output=True, text=True)
    t = p.stdout + p.stderr
    return (float(re.search(r"RMSE\s+(\S+)", t).group(1)), float(re.search(r"relative MSE\s+(\S+)", t).group(1)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--durer", default="build-chart/bin/durer")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--csv", default="povray_vs_durer.csv")
    ap.add_argument("--chart", default="assets/readme/povray_vs_durer.png")
    ap.add_argument("--plot-only", action="store_true")
    ap.add_argument("--reference-spp", type=int, default=256,
                    help="samples per pixel of durer's converged reference (default 256; 1024 takes about 4x "
                         "as long and has half its noise)")
    ap.add_argument("--lattice-reference", action="store_true",
                    help="also measure durer against a reference made as POV-Ray's (adds minutes)")
    args = ap.parse_args()
    if not args.plot_only:
        work = tempfile.mkdtemp(prefix="durer-pov-")
        renderers = [
            ("POV-Ray 3.7", [("", POV_REFERENCE)], POV_LADDER, lambda s, o: pov_cmd(s, args.size, o)),
            ("durer", [(f" (vs {args.reference_spp}-spp reference)", durer_reference(args.reference_spp))] +
             ([(" (vs lattice reference, as POV-Ray's)", DURER_LATTICE_REFERENCE)] if args.lattice_reference else []),
             DURER_LADDER, lambda s, o: durer_cmd(args.durer, s, args.size, o, work))]
        points, refs = [], {}
        for renderer, ref_settings, ladder, make in renderers:
            refs[renderer] = []
            for suffix, ref_setting in ref_settings:
                ref = os.path.join(work, f"{renderer.split()[0]}_ref{len(refs[renderer])}.png")
                rw, rc, _ = timed(make(ref_setting, ref))
                print(f"{renderer}{suffix} reference: wall {rw:.2f} s, cpu {rc:.2f} s", flush=True)
                refs[renderer].append((suffix, ref))
            for setting in ladder:
                points.append({"renderer": renderer, "setting": setting, "make": make, "runs": [],
                               "out": os.path.join(work, f"point{len(points)}.png")})
        # Every row once per round, round after round, so that the machine's load drifts over
        # both renderers alike: run one renderer's ladder after the other's, POV-Ray's and
        # durer's times were taken minutes apart.
        for round_index in range(args.runs):
            print(f"round {round_index + 1} of {args.runs}", flush=True)
            for p in points:
                p["runs"].append(timed(p["make"](p["setting"], p["out"])))
        rows = []
        for p in points:
            runs = p["runs"]
            for suffix, ref in refs[p["renderer"]]:
                rmse, rel = diff(args.durer, ref, p["out"])
                row = {"renderer": p["renderer"] + suffix, "setting": p["setting"][0], "size": args.size,
                       "wall_s_median": round(statistics.median(r[0] for r in runs), 3),
                       "cpu_s_median": round(statistics.median(r[1] for r in runs), 3),
                       "render_cpu_s_median": round(statistics.median(r[2] for r in runs), 3),
                       "rmse_display": rmse, "relative_mse_display": rel}
                print(",".join(str(v) for v in row.values()), flush=True)
                rows.append(row)
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
    with open(args.csv) as f:
        rows = list(csv.DictReader(f))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    panels = [("cpu_s_median", "whole process, CPU seconds on 2 threads (median)")]
    if "render_cpu_s_median" in rows[0]:
        panels.append(("render_cpu_s_median", "render only, CPU seconds as each renderer reports it (median)"))
    fig, axes = plt.subplots(1, len(panels), figsize=(8 * len(panels), 6.5), squeeze=False)
    for ax, (key, label) in zip(axes[0], panels):
        for renderer in dict.fromkeys(r["renderer"] for r in rows):
            pts = sorted((r for r in rows if r["renderer"] == renderer), key=lambda r: float(r[key]))
            ax.plot([float(r[key]) for r in pts], [float(r["rmse_display"]) for r in pts], "o-", label=renderer)
            for r in pts:
                ax.annotate(r["setting"], (float(r[key]), float(r["rmse_display"])), fontsize=6)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlabel(label)
        ax.set_ylabel("RMSE vs own converged render (display space)")
        ax.set_title(f"Cornell box, glass sphere, 0.5x0.4 area light, {rows[0]['size']}²")
        ax.legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(args.chart) or ".", exist_ok=True)
    fig.savefig(args.chart, dpi=90)
    print("wrote", args.chart)


if __name__ == "__main__":
    main()

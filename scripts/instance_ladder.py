#!/usr/bin/python3
"""The instanced ladder: the Stanford dragon placed 1, 10, 100 and 1,000 times (one BVH, one
Embree instance per placement), rendered at 1024², 1 spp, 2 threads, beside three copies of
the mesh as separate meshes (durer-mesh-bench instances FILE 3 --copies). Each rung runs in its own process (peak RSS is the process's),
once per round, rungs alternating; the table gives medians. Writes JSON and a chart.

    /usr/bin/python3 scripts/instance_ladder.py ~/.cache/durer/dragon/dragon_vrip.ply OUT_DIR [--rounds 3]

scripts/fetch-dragon downloads the dragon. Needs Debian's matplotlib for the chart.
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
BENCH = ROOT / "build" / "bin" / "durer-mesh-bench"
COUNTS = [1, 10, 100, 1000]
KEYS = ["bvh_build_s", "bvh_build_cpu_s", "bvh_bytes_per_triangle", "peak_rss_mb", "render_s", "mrays_per_s"]


def run(args):
    out = subprocess.run([str(BENCH)] + args, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mesh")
    parser.add_argument("out")
    parser.add_argument("--rounds", type=int, default=3)
    a = parser.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = {c: [] for c in COUNTS}
    copies = []
    for r in range(a.rounds):
        copies.append(run(["instances", a.mesh, "3", "--copies"]))
        for c in COUNTS:
            runs[c].append(run(["instances", a.mesh, str(c)]))
            print(f"round {r + 1}: {c} placements: {runs[c][-1]['peak_rss_mb']:.0f} MB, "
                  f"{runs[c][-1]['mrays_per_s']:.2f} Mrays/s", file=sys.stderr)
    rows = []
    for c in COUNTS:
        row = {"placements": c, "triangles_placed": runs[c][0]["triangles_placed"], "rounds": a.rounds}
        for k in KEYS:
            row[k] = statistics.median(x[k] for x in runs[c])
        rows.append(row)
    triangles = runs[1][0]["triangles"]
    three = {k: statistics.median(x[k] for x in copies) for k in KEYS}
    report = {"mesh": a.mesh, "triangles": triangles, "ladder": rows, "three_copies": three}
    (out / "instances.json").write_text(json.dumps(report, indent=2) + "\n")
    print("| placements | triangles placed | BVH build s (CPU s) | BVH bytes per mesh triangle | peak RSS MB | render s | Mrays/s |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for row in rows:
        print(f"| {row['placements']:,} | {row['triangles_placed'] / 1e6:,.1f} M | {row['bvh_build_s']:.2f} ({row['bvh_build_cpu_s']:.2f}) | "
              f"{row['bvh_bytes_per_triangle']:.1f} | {row['peak_rss_mb']:.0f} | {row['render_s']:.2f} | {row['mrays_per_s']:.2f} |")
    print(f"| 3 copies (separate meshes) | {3 * triangles / 1e6:,.1f} M | {three['bvh_build_s']:.2f} ({three['bvh_build_cpu_s']:.2f}) | "
          f"{three['bvh_bytes_per_triangle']:.1f} | {three['peak_rss_mb']:.0f} | {three['render_s']:.2f} | {three['mrays_per_s']:.2f} |")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("no matplotlib: chart skipped", file=sys.stderr)
        return
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    placed = [row["triangles_placed"] for row in rows]
    axes[0].plot(placed, [row["peak_rss_mb"] for row in rows], "o-", label="instanced")
    axes[0].plot([3 * triangles], [three["peak_rss_mb"]], "s", color="tab:red", label="3 copies as separate meshes")
    axes[0].set_xscale("log")
    axes[0].set_ylim(bottom=0)
    axes[0].set_xlabel("triangles placed")
    axes[0].set_ylabel("peak RSS (MB)")
    axes[0].legend(fontsize=8)
    axes[1].plot(placed, [row["mrays_per_s"] for row in rows], "o-")
    axes[1].set_xscale("log")
    axes[1].set_xlabel("triangles placed")
    axes[1].set_ylabel("Mrays/s (1024², 1 spp, 2 threads)")
    fig.suptitle("The dragon placed 1 to 1,000 times (medians of %d rounds)" % a.rounds, fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "instances.png", dpi=110)


if __name__ == "__main__":
    main()

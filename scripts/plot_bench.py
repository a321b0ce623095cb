#!/usr/bin/python3
"""Draws durer-bench's chart: time per ray against primitive count, log-log, one panel per
ladder series and one line per backend; naive's extrapolated points dashed and hollow. The
targets' rungs measured again on a band of a large image (bench.json's "bands") are drawn as
stars, with their ratio written beside them.

    /usr/bin/python3 scripts/plot_bench.py bench-results/bench.json bench-results/chart.png

Needs Debian's matplotlib (apt-get install python3-matplotlib).
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SERIES_TITLES = {
    "sphere-mesh": "UV sphere mesh (triangles)",
    "height-field": "height-field mesh (triangles)",
    "sphereflake": "sphereflake (spheres)",
    "sphereflake-mesh": "tessellated sphereflake (triangles)",
}
BACKEND_STYLE = {"embree": ("tab:blue", "o", "Embree (BVH)"), "naive": ("tab:red", "s", "naive (brute force)")}


def plot(report, png_path):
    rungs = report.get("rungs", [])
    series = [s for s in SERIES_TITLES if any(r["series"] == s for r in rungs)]
    columns = 2 if len(series) > 1 else 1
    rows = (len(series) + columns - 1) // columns
    fig, axes = plt.subplots(rows, columns, figsize=(5.2 * columns, 4.0 * rows + 0.6), sharey=True, squeeze=False)
    flat = [ax for row in axes for ax in row]
    for ax in flat[len(series):]:
        ax.set_visible(False)
    for ax, name in zip(flat, series):
        points = sorted((r for r in rungs if r["series"] == name), key=lambda r: r["primitives"])
        for backend, (colour, marker, label) in BACKEND_STYLE.items():
            xs = [r["primitives"] for r in points]
            ys = [r[backend]["ns_per_ray"] for r in points]
            extrapolated = [r[backend]["extrapolated"] for r in points]
            measured = [(x, y) for x, y, e in zip(xs, ys, extrapolated) if not e]
            guessed = [(x, y) for x, y, e in zip(xs, ys, extrapolated) if e]
            if measured:
                ax.plot(*zip(*measured), color=colour, marker=marker, linestyle="-", label=label)
            if guessed:
                # The dashed part starts at the last measured point, so the line is unbroken.
                tail = ([measured[-1]] if measured else []) + guessed
                ax.plot(*zip(*tail), color=colour, linestyle="--", linewidth=1.2)
                ax.plot(*zip(*guessed), color=colour, marker=marker, linestyle="none", markerfacecolor="white",
                        label=label + ", extrapolated")
        bands = [b for b in report.get("bands", []) if b["series"] == name]
        for i, b in enumerate(bands):
            for backend, key in (("embree", "embree_ns_per_ray"), ("naive", "naive_ns_per_ray")):
                colour = BACKEND_STYLE[backend][0]
                label = None
                if i == 0:
                    label = "{}, band of {} rows of {}²".format(BACKEND_STYLE[backend][2].split(" (")[0],
                                                                 b["band"]["height"], b["image"])
                ax.plot([b["triangles"]], [b[key]], color=colour, marker="*", markersize=11, linestyle="none",
                        markeredgecolor="black", markeredgewidth=0.5, label=label)
            ax.annotate("{:,.0f}× (CPU {:,.0f}×)".format(b["ratio"], b["ratio_cpu"]),
                        (b["triangles"], (b["embree_ns_per_ray"] * b["naive_ns_per_ray"]) ** 0.5),
                        textcoords="offset points", xytext=(6, 0), fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(SERIES_TITLES[name], fontsize=10)
        ax.set_xlabel("primitives")
        ax.grid(True, which="major", alpha=0.35)
        ax.grid(True, which="minor", alpha=0.12)
    for row in axes:
        row[0].set_ylabel("time per ray in the renderer (ns)")
    flat[0].legend(fontsize=8, loc="upper left")
    m = report.get("machine", {})
    s = report.get("settings", {})
    fig.suptitle(
        "durer: Embree {} vs naive, Whitted {}², {} threads\n{} ({}), load average {}".format(
            m.get("embree", "?"), s.get("ladder_image", "?"), m.get("threads", "?"), m.get("cpu", "?"),
            m.get("isa", ""), report.get("load_average_at_start", "?")),
        fontsize=10)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        plot(json.load(f), sys.argv[2])


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Figure of a `granseg sweep` directory, from its summary.csv.

    sweep_plot.py DIR [--out PNG]        (default DIR/figures/sweep.png)

summary.csv holds the axis values first, then METRIC_mean and METRIC_se for each
metric (direction, extent, rate, purity, purity_small), then `runs`.

  two axes   a map over the grid: colour = extent x direction (mean direction, so
             points whose runs disagree fade to white; red: large grains to the right
             or outside, blue: to the left or the axis), each cell annotated with the
             purity of the large outlet
  one axis   each metric against the axis value, with standard-error bars
  more axes  maps of the first two, one panel per combination of the others
  no axes    the single point's metrics as bars
"""
import argparse
import csv
import itertools
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

METRICS = ["direction", "extent", "rate", "purity", "purity_small"]
LABELS = {
    "direction": "direction (+1 right/outside)",
    "extent": "extent (fraction of possible shift)",
    "rate": "cycles to half shift",
    "purity": "large-outlet purity",
    "purity_small": "small-outlet purity",
}


def number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def read_summary(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        sys.exit(f"sweep_plot: {path} is empty")
    header, body = rows[0], rows[1:]
    first_metric = next((i for i, c in enumerate(header) if c.endswith("_mean")), len(header))
    axes = header[:first_metric]
    points = []
    for r in body:
        p = {"axes": r[:first_metric]}
        for i in range(first_metric, len(header)):
            p[header[i]] = number(r[i])
        points.append(p)
    metrics = [m for m in METRICS if m + "_mean" in header]
    return axes, metrics, points


def sort_key(text):
    v = number(text)
    return (0, v, text) if not math.isnan(v) else (1, 0.0, text)


def axis_values(points, a):
    return sorted({p["axes"][a] for p in points}, key=sort_key)


def signed_extent(p):
    d, e = p.get("direction_mean", math.nan), p.get("extent_mean", math.nan)
    return d * e


def draw_map(ax, points, axes, xa, ya, lim, title=None):
    xs, ys = axis_values(points, xa), axis_values(points, ya)
    grid = [[math.nan] * len(xs) for _ in ys]
    for p in points:
        grid[ys.index(p["axes"][ya])][xs.index(p["axes"][xa])] = signed_extent(p)
    for p in points:
        i, j = ys.index(p["axes"][ya]), xs.index(p["axes"][xa])
        pur = p.get("purity_mean", math.nan)
        if not math.isnan(pur):
            # White on the saturated ends of the colour map, black elsewhere.
            dark = not math.isnan(grid[i][j]) and abs(grid[i][j]) > 0.6 * lim
            ax.text(j, i, f"{pur:.2f}", ha="center", va="center", fontsize=8,
                    color="white" if dark else "black")
    im = ax.imshow(grid, origin="lower", cmap="RdBu_r", vmin=-lim, vmax=lim, aspect="auto")
    ax.set_xticks(range(len(xs)), xs)
    ax.set_yticks(range(len(ys)), ys)
    ax.set_xlabel(axes[xa])
    ax.set_ylabel(axes[ya])
    if title:
        ax.set_title(title, fontsize=9)
    return im


def plot_maps(axes, points, out):
    others = list(range(2, len(axes)))
    combos = sorted({tuple(p["axes"][a] for a in others) for p in points},
                    key=lambda c: [sort_key(v) for v in c]) if others else [()]
    n = len(combos)
    # One colour scale for every panel: the largest |extent x direction| anywhere.
    finite = [abs(signed_extent(p)) for p in points if not math.isnan(signed_extent(p))]
    lim = max(finite) if finite and max(finite) > 0 else 1.0
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    fig, axs = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.2 * rows), squeeze=False,
                            layout="constrained")
    im = None
    for k, combo in enumerate(combos):
        sel = [p for p in points if tuple(p["axes"][a] for a in others) == combo]
        title = ", ".join(f"{axes[a]}={v}" for a, v in zip(others, combo)) or None
        im = draw_map(axs[k // cols][k % cols], sel, axes, 1, 0, lim, title)
    for k in range(n, rows * cols):
        axs[k // cols][k % cols].axis("off")
    cb = fig.colorbar(im, ax=axs.ravel().tolist())
    cb.set_label("extent x direction (numbers: large-outlet purity)")
    fig.savefig(out, dpi=120)


def plot_curves(axes, metrics, points, out):
    xs = axis_values(points, 0)
    numeric = all(not math.isnan(number(x)) for x in xs)
    pos = [number(x) if numeric else i for i, x in enumerate(xs)]
    fig, axs = plt.subplots(1, len(metrics), figsize=(3.6 * len(metrics), 3.4), squeeze=False)
    for ax, m in zip(axs[0], metrics):
        by = {p["axes"][0]: p for p in points}
        y = [by[x].get(m + "_mean", math.nan) for x in xs]
        e = [by[x].get(m + "_se", math.nan) for x in xs]
        e = [0.0 if math.isnan(v) else v for v in e]
        ax.errorbar(pos, y, yerr=e, marker="o", capsize=3)
        ax.set_xlabel(axes[0])
        ax.set_ylabel(LABELS.get(m, m))
        if not numeric:
            ax.set_xticks(pos, xs)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


def plot_bars(metrics, points, out):
    # One panel per metric: their scales differ (rate is in cycles).
    p = points[0]
    fig, axs = plt.subplots(1, len(metrics), figsize=(2.2 * len(metrics), 3.2), squeeze=False)
    for ax, m in zip(axs[0], metrics):
        y, e = p.get(m + "_mean", math.nan), p.get(m + "_se", math.nan)
        ax.bar([0], [0.0 if math.isnan(y) else y], yerr=[0.0 if math.isnan(e) else e], capsize=3)
        ax.set_xticks([])
        ax.set_title(LABELS.get(m, m), fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--out")
    args = ap.parse_args()
    summary = os.path.join(args.dir, "summary.csv")
    if not os.path.exists(summary):
        sys.exit(f"sweep_plot: {summary} not found (run `granseg sweep` first)")
    axes, metrics, points = read_summary(summary)
    if not points:
        sys.exit(f"sweep_plot: {summary} has no points")
    out = args.out or os.path.join(args.dir, "figures", "sweep.png")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    if len(axes) >= 2:
        plot_maps(axes, points, out)
    elif len(axes) == 1:
        plot_curves(axes, metrics, points, out)
    else:
        plot_bars(metrics, points, out)
    print(out)


if __name__ == "__main__":
    main()

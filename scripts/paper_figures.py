#!/usr/bin/python3
"""Figures of `granseg paper` that overlay several run (or ensemble-mean) directories.

Usage: paper_figures.py KIND --out FILE.png [--title T] DIR [DIR...]

KIND:
  com           centre of mass of the large grains against time, one curve per DIR
                (fig3, laws): colour by what differs between the DIRs' configs (large
                diameter or contact law), line style by tooth count (solid the fewest),
                a band of one standard error where the DIR is an ensemble mean
  trajectories  one panel per DIR (fig4): the last five points of each tracked grain,
                large grains black
  flow          mean horizontal velocity against height (flow profile), averaged over
                the flow blocks after the first, with a band of one standard error
  cylinder      radial centre of mass of large and small grains against time (fig5)
  separator     the operating sweep of the separator: maps over feed rate x large-outlet
                height of each product's purity (annotated with the throughput), the
                outflow of the chosen operating point against time; writes FILE.md
                beside FILE.png with the table and the chosen point (its run directory
                on the line "best: DIR")

Curve labels come from each DIR's config.toml. Reading and trajectory drawing are
shared with granseg_plot.py (same folder).
"""

import argparse
import os
import sys
import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import granseg_plot as gp  # noqa: E402

plt = gp.plt
np = gp.np


def config(path):
    try:
        with open(os.path.join(path, "config.toml"), "rb") as f:
            return tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError):
        return {}


def facts(path):
    """The config values the paper's figures are labelled by."""
    c = config(path)
    return {
        "diameter": c.get("grains", {}).get("large", {}).get("diameter"),
        "fraction": c.get("grains", {}).get("large", {}).get("fraction"),
        "teeth": c.get("base", {}).get("teeth"),
        "law": c.get("contact", {}).get("law"),
        "width": c.get("system", {}).get("width"),
        "tooth_height": c.get("base", {}).get("tooth_height"),
    }


def varying(all_facts, key):
    return len({f[key] for f in all_facts}) > 1


def label_of(f, keys):
    parts = []
    for k in keys:
        if k == "diameter":
            parts.append(f"large {f['diameter']:g}")
        elif k == "teeth":
            parts.append(f"{f['teeth']} teeth")
        elif k == "law":
            parts.append(str(f["law"]))
    return ", ".join(parts)


def save(fig, path, title):
    gp.save(fig, path, title)


def com(dirs, out, title):
    runs = [gp.Run(d) for d in dirs]
    fs = [facts(d) for d in dirs]
    keys = [k for k in ("law", "diameter", "teeth") if varying(fs, k)] or ["diameter"]
    colour_key = "law" if "law" in keys else "diameter"
    values = sorted({f[colour_key] for f in fs}, key=str)
    cols = dict(zip(values, gp.colours(len(values))))
    teeth = sorted({f["teeth"] for f in fs if f["teeth"] is not None})
    styles = dict(zip(teeth, ["-", "--", ":", "-."]))
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    drawn = False
    for run, f in zip(runs, fs):
        t = run.table("series.csv")
        if t is None:
            continue
        cyc, y = gp.num(t, "cycle"), gp.num(t, "com_large_x")
        if not gp.usable(y):
            continue
        col, ls = cols[f[colour_key]], styles.get(f["teeth"], "-")
        ax.plot(cyc, y, ls, color=col, lw=1.4, label=label_of(f, keys))
        se = gp.num(t, "com_large_x_se")
        if gp.usable(se):
            ax.fill_between(cyc, y - se, y + se, color=col, alpha=0.1, lw=0)
        drawn = True
    if not drawn:
        gp.no_data(ax, "centre-of-mass series")
    widths = {f["width"] for f in fs}
    if len(widths) == 1 and None not in widths:
        # The uniform value, width / 2, stays in view; the limits follow the data so
        # that curves a few diameters apart remain distinguishable.
        w = widths.pop()
        ax.axhline(w / 2, color="0.7", lw=0.8, ls=":", zorder=0, label="uniform (width / 2)")
        lo, hi = ax.get_ylim()
        pad = 0.05 * w
        ax.set_ylim(max(0.0, min(lo, w / 2 - pad)), min(w, max(hi, w / 2 + pad)))
    ax.set_xlabel("cycle")
    ax.set_ylabel(f"large-grain centre of mass x ({gp.LENGTH})")
    ax.legend(frameon=False, ncol=2 if len(runs) > 4 else 1)
    save(fig, out, title)


def trajectories(dirs, out, title):
    runs = [gp.Run(d) for d in dirs]
    for run, d in zip(runs, dirs):
        f = facts(d)
        run.label = f"large {f['diameter']:g}, {f['teeth']} teeth" if f["teeth"] else run.label
    aspect = max((gp.trajectory_aspect(r) for r in runs if gp.trajectory_segments(r)), default=0.15)
    row = min(6.0, max(1.4, 7.5 * aspect + 1.1))
    fig, axes = plt.subplots(len(runs), 1, figsize=(8.5, row * len(runs) + 0.4), squeeze=False)
    for ax, run in zip(axes[:, 0], runs):
        gp.draw_trajectories(ax, run, title=run.label)
    save(fig, out, title)


def flow(dirs, out, title):
    fig, ax = plt.subplots(figsize=(5, 5.5))
    drawn = False
    for run, col in zip([gp.Run(d) for d in dirs], gp.colours(len(dirs))):
        t = run.table("flow.csv")
        if t is None:
            continue
        cyc, z, vx = gp.num(t, "cycle"), gp.num(t, "z"), gp.num(t, "vx")
        # The first block includes the start from rest; the rest is the steady flow.
        cycles = np.unique(cyc[np.isfinite(cyc)])
        kept = cycles[1:] if cycles.size > 1 else cycles
        keep = np.isin(cyc, kept)
        zs, mean, err = [], [], []
        for h in np.unique(z[keep]):
            v = vx[keep & (z == h)]
            if v.size < kept.size:
                continue  # a height reached only now and then (grains thrown up): noise
            zs.append(h)
            mean.append(np.mean(v))
            err.append(np.std(v, ddof=1) / np.sqrt(v.size) if v.size > 1 else 0.0)
        zs = np.array(zs)
        mean, err = np.array(mean), np.array(err)
        c = "black" if len(dirs) == 1 else col
        ax.plot(mean, zs, "-o", color=c, ms=2.5, lw=1.4,
                label=f"mean of {kept.size} blocks of {cycles[1] - cycles[0] if cycles.size > 1 else cycles[0]:g} cycles")
        ax.fill_betweenx(zs, mean - err, mean + err, color=c, alpha=0.2, lw=0)
        drawn = True
    if not drawn:
        gp.no_data(ax, "flow profile")
    tips = facts(dirs[0])["tooth_height"]
    if tips:
        # Below the tips of the teeth (base at rest) the grains sit in the grooves.
        ax.axhline(tips, color="0.6", lw=0.8, ls=":", label="tooth tips")
    ax.axvline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel(r"mean horizontal velocity $v_x$ (reduced units)")
    ax.set_ylabel(f"height z ({gp.LENGTH})")
    ax.legend(frameon=False)
    save(fig, out, title)


def cylinder(dirs, out, title):
    fig, ax = plt.subplots(figsize=(7, 4.4))
    drawn = False
    for d in dirs:
        t = gp.Run(d).table("series.csv")
        if t is None:
            continue
        cyc = gp.num(t, "cycle")
        for species, style, col in (("large", "-", "black"), ("small", "--", "0.45")):
            y = gp.num(t, f"com_{species}_r")
            if gp.usable(y):
                ax.plot(cyc, y, style, color=col, lw=1.4, label=species)
                drawn = True
        w = facts(d)["width"]
        if w:
            ax.axhline(w / 3, color="0.7", lw=0.8, ls=":", zorder=0, label="uniform (2R/3)")
    if not drawn:
        gp.no_data(ax, "radial centre-of-mass series")
    ax.set_xlabel("cycle")
    ax.set_ylabel(f"radial centre of mass r ({gp.LENGTH})")
    ax.legend(frameon=False)
    save(fig, out, title)


def run_json(path):
    import json
    try:
        with open(os.path.join(path, "run.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def separator_point(d):
    """Feed rate, large-outlet window and steady-state numbers of one separator run."""
    c, j = config(d), run_json(d)
    outlets = c.get("outlets", [])
    large_outlet = next((k for k, o in enumerate(outlets) if o.get("wall") == "left"), 0)
    small_outlet = next((k for k, o in enumerate(outlets) if o.get("wall") == "right"), 1)
    z = outlets[large_outlet].get("z", [float("nan")] * 2) if outlets else [float("nan")] * 2

    def g(key):
        v = j.get(key)
        return float(v) if isinstance(v, (int, float)) else float("nan")

    rate = float(c.get("feed", {}).get("rate", float("nan")))
    t_l, t_s = g(f"outlet{large_outlet}_throughput"), g(f"outlet{small_outlet}_throughput")
    return {
        "dir": d, "rate": rate, "z0": float(z[0]), "z1": float(z[1]),
        "large_throughput": t_l, "small_throughput": t_s,
        "purity_large": g(f"outlet{large_outlet}_large_share"),
        "purity_small": 1.0 - g(f"outlet{small_outlet}_large_share"),
        "recovery_large": g(f"outlet{large_outlet}_recovery_large"),
        "recovery_small": g(f"outlet{small_outlet}_recovery_small"),
        "holdup": g("holdup_small") + g("holdup_large"),
        "out_share": (t_l + t_s) / rate if rate > 0 else float("nan"),
        "finished": j.get("status") == "finished",
    }


def best_point(points):
    """Best mean purity among the points in steady state (outflow >= 80% of the feed);
    ties (within 0.01) go to the higher feed rate."""
    steady = [p for p in points if p["finished"] and np.isfinite(p["purity_large"]) and
              np.isfinite(p["purity_small"]) and p["out_share"] >= 0.8]
    if not steady:
        return None
    top = max(0.5 * (p["purity_large"] + p["purity_small"]) for p in steady)
    near = [p for p in steady if 0.5 * (p["purity_large"] + p["purity_small"]) >= top - 0.01]
    return max(near, key=lambda p: p["rate"])


def separator(dirs, out, title):
    points = [separator_point(d) for d in dirs]
    rates = sorted({p["rate"] for p in points if np.isfinite(p["rate"])})
    heights = sorted({p["z0"] for p in points if np.isfinite(p["z0"])})
    best = best_point(points)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), gridspec_kw={"width_ratios": [1, 1, 1.15]})
    for ax, key, name in ((axes[0], "purity_large", "large-outlet purity (share large)"),
                          (axes[1], "purity_small", "small-outlet purity (share small)")):
        grid = np.full((len(heights), len(rates)), np.nan)
        for p in points:
            if p["rate"] in rates and p["z0"] in heights:
                grid[heights.index(p["z0"]), rates.index(p["rate"])] = p[key]
        if not rates or not heights:
            gp.no_data(ax, name)
            continue
        im = ax.imshow(grid, origin="lower", cmap="viridis", vmin=0.0, vmax=1.0, aspect="auto")
        for p in points:
            if p["rate"] in rates and p["z0"] in heights:
                i, k = heights.index(p["z0"]), rates.index(p["rate"])
                thr = p["large_throughput"] if key == "purity_large" else p["small_throughput"]
                ax.text(k, i, f"{p[key]:.2f}\n{thr:.2f}/cyc", ha="center", va="center", fontsize=8,
                        color="white" if not np.isfinite(p[key]) or p[key] < 0.6 else "black")
                if best is not None and p["dir"] == best["dir"]:
                    ax.add_patch(plt.Rectangle((k - 0.5, i - 0.5), 1, 1, fill=False, ec="red", lw=2))
        ax.set_xticks(range(len(rates)), [f"{r:g}" for r in rates])
        ax.set_yticks(range(len(heights)), [f"{h:g}" for h in heights])
        ax.set_xlabel("feed rate (grains per cycle)")
        ax.set_ylabel(f"large outlet, lower edge z ({gp.LENGTH})")
        ax.set_title(name, fontsize=10)
        fig.colorbar(im, ax=ax, fraction=0.046)
    ax = axes[2]
    if best is not None:
        t = gp.Run(best["dir"]).table("outlets.csv")
        if t is not None:
            cyc, k, sm, la = gp.num(t, "cycle"), gp.num(t, "outlet"), gp.num(t, "small"), gp.num(t, "large")
            for outlet, col in ((0, "black"), (1, "0.5")):
                sel = k == outlet
                if not np.any(sel):
                    continue
                c = cyc[sel]
                ax.plot(c, np.cumsum(la[sel]), "-", color=col, lw=1.3, label=f"outlet {outlet}: large")
                ax.plot(c, np.cumsum(sm[sel]), "--", color=col, lw=1.3, label=f"outlet {outlet}: small")
            ax.set_xlabel("cycle")
            ax.set_ylabel("grains out (cumulative)")
            ax.set_title(f"chosen point: rate {best['rate']:g}, large outlet z [{best['z0']:g}, {best['z1']:g}]",
                         fontsize=10)
            ax.legend(frameon=False, fontsize=8)
    else:
        gp.no_data(ax, "a steady operating point")
    save(fig, out, title)

    md = ["| feed rate | large outlet z | large out /cycle | purity large | small out /cycle | purity small | "
          "recovery large | recovery small | hold-up | outflow / feed |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    for p in sorted(points, key=lambda p: (p["rate"], p["z0"])):
        md.append(f"| {p['rate']:g} | [{p['z0']:g}, {p['z1']:g}] | {p['large_throughput']:.3f} | "
                  f"{p['purity_large']:.3f} | {p['small_throughput']:.3f} | {p['purity_small']:.3f} | "
                  f"{p['recovery_large']:.3f} | {p['recovery_small']:.3f} | {p['holdup']:.0f} | "
                  f"{p['out_share']:.2f} |")
    md.append("")
    md.append("best: " + (best["dir"] if best else "none"))
    with open(os.path.splitext(out)[0] + ".md", "w") as f:
        f.write("\n".join(md) + "\n")


KINDS = {"com": com, "trajectories": trajectories, "flow": flow, "cylinder": cylinder, "separator": separator}


def main(argv):
    p = argparse.ArgumentParser(description="Overlay figures of granseg paper experiments.")
    p.add_argument("kind", choices=sorted(KINDS))
    p.add_argument("--out", required=True)
    p.add_argument("--title")
    p.add_argument("dirs", nargs="+", metavar="DIR")
    a = p.parse_args(argv)
    try:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        KINDS[a.kind](a.dirs, a.out, a.title)
    except gp.InputError as e:
        print(f"paper_figures: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"paper_figures: {e.filename or a.out}: {e.strerror or e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

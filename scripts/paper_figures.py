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


KINDS = {"com": com, "trajectories": trajectories, "flow": flow, "cylinder": cylinder}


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

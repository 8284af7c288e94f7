#!/usr/bin/python3
"""Figures of one or more granseg run directories.

Usage: granseg_plot.py [--out FILE.png] [--title T] DIR [DIR...]

Reads series.csv, profiles.csv, flow.csv and trajectories.csv (whichever exist) and
writes com.png, profiles.png, flow.png, trajectories.png and energy.png into
DIR/figures/ (the first DIR's, when several are overlaid), or next to --out. With
--out, the 2x2 panel of centre of mass, profiles, flow and trajectories goes to
FILE.png; if FILE is named after one of the figures (e.g. profiles.png) that figure
alone goes there. Lengths are in small-grain diameters, time in vibration cycles.
"""

import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

FILES = ("series.csv", "profiles.csv", "flow.csv", "trajectories.csv")
KINDS = ("com", "profiles", "flow", "trajectories", "energy")
SMOOTH_BINS = 3      # running-mean width for concentration profiles (bins)
MAX_STAGES = 6       # profile curves drawn for one run
TRAJ_POINTS = 5      # points per trajectory segment (the paper's Fig. 4 uses five)
LENGTH = "small-grain diameters"

plt.rcParams.update({
    "font.size": 10, "axes.titlesize": 11, "axes.labelsize": 10, "legend.fontsize": 8,
    "legend.title_fontsize": 8, "figure.dpi": 150, "savefig.dpi": 150,
    "axes.spines.top": False, "axes.spines.right": False,
})


class InputError(Exception):
    pass


# ---------------------------------------------------------------- reading

def read_csv(path):
    """Columns of a CSV file as {name: list of strings}; None if the file is absent."""
    if not os.path.isfile(path):
        return None
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].lstrip().startswith("#")]
    if not rows:
        return {}
    header = [h.strip() for h in rows[0]]
    cols = {h: [] for h in header}
    for r in rows[1:]:
        for i, h in enumerate(header):
            cols[h].append(r[i].strip() if i < len(r) else "")
    return cols


def num(cols, name):
    """A column as a float array (blank or unparsable cells become NaN); None if absent."""
    if cols is None or name not in cols:
        return None
    out = np.empty(len(cols[name]))
    for i, v in enumerate(cols[name]):
        try:
            out[i] = float(v)
        except ValueError:
            out[i] = math.nan
    return out


def has_rows(cols):
    return bool(cols) and len(next(iter(cols.values()))) > 0


def usable(a):
    return a is not None and a.size > 0 and np.isfinite(a).any()


class Run:
    def __init__(self, path):
        self.path = path
        self.label = os.path.basename(os.path.normpath(path)) or path
        if not os.path.isdir(path):
            raise InputError(f"{path}: not a directory")
        self.data = {name: read_csv(os.path.join(path, name)) for name in FILES}
        if all(v is None for v in self.data.values()):
            raise InputError(f"{path}: no run output found (none of {', '.join(FILES)})")
        self.width = read_width(path)

    def table(self, name):
        if name not in self.data:  # files only some runs have (outlets.csv)
            self.data[name] = read_csv(os.path.join(self.path, name))
        t = self.data[name]
        return t if has_rows(t) else None


def read_width(path):
    """The container width from config.toml, if it can be read; None otherwise."""
    try:
        import tomllib
        with open(os.path.join(path, "config.toml"), "rb") as f:
            w = tomllib.load(f).get("system", {}).get("width")
        return float(w) if w else None
    except Exception:  # an absent or foreign config only costs the axis limits
        return None


def blocks(cycle):
    """Index arrays of consecutive rows sharing a cycle value, in file order."""
    out, start = [], 0
    for i in range(1, len(cycle) + 1):
        if i == len(cycle) or cycle[i] != cycle[start]:
            out.append((cycle[start], np.arange(start, i)))
            start = i
    return out


def running_mean(y, width):
    """Centred running mean; the window shrinks at the ends instead of padding."""
    if width <= 1 or y.size < 2:
        return y
    k = np.ones(width)
    good = np.isfinite(y)
    s = np.convolve(np.where(good, y, 0.0), k, mode="same")
    n = np.convolve(good.astype(float), k, mode="same")
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, s / n, np.nan)


def colours(n):
    cmap = plt.get_cmap("viridis" if n > 3 else "tab10")
    if n > 3:
        return [cmap(0.9 * i / max(1, n - 1)) for i in range(n)]
    return [cmap(i) for i in range(n)]


def no_data(ax, what):
    ax.text(0.5, 0.5, f"no {what}", ha="center", va="center", transform=ax.transAxes,
            color="0.5")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)


# ---------------------------------------------------------------- panels

def draw_com(ax, runs):
    drawn = False
    radial = False
    for run, c in zip(runs, colours(len(runs))):
        t = run.table("series.csv")
        if t is None:
            continue
        cyc = num(t, "cycle")
        if not usable(cyc):
            continue
        use_r = usable(num(t, "com_large_r")) or usable(num(t, "com_small_r"))
        radial |= use_r
        axis = "r" if use_r else "x"
        suffix = f" ({run.label})" if len(runs) > 1 else ""
        for species, style in (("large", "-"), ("small", "--")):
            y = num(t, f"com_{species}_{axis}")
            if usable(y):
                ax.plot(cyc, y, style, color=c if len(runs) > 1 else
                        ("black" if species == "large" else "0.45"),
                        lw=1.3, label=f"{species}{suffix}")
                drawn = True
    if not drawn:
        no_data(ax, "centre-of-mass series")
        return False
    coord = "r" if radial else "x"
    if not radial and len({r.width for r in runs}) == 1 and runs[0].width:
        ax.axhline(runs[0].width / 2, color="0.7", lw=0.8, ls=":", zorder=0)
    ax.set_xlabel("cycle")
    ax.set_ylabel(f"centre of mass {coord} ({LENGTH})")
    ax.set_title("Centre of mass")
    ax.legend(frameon=False)
    return True


def profile_blocks(run):
    """(coordinate name, [(cycle, pos, large, small)]) of a run's profiles.csv."""
    t = run.table("profiles.csv")
    if t is None:
        return None, []
    coord = "r" if "r" in t and "x" not in t else "x"
    cyc, pos = num(t, "cycle"), num(t, coord)
    large, small = num(t, "large"), num(t, "small")
    if cyc is None or pos is None or large is None or small is None:
        return coord, []
    out = []
    for c, idx in blocks(cyc):
        o = np.argsort(pos[idx], kind="stable")
        i = idx[o]
        out.append((c, pos[i], large[i], small[i]))
    return coord, out


def normalised(pos, y, radial):
    """y over its container mean (area-weighted in a cylinder), so uniform is 1."""
    w = np.abs(pos) if radial else np.ones_like(pos)
    good = np.isfinite(y)
    if not good.any() or w[good].sum() <= 0:
        return None
    mean = np.sum(y[good] * w[good]) / w[good].sum()
    if not mean > 0:
        return None
    return running_mean(y / mean, SMOOTH_BINS)


def pick_stages(bl):
    if len(bl) <= MAX_STAGES:
        return bl
    idx = np.unique(np.round(np.linspace(0, len(bl) - 1, MAX_STAGES)).astype(int))
    return [bl[i] for i in idx]


def draw_profiles(ax, runs):
    curves = []  # (label, colour, pos, large, small)
    coord = "x"
    if len(runs) == 1:
        coord, bl = profile_blocks(runs[0])
        stages = pick_stages(bl)
        for (c, pos, lg, sm), col in zip(stages, colours(len(stages))):
            curves.append((f"{c:g}", col, pos, lg, sm))
        legend_title = "cycle"
    else:
        # Several runs: each one's final stage, so the runs can be compared.
        cols = colours(len(runs))
        for run, col in zip(runs, cols):
            coord, bl = profile_blocks(run)
            if bl:
                c, pos, lg, sm = bl[-1]
                curves.append((f"{run.label} (cycle {c:g})", col, pos, lg, sm))
        legend_title = "run"
    radial = coord == "r"
    drawn = False
    for label, col, pos, lg, sm in curves:
        nl, ns = normalised(pos, lg, radial), normalised(pos, sm, radial)
        if nl is not None:
            ax.plot(pos, nl, "-", color=col, lw=1.4, label=label)
            drawn = True
        if ns is not None:
            ax.plot(pos, ns, "--", color=col, lw=1.1,
                    label=None if nl is not None else label)
            drawn = True
    if not drawn:
        no_data(ax, "concentration profiles")
        return False
    ax.axhline(1.0, color="0.75", lw=0.8, ls=":", zorder=0)
    ax.set_xlabel(f"{coord} ({LENGTH})")
    ax.set_ylabel("concentration / container mean")
    ax.set_title("Concentration: large solid, small dashed")
    ax.set_ylim(bottom=0)
    if runs[0].width and not radial:
        ax.set_xlim(0, runs[0].width)
    ax.legend(frameon=False, title=f"{legend_title} ({SMOOTH_BINS}-bin running mean)",
              loc="best", ncol=2 if len(curves) > 4 else 1)
    return True


def flow_profile(run):
    """(z, vx last block, cycle of last block, z, vx averaged over all blocks) or None."""
    t = run.table("flow.csv")
    if t is None:
        return None
    cyc, z, vx = num(t, "cycle"), num(t, "z"), num(t, "vx")
    if cyc is None or z is None or vx is None or not usable(vx):
        return None
    bl = blocks(cyc)
    last_c, last = bl[-1]
    o = np.argsort(z[last])
    zs = np.unique(z[np.isfinite(z)])
    mean = np.array([np.nanmean(vx[z == h]) if np.isfinite(vx[z == h]).any() else np.nan
                     for h in zs])
    return z[last][o], vx[last][o], last_c, zs, mean, len(bl)


def draw_flow(ax, runs):
    drawn = False
    single = len(runs) == 1
    for run, col in zip(runs, colours(len(runs))):
        f = flow_profile(run)
        if f is None:
            continue
        zl, vl, c, za, va, n = f
        suffix = "" if single else f"{run.label}: "
        ax.plot(va, za, "-", color="black" if single else col, lw=1.5,
                label=f"{suffix}mean of {n} blocks")
        ax.plot(vl, zl, "--", color="0.5" if single else col, lw=1.0,
                label=f"{suffix}cycle {c:g}")
        drawn = True
    if not drawn:
        no_data(ax, "flow profile")
        return False
    ax.axvline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel(r"mean horizontal velocity $v_x$ (reduced units)")
    ax.set_ylabel(f"height z ({LENGTH})")
    ax.set_title("Stratified flow")
    ax.legend(frameon=False)
    return True


def trajectory_segments(run):
    """[(species, x, z)] of each tracked grain's last TRAJ_POINTS samples."""
    t = run.table("trajectories.csv")
    if t is None or "species" not in t:
        return []
    gid, cyc, x, z = num(t, "id"), num(t, "cycle"), num(t, "x"), num(t, "z")
    if gid is None or cyc is None or x is None or z is None:
        return []
    species = np.array([s.lower() for s in t["species"]])
    out = []
    for g in np.unique(gid[np.isfinite(gid)]):
        idx = np.nonzero(gid == g)[0]
        idx = idx[np.argsort(cyc[idx], kind="stable")][-TRAJ_POINTS:]
        large = species[idx[0]] in ("large", "1", "l")
        out.append((large, x[idx], z[idx]))
    return out


def trajectory_aspect(run):
    """Height over width of the region trajectories are drawn in."""
    segs = trajectory_segments(run)
    xs = np.concatenate([x for _, x, _ in segs])
    zs = np.concatenate([z for _, _, z in segs])
    w = run.width or (np.nanmax(xs) - np.nanmin(xs) + 2.0)
    return (np.nanmax(zs) - np.nanmin(zs) + 2.0) / max(w, 1e-9)


def draw_trajectories(ax, run, title=None):
    segs = trajectory_segments(run)
    if not segs:
        no_data(ax, "trajectories")
        return False
    # Small grains first so the large ones, fewer and black, stay visible on top.
    for want_large in (False, True):
        for large, x, z in segs:
            if large != want_large:
                continue
            col = "black" if large else "0.6"
            ax.plot(x, z, "-", color=col, lw=0.9 if large else 0.7, zorder=3 if large else 2)
            ax.plot(x, z, "o", color=col, ms=1.6 if large else 1.2,
                    zorder=3 if large else 2)
    # Equal aspect by shrinking the box: a layer is far wider than it is deep, and
    # stretching the limits instead would leave the segments a thin line.
    xs = np.concatenate([x for _, x, _ in segs])
    zs = np.concatenate([z for _, _, z in segs])
    pad = 1.0
    if run.width:
        ax.set_xlim(0, run.width)
    else:
        ax.set_xlim(np.nanmin(xs) - pad, np.nanmax(xs) + pad)
    ax.set_ylim(np.nanmin(zs) - pad, np.nanmax(zs) + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(f"x ({LENGTH})")
    ax.set_ylabel("z")  # same scale as x: the box is often too thin for a long label
    ax.set_title(title or f"Trajectories, last {TRAJ_POINTS} samples (large black)")
    return True


def draw_energy(fig, runs):
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    drawn = False
    single = len(runs) == 1
    for run, col in zip(runs, colours(len(runs))):
        t = run.table("series.csv")
        if t is None:
            continue
        cyc = num(t, "cycle")
        ke, ov = num(t, "kinetic_energy"), num(t, "max_overlap")
        lab = None if single else run.label
        if usable(cyc) and usable(ke):
            ax1.plot(cyc, ke, color="black" if single else col, lw=1.0, label=lab)
            drawn = True
        if usable(cyc) and usable(ov):
            ax2.plot(cyc, ov, color="firebrick" if single else col, lw=1.0, label=lab)
            drawn = True
    if not drawn:
        return False
    ke_all = np.concatenate([l.get_ydata() for l in ax1.get_lines()] or [np.array([])])
    ke_all = ke_all[np.isfinite(ke_all)]
    if ke_all.size and ke_all.min() > 0 and ke_all.max() / ke_all.min() > 100:
        ax1.set_yscale("log")
    ax1.set_ylabel("kinetic energy")
    ax1.set_title("Kinetic energy and largest overlap")
    ax2.set_ylabel("max overlap (diameters)")
    ax2.set_xlabel("cycle")
    if not single:
        ax1.legend(frameon=False)
    return True


# ---------------------------------------------------------------- output

def plotted_lines(fig):
    """Every line drawn in the figure as rows (panel, line, label, x, y), the panels and
    lines numbered from 0: the figure's numbers, for reading or checking it."""
    rows = []
    for a, ax in enumerate(fig.axes):
        for k, line in enumerate(ax.get_lines()):
            label = line.get_label()
            if label.startswith("_"):
                label = ""
            for x, y in zip(*line.get_data()):
                rows.append((a, k, label.replace(",", ";"), float(x), float(y)))
    return rows


def save(fig, path, title=None):
    """Writes the figure to `path` and its lines' data to `path` with .lines.csv for .png."""
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    data = os.path.splitext(path)[0] + ".lines.csv"
    tmp_data = f"{data}.tmp.{os.getpid()}"
    with open(tmp_data, "w") as f:
        f.write("panel,line,label,x,y\n")
        for row in plotted_lines(fig):
            f.write("%d,%d,%s,%r,%r\n" % row)
    tmp = f"{path}.tmp.{os.getpid()}.png"
    fig.savefig(tmp)
    plt.close(fig)
    os.replace(tmp_data, data)
    os.replace(tmp, path)  # readers never see half a picture
    print(path)


def single_figure(kind, runs, path, title):
    if kind == "trajectories":
        with_traj = [r for r in runs if trajectory_segments(r)]
        if not with_traj:
            return False
        n = len(with_traj)
        # Size the figure to the layer's shape, as equal axes would leave the rest blank.
        aspect = max(trajectory_aspect(r) for r in with_traj)
        row = min(6.0, max(1.2, 7.5 * aspect + 1.1))
        fig, axes = plt.subplots(n, 1, figsize=(8.5, row * n + 0.3), squeeze=False)
        for ax, run in zip(axes[:, 0], with_traj):
            draw_trajectories(ax, run, title=run.label if n > 1 else None)
        save(fig, path, title)
        return True
    if kind == "energy":
        fig = plt.figure(figsize=(7, 5))
        if not draw_energy(fig, runs):
            plt.close(fig)
            return False
        save(fig, path, title)
        return True
    size = {"com": (7, 4.2), "profiles": (8, 4.5), "flow": (5, 5)}[kind]
    fig, ax = plt.subplots(figsize=size)
    ok = {"com": draw_com, "profiles": draw_profiles, "flow": draw_flow}[kind](ax, runs)
    if not ok:
        plt.close(fig)
        return False
    save(fig, path, title)
    return True


def panel(runs, path, title):
    fig, axes = plt.subplots(2, 2, figsize=(13, 9))
    draw_com(axes[0, 0], runs)
    draw_profiles(axes[0, 1], runs)
    draw_flow(axes[1, 0], runs)
    draw_trajectories(axes[1, 1], runs[0],
                      title=None if len(runs) == 1 else f"Trajectories ({runs[0].label})")
    save(fig, path, title)


def main(argv):
    p = argparse.ArgumentParser(description="Draw the figures of granseg run directories.")
    p.add_argument("--out", help="combined 2x2 panel (or one figure, if named after it)")
    p.add_argument("--title", help="title over each figure")
    p.add_argument("dirs", nargs="+", metavar="DIR")
    a = p.parse_args(argv)
    try:
        runs = [Run(d) for d in a.dirs]
    except InputError as e:
        print(f"granseg plot: {e}", file=sys.stderr)
        return 2

    if a.out:
        outdir = os.path.dirname(os.path.abspath(a.out))
        stem = os.path.splitext(os.path.basename(a.out))[0]
    else:
        outdir = os.path.join(runs[0].path, "figures")
        stem = None
    try:
        os.makedirs(outdir, exist_ok=True)
        written = 0
        for kind in KINDS:
            path = a.out if kind == stem else os.path.join(outdir, f"{kind}.png")
            written += single_figure(kind, runs, path, a.title)
        if a.out and stem not in KINDS:
            panel(runs, a.out, a.title)
            written += 1
    except OSError as e:
        print(f"granseg plot: {e.filename or outdir}: {e.strerror or e}", file=sys.stderr)
        return 1
    if written == 0:
        print("granseg plot: the run files hold no rows yet; nothing drawn", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

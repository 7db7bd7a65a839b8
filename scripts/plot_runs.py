#!/usr/bin/env python3
"""Figures of shear runs for the reproduction report (docs/reproduction.md), one per result
figure of Peña, García-Rojo & Herrmann, Granular Matter 9 (2007).

Usage (one command regenerates every figure; docs/figures/README.md has the exact ones):
  pip install matplotlib numpy
  python3 scripts/plot_runs.py OUT LABEL=RUN_DIR [LABEL=RUN_DIR ...] [--smooth N] [--format svg|png|pdf]
                               [--window LO HI] [--smooth-strain DG] [--figures macro,...,table]

Reads the output directories of `polydem shear` (columns: docs/book/src/reference/columns.md):
series.csv, summary.json, config.toml, profile.csv, rotation_pdf.csv, polar_branch.csv,
polar_orientation.csv, packing_end.json. A file or column a run lacks (an older run, or a
run still going, which has only series.csv and layers.csv) is skipped with a printed note;
a figure with nothing to draw is not written.

  file                paper   content
  OUT/macro.*         Fig 4, 6  F_s/F_n (a) and void ratio e (b) against γ, every run overlaid
  OUT/coordination.*  Fig 5   C_m = tr F (`coordination`) against γ
  OUT/branch.*        Fig 7   polar density of branch vectors, initial (top) and steady (bottom)
  OUT/orientation.*   Fig 8   polar density of grain orientations θ^p, initial and steady
  OUT/deviators.*     Fig 9   (F_yy − F_xx)/C_m (a), (I_yy − I_xx)/tr I (b), (J_yy − J_xx)/tr J (c)
  OUT/quotients.*     Fig 10  major/minor principal value of F (a) and of I (b)
  OUT/directions.*    Fig 11  θ_F, θ_I, θ_σ (degrees in [0°, 180°)) against γ
  OUT/grains.*        —       grain polygons coloured by θ^p, mean fabric axes
  OUT/forcechains.*   Fig 12  forces above the mean |f| (width ∝ |f|) and F^p axes of their grains
  OUT/profile.*       Fig 13  steady rotation per unit strain against y/h, maximum, 80 %, band
  OUT/rotation.*      Fig 14  mean accumulated rotation (`mean_rotation`) against γ
  OUT/rotation_pdf.*  Fig 15  PDF of the accumulated rotation at the end of the run
  OUT/table.md        —       the steady-state numbers of summary.json and profile.csv, one row a run;
                              Fig 12 and 15 in numbers; the dilated zone and the flowing layers (layers.csv)

--window LO HI compares runs of different lengths over one window (the seeds study: seed 1
is a campaign run to γ = 35, seeds 2 and 3 runs to γ = 10): every series is cut at γ = HI, the
steady rows are those with LO ≤ γ ≤ HI, and table.md's means ± block errors are computed from
series.csv over that window by the Rust statistics that write summary.json's (polydem's
Run.steady_state: 10 equal consecutive blocks, the remainder left out of the error; angles as
axial means). The run files are read by the polydem package (`pip install ./python`). Columns that only the run's own
window gives (the band and the rotation per unit strain, from summary.json and profile.csv) read
"—" for a run whose steady window is not LO–HI, and the end-state rows of Fig 12 and 15 are
left out for a run cut at HI. Runs labelled NAME-K (K = 1, 2, …) form a group: table.md then
adds, per group, the mean over its runs and their standard deviation (the seed-to-seed scatter),
next to the mean within-run block error. With --window only the outputs drawn from
series.csv are written (macro, coordination, deviators, quotients, directions, rotation, table);
the others come from histograms, profiles and end states over each run's own window. --figures
writes only the named outputs (file names without extension, as in the list above).

Line style follows the paper: solid for λ = 1, dashed for elongated grains (λ from the run's
config.toml `aspect`); one colour per run.

What is drawn, exactly:
- Series curves are running means over `--smooth` samples (default 25), or over
  `--smooth-strain` DG of strain in every run, of the raw columns
  (angles: running mean of the doubled angle as a unit vector); nothing else is done.
- Polar figures: the histogram densities of the CSV (θ^p is axial: each bin also at
  θ + 180°); the dashed circle is the maximum of the drawn density (as in the paper);
  solid lines are the principal axes (thick: major, thin: minor) of the mean tensor over the
  same samples as the histogram: initial = the first series row (the histograms' initial
  sample is the first sample of the shear phase), steady = the mean of the tensor
  components over rows with strain ≥ config `steady_from` (the histograms' steady window).
  Branch: fabric F (fabric_xx/xy/yy). Orientation: the grains' long axes, i.e. the minor
  principal axis of the mean inertia tensor I (inertia_xx/xy/yy) = the major axis of
  J = tr(I)δ − I. Dashed grey lines are the x and y reference axes.
- Fig 9 (b) and (c) are the same tensor in the two sign conventions (docs/validation.md,
  "Sign convention of the inertia figures"). Fig 10 (b): J's principal quotient equals I's
  by construction, so it is not drawn twice.
- Profile: the maximum of profile.csv `rotation_per_strain` (solid vertical) and 80 % of it
  (dashed vertical) per run, and the band edges summary.json shear_band lower/upper
  (dotted horizontal; absent without summary.json).

Fig 12: forcechains.* draws, per run, the contact networks at the start of shear and at the
end (contacts_start.csv, contacts_end.csv; for runs made before shear runs wrote them,
`polydem contacts RUN` writes contacts_end.csv from the checkpoint): grain-grain contacts
whose force magnitude |f| exceeds the mean over all contacts, as lines between the two
centroids with width ∝ |f| (light), and for every grain carrying such a contact the
principal axes of its fabric tensor F^p = Σ_c n n (unit branch directions from the centroid
to each contact point, all its contacts; thick major, thin minor, lengths ∝ the principal
values / C_p × d). grains.* draws the start packing (config.toml `packing`, before
settling) and the end state (packing_end.json; wall grains grey), free grains coloured by
the angle of their long axis, with the principal axes of the mean fabric F (first / last
series row) through the cell centre.
"""

import argparse
import json
import os
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import polydem  # noqa: E402  (pip install ./python)
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402


FORMAT = "svg"
WINDOW = None  # (LO, HI) of --window, or None: each run's own steady window
SMOOTH_STRAIN = None  # --smooth-strain: the running mean's width in γ, or None: --smooth samples
NOTED = set()


def note(msg):
    if msg not in NOTED:
        NOTED.add(msg)
        print("note: " + msg)


# ---------------------------------------------------------------- reading


# A run's files, read by the polydem package (polydem.load_run), by file name.
FILES = {
    "series.csv": lambda run: run.series,
    "layers.csv": lambda run: run.layers,
    "contacts_start.csv": lambda run: run.contacts("start"),
    "contacts_end.csv": lambda run: run.contacts("end"),
    "profile.csv": lambda run: run.profile,
    "rotation_pdf.csv": lambda run: run.distributions["rotation_pdf"],
    "polar_branch.csv": lambda run: run.distributions["polar_branch"],
    "polar_orientation.csv": lambda run: run.distributions["polar_orientation"],
}
LOADED = {}


def loaded(directory):
    """polydem.load_run(directory), once per directory."""
    if directory not in LOADED:
        LOADED[directory] = polydem.load_run(directory)
    return LOADED[directory]


def read_csv(path):
    """Columns of one of a run's CSV files as float arrays; {} if it is absent or has no rows."""
    directory, name = os.path.split(path)
    if not os.path.exists(path):
        return {}
    df = FILES[name](loaded(directory))
    if df is None or len(df) == 0:
        return {}
    return {k: df[k].to_numpy(dtype=float) for k in df.columns}


def read_json(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


class Run:
    def __init__(self, label, path):
        self.label, self.path = label, path
        self.series = read_csv(os.path.join(path, "series.csv"))
        self.summary = read_json(os.path.join(path, "summary.json"))
        cfg = os.path.join(path, "config.toml")
        self.config = {}
        if os.path.exists(cfg):
            with open(cfg, "rb") as f:
                self.config = tomllib.load(f)
        if not self.series:
            note(f"{label}: no rows in {path}/series.csv")
        # Cut at the common window's end (--window): the run as it stood at γ = HI.
        self.cut = False
        if WINDOW is not None and self.series:
            keep = self.series["strain"] <= WINDOW[1] + 1e-9
            self.cut = not keep.all()
            self.series = {k: v[keep] for k, v in self.series.items()}
        if self.summary is None:
            note(f"{label}: no summary.json (run still going?); steady numbers from series.csv where needed")

    def col(self, key, figure):
        """A series column, or None with a note."""
        if key not in self.series:
            if self.series:
                note(f"{self.label}: series.csv has no column {key}; not in {figure}")
            return None
        return self.series[key]

    def file(self, name, figure):
        """A CSV of the run directory, or {} with a note."""
        d = read_csv(os.path.join(self.path, name))
        if not d:
            note(f"{self.label}: no {name}; not in {figure}")
        return d

    def style(self):
        return "-" if self.config.get("aspect", 1.0) == 1.0 else "--"

    def smooth_n(self, n):
        """The running mean's width in samples: n, or --smooth-strain over the run's sample spacing."""
        if SMOOTH_STRAIN is None or len(self.series.get("strain", [])) < 2:
            return n
        return max(1, int(round(SMOOTH_STRAIN / np.median(np.diff(self.series["strain"])))))

    def steady_rows(self):
        """Mask of the series rows in the steady window (strain ≥ steady_from, or --window)."""
        return self.in_window(self.series["strain"])

    def in_window(self, strain):
        """Mask of the strains in the steady window (strain ≥ steady_from, or --window)."""
        if WINDOW is not None:
            return (strain >= WINDOW[0]) & (strain <= WINDOW[1] + 1e-9)
        return strain >= self.config.get("steady_from", float("nan"))

    def own_window(self):
        """True when the steady window is the run's own (summary.json and profile.csv apply)."""
        if WINDOW is None:
            return True
        return not self.cut and self.config.get("steady_from") == WINDOW[0]


def smooth(x, n):
    if n <= 1 or len(x) < n:
        return x
    return np.convolve(x, np.ones(n) / n, mode="valid")


def smooth_angle(deg, n):
    """Running mean of angles on [0°, 180°): average the doubled angle as a unit vector."""
    two = np.deg2rad(2.0 * deg)
    return np.rad2deg(0.5 * np.arctan2(smooth(np.sin(two), n), smooth(np.cos(two), n))) % 180.0


def axes_of(xx, xy, yy):
    """Principal values and directions (rad) of a symmetric 2 × 2 tensor, major first."""
    w, v = np.linalg.eigh(np.array([[xx, xy], [xy, yy]]))
    return [(w[i], np.arctan2(v[1, i], v[0, i])) for i in (1, 0)]


def tensor(run, prefix, which):
    """Mean (xx, xy, yy) of `prefix`_xx.. over the initial row or the steady rows, or None."""
    cols = [run.col(f"{prefix}_{c}", f"{prefix} axes") for c in ("xx", "xy", "yy")]
    if any(c is None for c in cols):
        return None
    if which == "initial":
        return tuple(c[0] for c in cols)
    m = run.steady_rows()
    if not m.any():
        note(f"{run.label}: no series rows in the steady window; no steady {prefix} axes")
        return None
    return tuple(c[m].mean() for c in cols)


def save(fig, out, name):
    path = os.path.join(out, f"{name}.{FORMAT}")
    fig.savefig(path)
    plt.close(fig)
    return path


# ---------------------------------------------------------------- figures against γ


def series_panels(runs, out, n, name, panels, legend_loc="best"):
    """One panel per (column, y label) against γ, every run overlaid; None if nothing drawn."""
    fig, axes = plt.subplots(len(panels), 1, figsize=(6, 2.6 * len(panels) + 0.4), sharex=True, squeeze=False)
    axes = axes[:, 0]
    drawn = False
    for ax, (key, ylabel) in zip(axes, panels):
        for i, r in enumerate(runs):
            y = r.col(key, name)
            if y is None:
                continue
            k = r.smooth_n(n)
            ax.plot(smooth(r.series["strain"], k), smooth(y, k), r.style(), color=f"C{i}", lw=1, label=r.label)
            drawn = True
        ax.set_ylabel(ylabel)
        if ax.has_data():
            ax.legend(fontsize=8, loc=legend_loc)
    axes[-1].set_xlabel(r"shear strain $\gamma$")
    fig.tight_layout()
    if not drawn:
        plt.close(fig)
        note(f"{name}: nothing to draw, not written")
        return None
    return save(fig, out, name)


def macro(runs, out, n):
    """Fig 4 / Fig 6: F_s/F_n and e against γ."""
    return series_panels(runs, out, n, "macro", [("friction", "$F_s/F_n$"), ("void_ratio", "void ratio $e$")])


def coordination(runs, out, n):
    """Fig 5: C_m against γ."""
    return series_panels(runs, out, n, "coordination", [("coordination", r"$C_m = \mathrm{tr}\,F$")])


def deviators(runs, out, n):
    """Fig 9: normalised deviators of F, I and J against γ."""
    return series_panels(runs, out, n, "deviators", [
        ("fabric_norm_deviator", r"$(F_{yy}-F_{xx})/C_m$"),
        ("inertia_norm_deviator", r"$(I_{yy}-I_{xx})/\mathrm{tr}\,I$"),
        ("orientation_norm_deviator", r"$(J_{yy}-J_{xx})/\mathrm{tr}\,J$"),
    ])


def quotients(runs, out, n):
    """Fig 10: major/minor principal value of F and of I against γ."""
    return series_panels(runs, out, n, "quotients", [
        ("fabric_principal_quotient", r"$F_M/F_m$"),
        ("inertia_principal_quotient", r"$I_M/I_m$"),
    ])


def rotation(runs, out, n):
    """Fig 14: mean accumulated rotation against γ."""
    return series_panels(runs, out, n, "rotation", [("mean_rotation", r"mean accumulated rotation (rad)")])


def directions(runs, out, n):
    """Fig 11: θ_F, θ_I, θ_σ against γ."""
    fig, axes = plt.subplots(3, 1, figsize=(6, 7), sharex=True)
    drawn = False
    for ax, key, sym in zip(axes, ["theta_fabric", "theta_inertia", "theta_stress"], ["F", "I", r"\sigma"]):
        for i, r in enumerate(runs):
            y = r.col(key, "directions")
            if y is None:
                continue
            k = r.smooth_n(n)
            ax.plot(smooth(r.series["strain"], k), smooth_angle(y, k), ".", ms=2, color=f"C{i}", label=r.label)
            drawn = True
        ax.set_ylabel(rf"$\theta_{{{sym}}}$ (°)")
        ax.set_ylim(0, 180)
        ax.set_yticks([0, 45, 90, 135, 180])
    if axes[0].has_data():
        axes[0].legend(markerscale=5, fontsize=8)
    axes[-1].set_xlabel(r"shear strain $\gamma$")
    fig.tight_layout()
    if not drawn:
        plt.close(fig)
        return None
    return save(fig, out, "directions")


# ---------------------------------------------------------------- polar distributions


def polar_panel(ax, theta, width, density, axes, title):
    """One rose: bars, dashed circle at the maximum, principal axes solid, x/y dashed."""
    ax.bar(theta, density, width=width, color="0.6", edgecolor="0.3", lw=0.3)
    rmax = density.max()
    t = np.linspace(0, 2 * np.pi, 361)
    ax.plot(t, np.full_like(t, rmax), "k--", lw=0.7)
    for ref in (0, np.pi / 2):
        ax.plot([ref, ref + np.pi], [rmax, rmax], "--", color="0.5", lw=0.7)
    if axes is not None:
        for (_, ang), lw in zip(axes, (2.0, 1.0)):
            ax.plot([ang, ang + np.pi], [rmax, rmax], "k-", lw=lw)
    ax.set_ylim(0, rmax * 1.05)
    ax.grid(False)
    ax.spines["polar"].set_visible(False)
    ax.set_yticklabels([])
    ax.set_xticks(np.deg2rad([0, 45, 90, 135, 180, 225, 270, 315]))
    ax.set_title(title, fontsize=9)


def polar(runs, out, name, filename, prefix, axial):
    """Fig 7 (branch vectors, fabric axes) / Fig 8 (orientations, long axes of I)."""
    data = [(r, r.file(filename, name)) for r in runs]
    data = [(r, p) for r, p in data if p]
    if not data:
        note(f"{name}: no run has {filename}, not written")
        return None
    fig, grid = plt.subplots(2, len(data), subplot_kw={"projection": "polar"}, figsize=(3.2 * len(data), 6.6), squeeze=False)
    for j, (r, p) in enumerate(data):
        mid = np.deg2rad(0.5 * (p["bin_start_deg"] + p["bin_end_deg"]))
        width = np.deg2rad(p["bin_end_deg"] - p["bin_start_deg"])
        for i, which in enumerate(("initial", "steady")):
            dens = p[f"{which}_density"]
            theta, w = mid, width
            if axial:
                theta, w, dens = np.concatenate([mid, mid + np.pi]), np.concatenate([width, width]), np.concatenate([dens, dens])
            t = tensor(r, prefix, which)
            ax_list = None
            if t is not None:
                ax_list = axes_of(*t)
                if prefix == "inertia":  # long axis = minor axis of I: J's order
                    ax_list = ax_list[::-1]
            major = f", major {np.rad2deg(ax_list[0][1]) % 180:.0f}°" if ax_list else ""
            polar_panel(grid[i, j], theta, w, dens, ax_list, f"{r.label} {which}{major}")
    fig.tight_layout()
    return save(fig, out, name)


def branch(runs, out):
    return polar(runs, out, "branch", "polar_branch.csv", "fabric", axial=False)


def orientation(runs, out):
    return polar(runs, out, "orientation", "polar_orientation.csv", "inertia", axial=True)


# ---------------------------------------------------------------- grain pictures


def long_axis(v):
    """Angle (rad, [0, π)) of the major axis of a polygon's central second moment of area."""
    x, y = v[:, 0], v[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    c = x * y1 - x1 * y
    a = 0.5 * c.sum()
    cx, cy = ((x + x1) * c).sum() / (6 * a), ((y + y1) * c).sum() / (6 * a)
    sxx = ((x * x + x * x1 + x1 * x1) * c).sum() / 12 - a * cx * cx
    syy = ((y * y + y * y1 + y1 * y1) * c).sum() / 12 - a * cy * cy
    sxy = ((x * y1 + 2 * x * y + 2 * x1 * y1 + x1 * y) * c).sum() / 24 - a * cx * cy
    return (0.5 * np.arctan2(2 * sxy, sxx - syy)) % np.pi


def find_packing(run):
    """The start packing named in config.toml, looked for from the cwd and the run's parents;
    for a run that made its sample itself, the RUN/packing.json it kept."""
    rel = run.config.get("packing")
    if not rel:
        own = os.path.join(run.path, "packing.json")
        return own if os.path.exists(own) else None
    base = os.path.abspath(run.path)
    for _ in range(5):
        cand = os.path.join(base, rel)
        if os.path.exists(cand):
            return cand
        base = os.path.dirname(base)
    return rel if os.path.exists(rel) else None


def grains_panel(ax, fig, packing, fabric, title):
    free = [np.array(g["vertices"]) for g in packing["grains"] if not g.get("wall")]
    walls = [np.array(g["vertices"]) for g in packing["grains"] if g.get("wall")]
    ang = np.rad2deg([long_axis(v) for v in free])
    pc = PolyCollection(free, array=ang, cmap="twilight", clim=(0, 180), edgecolors="k", linewidths=0.1)
    ax.add_collection(pc)
    if walls:
        ax.add_collection(PolyCollection(walls, facecolors="0.75", edgecolors="k", linewidths=0.1))
    pts = np.concatenate(free + walls)
    ax.set_xlim(pts[:, 0].min(), pts[:, 0].max())
    ax.set_ylim(pts[:, 1].min(), pts[:, 1].max())
    if fabric is not None:
        cx, cy = pts.mean(axis=0)
        half = 0.4 * (pts[:, 1].max() - pts[:, 1].min())
        ax_list = axes_of(*fabric)
        for (val, a), lw in zip(ax_list, (2.5, 1.5)):
            r = half * val / ax_list[0][0]
            ax.plot([cx - r * np.cos(a), cx + r * np.cos(a)], [cy - r * np.sin(a), cy + r * np.sin(a)], "k-", lw=lw)
        title += f", $\\theta_F$ = {np.rad2deg(ax_list[0][1]) % 180:.0f}°"
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=9)
    fig.colorbar(pc, ax=ax, label=r"$\theta^p$ (°)", shrink=0.7, ticks=[0, 45, 90, 135, 180])


def grains(runs, out):
    """Fig 12 substitute: start and end packings, coloured by θ^p, mean fabric axes."""
    pics = []
    for r in runs:
        start = find_packing(r)
        if start is None:
            what = f"start packing {r.config['packing']!r} not found" if r.config.get("packing") else "config.toml names no start packing"
            note(f"{r.label}: {what}; not in grains")
        else:
            pics.append((r, read_json(start), "initial", "start packing (before settling), F of the first sample"))
        end = read_json(os.path.join(r.path, "packing_end.json"))
        if end is None:
            note(f"{r.label}: no packing_end.json; not in grains")
        else:
            pics.append((r, end, "end", "end state, F of the last sample"))
    if not pics:
        note("grains: nothing to draw, not written")
        return None
    fig, axes = plt.subplots(len(pics), 1, figsize=(7, 3.6 * len(pics)), squeeze=False)
    for ax, (r, pk, which, what) in zip(axes[:, 0], pics):
        fab = None
        if r.series and all(f"fabric_{c}" in r.series for c in ("xx", "xy", "yy")):
            k = 0 if which == "initial" else -1
            fab = tuple(r.series[f"fabric_{c}"][k] for c in ("xx", "xy", "yy"))
        grains_panel(ax, fig, pk, fab, f"{r.label}: {what}")
    fig.tight_layout()
    return save(fig, out, "grains")


def chains_panel(ax, contacts, diameter, title):
    """Contact forces above the mean |f| as lines between the grain centres, width ∝ |f|
    (light), and the principal axes of those grains' fabric tensors F^p (black)."""
    c = contacts
    fn, ft = c["force_normal"], c["force_tangential"]
    f = np.hypot(fn, ft)
    mean = f.mean()
    strong = f > mean
    both_free = (c["wall_i"] == 0) & (c["wall_j"] == 0)
    sel = strong & both_free
    segs = np.stack([np.stack([c["x_i"][sel], c["y_i"][sel]], 1), np.stack([c["x_j"][sel], c["y_j"][sel]], 1)], 1)
    ax.add_collection(LineCollection(segs, linewidths=0.6 * f[sel] / mean, colors="tab:orange", alpha=0.8))
    # F^p = Σ_c n n over unit branch directions (centroid → contact point) of every contact of
    # the grain, for the grains that carry a strong contact.
    fab = {}
    for k in range(len(f)):
        for side, other in (("i", "j"), ("j", "i")):
            if c[f"wall_{side}"][k]:
                continue
            gid = int(c[f"id_{side}"][k])
            centre = np.array([c[f"x_{side}"][k], c[f"y_{side}"][k]])
            n = np.array([c["point_x"][k], c["point_y"][k]]) - centre
            n /= np.linalg.norm(n)
            e = fab.setdefault(gid, [centre, np.zeros(3), False])
            e[1] += (n[0] * n[0], n[0] * n[1], n[1] * n[1])
            e[2] |= bool(strong[k])
    axes_segs, widths = [], []
    for centre, t, in_chain in fab.values():
        if not in_chain:
            continue
        trace = t[0] + t[2]
        for (val, a), lw in zip(axes_of(*t), (1.0, 0.4)):
            r = 0.5 * diameter * val / trace
            d = r * np.array([np.cos(a), np.sin(a)])
            axes_segs.append([centre - d, centre + d])
            widths.append(lw)
    ax.add_collection(LineCollection(axes_segs, linewidths=widths, colors="k"))
    xs = np.concatenate([c["x_i"], c["x_j"]])
    ys = np.concatenate([c["y_i"], c["y_j"]])
    lo = np.percentile(xs, 0.5), np.percentile(ys, 0.5)
    hi = np.percentile(xs, 99.5), np.percentile(ys, 99.5)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"{title}: {sel.sum()} of {len(f)} contacts above the mean |f| = {mean:.3g} N", fontsize=8)


def forcechains(runs, out):
    """Fig 12: force chains above the mean force and the fabric axes of their grains,
    at the start of shear (contacts_start.csv) and at the end (contacts_end.csv)."""
    pics = []
    for r in runs:
        for name, what in (("contacts_start.csv", "start of shear"), ("contacts_end.csv", "end of the run")):
            c = r.file(name, "forcechains")
            if c:
                g = r.series["strain"][-1] if (name == "contacts_end.csv" and r.series) else 0.0
                pics.append((r, c, f"{r.label}, {what} (γ = {g:.1f})"))
    if not pics:
        note("forcechains: nothing to draw, not written")
        return None
    fig, axes = plt.subplots(len(pics), 1, figsize=(7, 4.3 * len(pics)), squeeze=False)
    for ax, (r, c, title) in zip(axes[:, 0], pics):
        chains_panel(ax, c, r.config.get("diameter", 1e-3), title)
    fig.tight_layout()
    return save(fig, out, "forcechains")


# ---------------------------------------------------------------- rotation


def profile(runs, out):
    """Fig 13: steady rotation per unit strain against y/h, maximum, 80 %, band edges."""
    fig, ax = plt.subplots(figsize=(4.8, 5))
    for i, r in enumerate(runs):
        p = r.file("profile.csv", "profile")
        if not p:
            continue
        c = f"C{i}"
        rot = p["rotation_per_strain"]
        band = (r.summary or {}).get("shear_band") or {}
        width = f" (band {band['width']:.2f} h)" if "width" in band else ""
        marker = "o-" if r.style() == "-" else "s--"
        ax.plot(rot, p["y_rel"], marker, ms=3, color=c, mfc=c if r.style() == "-" else "none", label=r.label + width)
        ax.axvline(rot.max(), color=c, ls="-", lw=0.8)
        ax.axvline(0.8 * rot.max(), color=c, ls="--", lw=0.8)
        if not band:
            note(f"{r.label}: no shear_band in summary.json; band edges not drawn")
        for edge in ("lower", "upper"):
            if edge in band:
                ax.axhline(band[edge], color=c, ls=":", lw=0.8)
    if not ax.has_data():
        plt.close(fig)
        return None
    ax.set_xlabel(r"mean $|\Delta\theta|/\Delta\gamma$ (rad)")
    ax.set_ylabel("$y/h$")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save(fig, out, "profile")


def rotation_pdf(runs, out):
    """Fig 15: PDF of the accumulated rotation, as rotation_pdf.csv bins it."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for i, r in enumerate(runs):
        p = r.file("rotation_pdf.csv", "rotation_pdf")
        if not p:
            continue
        edges = np.append(p["bin_start_rad"], p["bin_end_rad"][-1])
        end = r.series["strain"][-1] if r.series else float("nan")
        ax.stairs(p["density"], edges, ls=r.style(), color=f"C{i}", label=f"{r.label} (γ = {end:.1f})")
    if not ax.has_data():
        plt.close(fig)
        return None
    ax.set_xlabel("accumulated rotation since shear began (rad)")
    ax.set_ylabel("PDF (1/rad)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save(fig, out, "rotation_pdf")


def axis_angle(a, b):
    """Angle (°, 0–90) between two axes given by their angles (rad)."""
    d = np.abs(np.mod(a - b, np.pi))
    return np.rad2deg(np.minimum(d, np.pi - d))


def chain_alignment(contacts, packing):
    """For the free grains that carry a contact with |f| above the mean: the median angle
    (°) between the major axis of the grain's fabric F^p (all its contacts) and (a) the
    branch direction of its largest-force contact, (b) its long axis (from `packing`'s
    vertices, by id; None without a packing). Random axes give 45° in (b); (a) is biased
    below 45°, since that contact is one of those F^p sums."""
    c = contacts
    f = np.hypot(c["force_normal"], c["force_tangential"])
    mean = f.mean()
    grains = {}
    for k in range(len(f)):
        for side in ("i", "j"):
            if c[f"wall_{side}"][k]:
                continue
            gid = int(c[f"id_{side}"][k])
            n = np.array([c["point_x"][k] - c[f"x_{side}"][k], c["point_y"][k] - c[f"y_{side}"][k]])
            n /= np.linalg.norm(n)
            e = grains.setdefault(gid, [np.zeros(3), 0.0, 0.0])
            e[0] += (n[0] * n[0], n[0] * n[1], n[1] * n[1])
            if f[k] > e[1]:
                e[1], e[2] = f[k], np.arctan2(n[1], n[0])
    shapes = {}
    if packing is not None:
        shapes = {int(g["id"]): long_axis(np.array(g["vertices"])) for g in packing["grains"] if not g.get("wall")}
    to_force, to_shape = [], []
    for gid, (t, fmax, dirn) in grains.items():
        if fmax <= mean:
            continue
        major = axes_of(*t)[0][1]
        to_force.append(axis_angle(major, dirn))
        if gid in shapes:
            to_shape.append(axis_angle(major, shapes[gid]))
    return len(to_force), float(np.median(to_force)), (float(np.median(to_shape)) if to_shape else None)


def rotation_phase(packing):
    """Accumulated rotations of the free grains (packing_end.json `angle`, since spawn; signed
    so that the median is positive): of those above π, the shares with rotation mod π in
    each quarter [0, π/4), [π/4, π/2), [π/2, 3π/4), [3π/4, π). Uniform: 25 % each."""
    a = np.array([g["angle"] for g in packing["grains"] if not g.get("wall") and g.get("angle") is not None])
    a = a * (1.0 if np.median(a) >= 0 else -1.0)
    big = a[a > np.pi]
    h, _ = np.histogram(np.mod(big, np.pi), bins=4, range=(0, np.pi))
    return len(a), len(big), h / max(len(big), 1)


def micro_tables(runs):
    """Lines for table.md: the force-chain alignment (Fig 12) and the rotation phase (Fig 15)."""
    lines = [
        "",
        "Fig 12 in numbers (contacts_start.csv, contacts_end.csv): for the free grains carrying a contact",
        "with |f| above the mean, the median angle between the major axis of the grain's fabric F^p and",
        "(a) the branch of its largest-force contact, (b) its long axis (start: the start packing's",
        "shapes, before settling; end: packing_end.json). Random axes give 45° in (b); (a) lies below",
        "45° even for random contacts, since that contact is one of those F^p sums (a grain with two",
        "contacts has F^p along them): compare (a) between runs and states, not with 45°.",
        "",
        "| run | state | grains | F^p to the strongest contact (°) | F^p to the long axis (°) |",
        "|---|---|---|---|---|",
    ]
    for r in runs:
        start = find_packing(r)
        states = [("contacts_start.csv", "start of shear", read_json(start) if start else None)]
        if not r.cut:
            states.append(("contacts_end.csv", "end", read_json(os.path.join(r.path, "packing_end.json"))))
        for name, what, pk in states:
            c = read_csv(os.path.join(r.path, name))
            if not c:
                continue
            n, a, b = chain_alignment(c, pk)
            lines.append(f"| {r.label} | {what} | {n} | {a:.1f} | {'—' if b is None else f'{b:.1f}'} |")
    lines += [
        "",
        "Fig 15 in numbers (packing_end.json): of the free grains rotated by more than π, the share",
        "whose rotation mod π lies in each quarter of [0, π) (uniform: 0.25 each).",
        "",
        "| run | grains | rotated > π | [0, π/4) | [π/4, π/2) | [π/2, 3π/4) | [3π/4, π) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        pk = None if r.cut else read_json(os.path.join(r.path, "packing_end.json"))
        if pk is None:
            continue
        n, big, h = rotation_phase(pk)
        shares = " | ".join(f"{x:.2f}" for x in h) if big else " | ".join("—" for _ in h)
        lines.append(f"| {r.label} | {n} | {big} | {shares} |")
    return lines


# ---------------------------------------------------------------- layers


FLOW_FRONT_E = 0.15  # a layer counts as dilated from this void ratio on (half the flowing e)
FLOW_SHARE = 0.8  # a layer flows if its steady e is at least this share of the largest layer's
LAYER_COLUMNS = [
    ("void_ratio", "e", 3),
    ("coordination", "C_m", 2),
    ("theta_orientation", "θ_I (°)", 0),
    ("orientation_anisotropy", "orientation anisotropy", 2),
    ("theta_fabric", "θ_F (°)", 0),
    ("fabric_anisotropy", "fabric anisotropy", 3),
]


def axial_mean(deg):
    """Mean of axial angles on [0°, 180°) (the doubled angle as a unit vector)."""
    two = np.deg2rad(2.0 * np.asarray(deg))
    return np.rad2deg(0.5 * np.arctan2(np.sin(two).mean(), np.cos(two).mean())) % 180.0


def axial_unwrapped(deg):
    """The axial mean of angles and the angles unwrapped to within ±90° of it (so that an
    ordinary spread or block error of them is the axial one)."""
    m = axial_mean(deg)
    return m, m + np.mod(np.asarray(deg) - m + 90.0, 180.0) - 90.0


def layer_grid(r):
    """layers.csv as {column: array [sample, layer]} with the sample strains, or None."""
    d = read_csv(os.path.join(r.path, "layers.csv"))
    if not d:
        return None
    n = int(d["layer"].max()) + 1
    rows = len(d["layer"]) // n
    grid = {k: v[: rows * n].reshape(rows, n) for k, v in d.items()}
    return grid, grid["strain"][:, 0], n


def layer_tables(runs):
    """Lines for table.md: where the dilated zone reaches, unit strain by unit strain, and the
    steady per-layer state of the flowing and the dense layers (docs/reproduction.md, *Where the
    band sits*). The outermost layer at each wall is left out of both."""
    marks = [m for m in (1, 2, 5, 10, 20, 35) if WINDOW is None or m <= WINDOW[1]]
    lines = [
        "",
        f"Where the dilated zone reaches (layers.csv): the span, in h from the bottom, of the layers whose",
        f"void ratio, averaged over the unit of strain ending at γ, is at least {FLOW_FRONT_E} (from the",
        "lowest such layer's lower edge to the highest one's upper edge).",
        "",
        "| run | " + " | ".join(f"γ = {g}" for g in marks) + " |",
        "|---" * (len(marks) + 1) + "|",
    ]
    grids = []
    for r in runs:
        g = layer_grid(r)
        if g is None:
            note(f"{r.label}: no layers.csv; not in the layer tables")
            continue
        grids.append((r, g))
        grid, strain, n = g
        cells = []
        for m in marks:
            rows = (strain > m - 1) & (strain <= m)
            if not rows.any():
                cells.append("—")
                continue
            e = grid["void_ratio"][rows].mean(axis=0)
            open_ = [k for k in range(1, n - 1) if e[k] >= FLOW_FRONT_E]
            cells.append(f"{open_[0] / n:.2f}–{(open_[-1] + 1) / n:.2f}" if open_ else "none")
        lines.append(f"| {r.label} | " + " | ".join(cells) + " |")
    lines += [
        "",
        f"The steady state layer by layer (layers.csv over the steady window): a layer flows if its",
        f"mean e is at least {FLOW_SHARE} of the largest layer's; the means over the flowing and over the",
        "dense layers (angles: axial means), with the range over the layers in parentheses.",
        "",
        "| run | layers | which | " + " | ".join(h for _, h, _ in LAYER_COLUMNS) + " |",
        "|---" * (len(LAYER_COLUMNS) + 3) + "|",
    ]
    for r, (grid, strain, n) in grids:
        rows = r.in_window(strain)
        if not rows.any():
            continue
        inner = range(1, n - 1)
        means = {}
        for key, _, _ in LAYER_COLUMNS:
            col = grid[key][rows]
            means[key] = {k: axial_mean(col[:, k]) if key.startswith("theta") else col[:, k].mean() for k in inner}
        top = max(means["void_ratio"].values())
        flowing = [k for k in inner if means["void_ratio"][k] >= FLOW_SHARE * top]
        for which, ks in (("flowing", flowing), ("dense", [k for k in inner if k not in flowing])):
            if not ks:
                lines.append(f"| {r.label} | none | {which} | " + " | ".join("—" for _ in LAYER_COLUMNS) + " |")
                continue
            span = f"{ks[0] / n:.2f}–{(ks[-1] + 1) / n:.2f} h" if ks == list(range(ks[0], ks[-1] + 1)) else f"{len(ks)} layers"
            cells = []
            for key, _, digits in LAYER_COLUMNS:
                v = np.array([means[key][k] for k in ks])
                m = axial_mean(v) if key.startswith("theta") else v.mean()
                cells.append(f"{m:.{digits}f} ({v.min():.{digits}f}–{v.max():.{digits}f})")
            lines.append(f"| {r.label} | {span} | {which} | " + " | ".join(cells) + " |")
    return lines


# ---------------------------------------------------------------- table


def window_stats(r):
    """{column: {"mean", "error", "samples"}} over the --window rows of series.csv, by the
    Rust statistics that write summary.json's steady_state (polydem's Run.steady_state)."""
    return loaded(r.path).steady_state(from_strain=WINDOW[0], to_strain=WINDOW[1] + 1e-9)


def group_lines(runs, stats, cols):
    """Lines for table.md: per group of runs labelled NAME-K, the mean over its runs ± their
    standard deviation (ddof 1), and the mean within-run block error, of each column."""
    groups = {}
    for r in runs:
        name, dash, k = r.label.rpartition("-")
        if dash and k.isdigit() and r.label in stats:
            groups.setdefault(name, []).append(r.label)
    groups = {g: m for g, m in groups.items() if len(m) >= 2}
    if not groups:
        return []
    lines = [
        "",
        "Over the runs of each group (labels NAME-K, e.g. the seeds): mean over the runs ± their",
        "standard deviation, then in brackets the mean of the runs' own block errors.",
        "",
        "| group | runs | " + " | ".join(c for c, _ in cols) + " |",
        "|---" * (len(cols) + 2) + "|",
    ]
    for g, members in groups.items():
        cells = []
        for name, key in cols:
            v = [stats[m].get(key) for m in members]
            if any(x is None for x in v):
                cells.append("—")
                continue
            means = np.array([x["mean"] for x in v])
            if key.startswith("theta"):
                _, means = axial_unwrapped(means)
            digits = 1 if key.startswith("theta") else 3
            err = np.nanmean([x["error"] for x in v])
            cells.append(f"{means.mean():.{digits}f} ± {means.std(ddof=1):.{digits}f} [{err:.{digits}f}]")
        lines.append(f"| {g} | {len(members)} | " + " | ".join(cells) + " |")
    return lines


def table(runs, out):
    """Steady-window values: mean ± block error from summary.json, band from its shear_band,
    fabric anisotropy (F_1 − F_2)/(F_1 + F_2) of the mean fabric, rotation per unit strain from profile.csv (mean over layers of abs(Δθ)/Δγ and of the signed
    Δθ/Δγ; a grain spinning at half the vorticity of a homogeneous flow gives ∓0.5)."""
    cols = [
        ("window γ", None),
        ("F_s/F_n", "friction"),
        ("e", "void_ratio"),
        ("C_m", "coordination"),  # z without rattlers in runs made before C_m = tr F became the column
        ("θ_F (°)", "theta_fabric"),
        ("θ_I (°)", "theta_inertia"),
        ("θ_σ (°)", "theta_stress"),
        ("F_yy−F_xx", "fabric_deviator"),
        ("fabric anisotropy", None),
        ("band (h)", None),
        ("⟨abs Δθ⟩/Δγ", None),
        ("⟨Δθ⟩/Δγ", None),
        ("mean rotation at end (rad)", None),
    ]
    lines = ["| run | " + " | ".join(c for c, _ in cols) + " |", "|---" * (len(cols) + 1) + "|"]
    stats = {}
    for r in runs:
        if not r.series:
            note(f"{r.label}: no series rows; not in table.md")
            continue
        if WINDOW is None and r.summary is None:
            note(f"{r.label}: no summary.json; not in table.md")
            continue
        st = r.summary["steady_state"] if WINDOW is None else window_stats(r)
        stats[r.label] = st
        own = r.own_window() and r.summary is not None
        p = read_csv(os.path.join(r.path, "profile.csv")) if own else {}
        cells = []
        for name, key in cols:
            if key is not None:
                m, e = (st.get(key) or {}).get("mean"), (st.get(key) or {}).get("error")
                if m is None or e is None:
                    cells.append("—")
                    continue
                digits = 1 if key.startswith("theta") else 3 if key in ("coordination", "fabric_deviator") else 4
                cells.append(f"{m:.{digits}f} ± {e:.{digits}f}")
            elif name == "window γ":
                lo = WINDOW[0] if WINDOW is not None else r.config.get("steady_from", float("nan"))
                cells.append(f"{lo:g}–{r.series['strain'][-1]:.2f}")
            elif name == "fabric anisotropy":
                # (F_1 − F_2)/(F_1 + F_2) of the mean tensor, frame-free.
                f = [(st.get(k) or {}).get("mean") for k in ("fabric_xx", "fabric_xy", "fabric_yy")]
                if None in f:
                    cells.append("—")
                    continue
                fxx, fxy, fyy = f
                cells.append(f"{np.hypot(fxx - fyy, 2.0 * fxy) / (fxx + fyy):.3f}")
            elif name == "band (h)":
                band = (r.summary.get("shear_band") or {}) if own else {}
                cells.append(f"{band['width']:.2f}" if "width" in band else "—")
            elif name == "⟨abs Δθ⟩/Δγ":
                cells.append(f"{np.mean(p['rotation_per_strain']):.3f}" if p else "—")
            elif name == "⟨Δθ⟩/Δγ":
                cells.append(f"{np.mean(p['signed_rotation_per_strain']):.3f}" if p else "—")
            else:
                cells.append(f"{r.series['mean_rotation'][-1]:.3f}" if "mean_rotation" in r.series else "—")
        lines.append(f"| {r.label} | " + " | ".join(cells) + " |")
    lines += group_lines(runs, stats, [c for c in cols if c[1] is not None])
    lines += micro_tables(runs)
    lines += layer_tables(runs)
    path = os.path.join(out, "table.md")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return path


# ---------------------------------------------------------------- main


def runs_from(specs):
    runs = []
    for spec in specs:
        label, _, path = spec.partition("=")
        if not path:
            raise SystemExit(f"expected LABEL=RUN_DIR, got {spec!r}")
        if not os.path.isdir(path):
            raise SystemExit(f"{label}: no directory {path}")
        runs.append(Run(label, path))
    return runs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("runs", nargs="+", metavar="LABEL=RUN_DIR")
    ap.add_argument("--smooth", type=int, default=25, help="running-mean window, samples")
    ap.add_argument("--format", default="svg", choices=["svg", "png", "pdf"], help="figure file type")
    ap.add_argument("--window", nargs=2, type=float, metavar=("LO", "HI"),
                    help="compare every run over LO ≤ γ ≤ HI, series cut at HI (see above)")
    ap.add_argument("--figures", help="comma-separated outputs to write (default: all)")
    ap.add_argument("--smooth-strain", type=float, metavar="DG",
                    help="running mean over DG of strain in every run (runs sampled at different spacings)")
    a = ap.parse_args()
    global FORMAT, WINDOW, SMOOTH_STRAIN
    FORMAT = a.format
    SMOOTH_STRAIN = a.smooth_strain
    WINDOW = tuple(a.window) if a.window else None
    n = a.smooth
    outputs = [
        ("macro", lambda: macro(runs, a.out, n)),                 # Fig 4, 6
        ("coordination", lambda: coordination(runs, a.out, n)),   # Fig 5
        ("branch", lambda: branch(runs, a.out)),                  # Fig 7
        ("orientation", lambda: orientation(runs, a.out)),        # Fig 8
        ("deviators", lambda: deviators(runs, a.out, n)),         # Fig 9
        ("quotients", lambda: quotients(runs, a.out, n)),         # Fig 10
        ("directions", lambda: directions(runs, a.out, n)),       # Fig 11
        ("grains", lambda: grains(runs, a.out)),                  # grains coloured by θ^p
        ("forcechains", lambda: forcechains(runs, a.out)),        # Fig 12
        ("profile", lambda: profile(runs, a.out)),                # Fig 13
        ("rotation", lambda: rotation(runs, a.out, n)),           # Fig 14
        ("rotation_pdf", lambda: rotation_pdf(runs, a.out)),      # Fig 15
        ("table", lambda: table(runs, a.out)),
    ]
    # Outputs drawn from series.csv alone; the others come from histograms, profiles and
    # end states over each run's own window, which --window cannot cut.
    series_only = {"macro", "coordination", "deviators", "quotients", "directions", "rotation", "table"}
    names = [k for k, _ in outputs]
    if a.figures:
        wanted = a.figures.split(",")
        unknown = [w for w in wanted if w not in names]
        if unknown:
            raise SystemExit(f"--figures: unknown {', '.join(unknown)} (known: {', '.join(names)})")
    else:
        wanted = [k for k in names if WINDOW is None or k in series_only]
    if WINDOW is not None and set(wanted) - series_only:
        raise SystemExit(f"--window: {', '.join(sorted(set(wanted) - series_only))} need each run's own window; "
                         f"with --window only {', '.join(k for k in names if k in series_only)}")
    os.makedirs(a.out, exist_ok=True)
    runs = runs_from(a.runs)
    written = [f() for k, f in outputs if k in wanted]
    for w in written:
        if w:
            print("wrote " + w)


if __name__ == "__main__":
    main()

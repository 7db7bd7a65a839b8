#!/usr/bin/env python3
"""Figures of shear runs for the reproduction report (docs/reproduction.md).

Reads the output directories of `polydem shear` (series.csv, profile.csv,
polar_orientation.csv, summary.json; their columns are in the README) and writes
SVG figures:

  OUT/macro.svg       F_s/F_n and void ratio e against shear strain γ
  OUT/directions.svg  θ_F, θ_I, θ_σ (degrees in [0°, 180°)) against γ
  OUT/profile.svg     rotation per unit strain against height y/h (steady window)
  OUT/orientation.svg polar histogram of grain orientations θ^p, initial and steady
  OUT/table.md        the steady-state numbers of summary.json and profile.csv, one row a run

Usage:
  pip install matplotlib numpy
  python3 scripts/plot_runs.py OUT LABEL=RUN_DIR [LABEL=RUN_DIR ...]

Curves are running means over `--smooth` samples (default 25) of the raw series;
nothing else is done to the data.
"""

import argparse
import csv
import json
import os
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


FORMAT = "svg"


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def smooth(x, n):
    if n <= 1 or len(x) < n:
        return x
    return np.convolve(x, np.ones(n) / n, mode="valid")


def runs_from(args):
    runs = []
    for spec in args:
        label, _, path = spec.partition("=")
        if not path:
            raise SystemExit(f"expected LABEL=RUN_DIR, got {spec!r}")
        runs.append((label, path, read_csv(os.path.join(path, "series.csv"))))
    return runs


def macro(runs, out, n):
    fig, (a, b) = plt.subplots(2, 1, figsize=(6, 5.5), sharex=True)
    for label, _, s in runs:
        g = smooth(s["strain"], n)
        a.plot(g, smooth(s["friction"], n), label=label)
        b.plot(g, smooth(s["void_ratio"], n), label=label)
    a.set_ylabel("$F_s/F_n$")
    b.set_ylabel("void ratio $e$")
    b.set_xlabel(r"shear strain $\gamma$")
    a.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "macro." + FORMAT))


def directions(runs, out, n):
    fig, axes = plt.subplots(3, 1, figsize=(6, 7), sharex=True)
    for ax, key, name in zip(axes, ["theta_fabric", "theta_inertia", "theta_stress"], ["F", "I", r"\sigma"]):
        for label, _, s in runs:
            # Angles live on [0°, 180°): average the doubled angle as a unit vector.
            two = np.deg2rad(2.0 * s[key])
            c, si = smooth(np.cos(two), n), smooth(np.sin(two), n)
            ang = np.rad2deg(0.5 * np.arctan2(si, c)) % 180.0
            ax.plot(smooth(s["strain"], n), ang, ".", ms=2, label=label)
        ax.set_ylabel(rf"$\theta_{{{name}}}$ (°)")
        ax.set_ylim(0, 180)
        ax.set_yticks([0, 45, 90, 135, 180])
    axes[0].legend(markerscale=5)
    axes[-1].set_xlabel(r"shear strain $\gamma$")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "directions." + FORMAT))


def profile(runs, out):
    fig, ax = plt.subplots(figsize=(4.5, 5))
    for label, path, _ in runs:
        p = read_csv(os.path.join(path, "profile.csv"))
        with open(os.path.join(path, "summary.json")) as f:
            band = json.load(f).get("shear_band", {})
        line = ax.plot(p["rotation_per_strain"], p["y_rel"], "o-", ms=3, label=f"{label} (band {band.get('width', float('nan')):.2f} h)")
        for edge in ("lower", "upper"):
            if edge in band:
                ax.axhline(band[edge], color=line[0].get_color(), ls=":", lw=0.8)
    ax.set_xlabel(r"mean $|\Delta\theta|/\Delta\gamma$ (rad)")
    ax.set_ylabel("$y/h$")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "profile." + FORMAT))


def orientation(runs, out):
    fig, axes = plt.subplots(1, len(runs), subplot_kw={"projection": "polar"}, figsize=(4 * len(runs), 4))
    axes = np.atleast_1d(axes)
    for ax, (label, path, _) in zip(axes, runs):
        p = read_csv(os.path.join(path, "polar_orientation.csv"))
        mid = np.deg2rad(0.5 * (p["bin_start_deg"] + p["bin_end_deg"]))
        width = np.deg2rad(p["bin_end_deg"] - p["bin_start_deg"])
        for col, name in (("initial_density", "initial"), ("steady_density", "steady")):
            # θ^p is axial: draw each bin at θ and θ + 180°.
            ax.bar(np.concatenate([mid, mid + np.pi]), np.concatenate([p[col], p[col]]), width=np.concatenate([width, width]), alpha=0.5, label=name)
        ax.set_title(label)
        ax.set_yticklabels([])
    axes[0].legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "orientation." + FORMAT))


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
    for label, path, s in runs:
        with open(os.path.join(path, "summary.json")) as f:
            summ = json.load(f)
        st = summ["steady_state"]
        p = read_csv(os.path.join(path, "profile.csv"))
        cells = []
        for name, key in cols:
            if key is not None:
                m, e = st[key]["mean"], st[key]["error"]
                digits = 1 if key.startswith("theta") else 3 if key in ("coordination", "fabric_deviator") else 4
                cells.append(f"{m:.{digits}f} ± {e:.{digits}f}")
            elif name == "window γ":
                with open(os.path.join(path, "config.toml"), "rb") as f:
                    start = tomllib.load(f).get("steady_from", float("nan"))
                cells.append(f"{start:g}–{s['strain'][-1]:.2f}")
            elif name == "fabric anisotropy":
                # (F_1 − F_2)/(F_1 + F_2) of the mean tensor, frame-free.
                fxx, fxy, fyy = (st[k]["mean"] for k in ("fabric_xx", "fabric_xy", "fabric_yy"))
                cells.append(f"{np.hypot(fxx - fyy, 2.0 * fxy) / (fxx + fyy):.3f}")
            elif name == "band (h)":
                cells.append(f"{summ['shear_band']['width']:.2f}")
            elif name == "⟨abs Δθ⟩/Δγ":
                cells.append(f"{np.mean(p['rotation_per_strain']):.3f}")
            elif name == "⟨Δθ⟩/Δγ":
                cells.append(f"{np.mean(p['signed_rotation_per_strain']):.3f}")
            else:
                cells.append(f"{s['mean_rotation'][-1]:.3f}")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    with open(os.path.join(out, "table.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("runs", nargs="+", metavar="LABEL=RUN_DIR")
    ap.add_argument("--smooth", type=int, default=25, help="running-mean window, samples")
    ap.add_argument("--format", default="svg", choices=["svg", "png", "pdf"], help="figure file type")
    a = ap.parse_args()
    global FORMAT
    FORMAT = a.format
    os.makedirs(a.out, exist_ok=True)
    runs = runs_from(a.runs)
    macro(runs, a.out, a.smooth)
    directions(runs, a.out, a.smooth)
    profile(runs, a.out)
    orientation(runs, a.out)
    table(runs, a.out)
    print(f"wrote {a.out}/{{macro,directions,profile,orientation}}.{FORMAT} and table.md")


if __name__ == "__main__":
    main()

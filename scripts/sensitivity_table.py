#!/usr/bin/env python3
"""Markdown table of the sensitivity study (scripts/sensitivity.sh); stdlib only.

Usage: python3 scripts/sensitivity_table.py RUN_DIR [RUN_DIR ...]

Per run directory (one `polydem shear` output): window means ± block errors from
summary.json → steady_state (F_s/F_n = `friction`, e = `void_ratio`, C_m = `coordination`,
θ_σ = `theta_stress`, E_kin = `kinetic_energy`), and the inertial number
I = γ̇ d sqrt(ρ/p) (2-D: ρ areal density kg/m², p N/m):
  * global: γ̇ = v/h with h the window mean of `height` (series.csv);
  * band:   γ̇ = the largest |∂v̄_x/∂y| of the window-mean v_x profile of layers.csv
            (central differences between the layers' mean heights, interior layers only).
Also the peak of F_s/F_n (largest 5-sample running mean, whole run) and σ_xx/σ_yy at the start.
I is given without an error (h varies by 0.9 % over the base run's window).

With `--ref REF_DIR`, a second table: per run, Δ = mean − REF's mean and
r = |Δ|/sqrt(e² + e_ref²) for each quantity; "within errors" means r ≤ 2.
"""
import csv
import json
import math
import os
import sys


def read_config(path):
    """The few scalar keys of config.toml the table needs (flat `key = value` lines)."""
    cfg = {}
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if "=" not in line:
                continue
            k, v = (s.strip() for s in line.split("=", 1))
            try:
                cfg[k] = float(v)
            except ValueError:
                cfg[k] = v.strip('"')
    return cfg


def band_rate(layers_csv, steady_from):
    """Largest |dv_x/dy| (1/s) of the window-mean profile, and the layer's y_rel."""
    sums = {}
    with open(layers_csv) as f:
        for r in csv.DictReader(f):
            if float(r["strain"]) < steady_from:
                continue
            k = int(r["layer"])
            s = sums.setdefault(k, [0.0, 0.0, 0.0, 0])
            s[0] += float(r["y"])
            s[1] += float(r["v_x"])
            s[2] += float(r["y_rel"])
            s[3] += 1
    ks = sorted(sums)
    if len(ks) < 3:
        return float("nan"), float("nan")
    y = [sums[k][0] / sums[k][3] for k in ks]
    v = [sums[k][1] / sums[k][3] for k in ks]
    yr = [sums[k][2] / sums[k][3] for k in ks]
    best = (0.0, float("nan"))
    for i in range(1, len(ks) - 1):
        g = abs((v[i + 1] - v[i - 1]) / (y[i + 1] - y[i - 1]))
        if g > best[0]:
            best = (g, yr[i])
    return best


def window_mean(series_csv, column, steady_from):
    vals = []
    with open(series_csv) as f:
        for r in csv.DictReader(f):
            if float(r["strain"]) >= steady_from:
                vals.append(float(r[column]))
    return sum(vals) / len(vals) if vals else float("nan")


def peak_friction(series_csv, n=5):
    """Largest n-sample running mean of F_s/F_n over the whole run, and its strain."""
    rows = [(float(r["strain"]), float(r["friction"])) for r in csv.DictReader(open(series_csv))]
    best = (float("nan"), float("nan"))
    for i in range(len(rows) - n + 1):
        m = sum(f for _, f in rows[i : i + n]) / n
        if not m <= best[0]:
            best = (m, rows[i + n // 2][0])
    return best


def fmt(me, digits):
    m, e = me["mean"], me["error"]
    return f"{m:.{digits}f} ± {e:.{digits}f}"


def row(run):
    s = json.load(open(os.path.join(run, "summary.json")))
    cfg = read_config(os.path.join(run, "config.toml"))
    ss = s["steady_state"]
    steady_from = cfg["steady_from"]
    h = window_mean(os.path.join(run, "series.csv"), "height", steady_from)
    d, rho, p, v = cfg["diameter"], cfg["density"], cfg["pressure"], cfg["velocity"]
    scale = d * math.sqrt(rho / p)
    i_global = v / h * scale
    g_band, y_band = band_rate(os.path.join(run, "layers.csv"), steady_from)
    i_band = g_band * scale
    f_peak, g_peak = peak_friction(os.path.join(run, "series.csv"))
    return [
        os.path.basename(os.path.normpath(run)),
        f"{s['dt']:.3e}",
        fmt(ss["friction"], 3),
        fmt(ss["void_ratio"], 4),
        fmt(ss["coordination"], 3),
        fmt(ss["theta_stress"], 1),
        fmt(ss["kinetic_energy"], 4),
        f"{i_global:.2e}",
        f"{i_band:.2e} (y/h {y_band:.2f})",
        f"{f_peak:.3f} ({g_peak:.3f})",
        f"{s['start']['stress_ratio']:.3f}",
        f"{s['wall_time']:.0f}",
    ]


QUANTITIES = [("friction", "F_s/F_n", 3), ("void_ratio", "e", 4), ("coordination", "C_m", 3),
              ("theta_stress", "θ_σ", 1), ("kinetic_energy", "E_kin", 4)]


def compare(ref, runs):
    r0 = json.load(open(os.path.join(ref, "summary.json")))["steady_state"]
    name0 = os.path.basename(os.path.normpath(ref))
    head = ["case − " + name0] + [f"Δ{q[1]} (r)" for q in QUANTITIES]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for run in runs:
        if not os.path.exists(os.path.join(run, "summary.json")):
            continue
        ss = json.load(open(os.path.join(run, "summary.json")))["steady_state"]
        cells = [os.path.basename(os.path.normpath(run))]
        for key, _, digits in QUANTITIES:
            a, b = ss[key], r0[key]
            d = a["mean"] - b["mean"]
            r = abs(d) / math.hypot(a["error"], b["error"])
            cells.append(f"{d:+.{digits}f} ({r:.2f}){'' if r <= 2 else ' **'}")
        print("| " + " | ".join(cells) + " |")


def main(runs):
    head = ["case", "Δt (s)", "F_s/F_n", "e", "C_m", "θ_σ (°)", "E_kin (J)", "I global", "I band", "peak F_s/F_n (γ)", "σ_xx/σ_yy start", "wall (s)"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for run in runs:
        if not os.path.exists(os.path.join(run, "summary.json")):
            continue
        print("| " + " | ".join(row(run)) + " |")


if __name__ == "__main__":
    args = sys.argv[1:]
    if len(args) >= 2 and args[0] == "--ref":
        compare(args[1], args[2:])
    else:
        main(args)

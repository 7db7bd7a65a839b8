#!/usr/bin/env python3
"""The numbers of docs/reproduction.md's comparison tables, from run directories.

For each run directory given: F_s/F_n, e and C_m over the steady window (mean ± the
summary's block error, and the means over γ 10–17.5, 17.5–25 and 25–35); the directions of
stress, contact fabric and grain orientation, F_yy − F_xx and I_M/I_m, the same way; the
layer mean and peak of the steady rotation profile (profile.csv); the band of the
time-averaged rotation profile (summary.json → shear_band, shear_band_signed) and of one
unit increment (band_statistics, both estimators); the mean accumulated rotation at the end
(series.csv); the rotation PDF's share within ±π/4 of zero and its highest bin
(rotation_pdf.csv); the tessellation memory at the start and by fifth of the height at the end.

    python3 scripts/compare_runs.py docs/runs/mixed/V docs/runs/v23
"""
import csv
import json
import math
import sys
from pathlib import Path


def series(run):
    with open(run / "series.csv") as f:
        rows = list(csv.DictReader(f))
    return [{k: float(v) for k, v in r.items()} for r in rows]


def thirds(rows, key):
    """Means over γ 10–17.5, 17.5–25 and 25–35, the thirds of docs/reproduction.md."""
    edges = [10.0, 17.5, 25.0, 35.0]
    out = []
    for a, b in zip(edges, edges[1:]):
        vals = [r[key] for r in rows if a <= r["strain"] <= b]
        out.append(sum(vals) / len(vals) if vals else float("nan"))
    return out


def pdf(run):
    with open(run / "rotation_pdf.csv") as f:
        bins = [(float(r["bin_start_rad"]), float(r["bin_end_rad"]), float(r["density"])) for r in csv.DictReader(f)]
    mass = lambda a, b, d: (b - a) * d
    total = sum(mass(*x) for x in bins)
    near = sum(mass(a, b, d) * max(0.0, min(b, math.pi / 4) - max(a, -math.pi / 4)) / (b - a) for a, b, d in bins)
    top = max(bins, key=lambda x: x[2])
    return near / total, (top[0], top[1])


def profile_mean(run):
    with open(run / "profile.csv") as f:
        v = [float(r["rotation_per_strain"]) for r in csv.DictReader(f)]
    return sum(v) / len(v), max(v)


def report(run):
    s = json.loads((run / "summary.json").read_text())
    ss = s["steady_state"]
    window = s.get("steady_state_window", "")
    rows = series(run)
    print(f"## {run}  ({s['ending']}, γ_end {rows[-1]['strain']:.3f}, {window})")
    for key, name in [("friction", "F_s/F_n"), ("void_ratio", "e"), ("coordination", "C_m")]:
        m = ss[key]
        t = ", ".join(f"{x:.3f}" for x in thirds(rows, key))
        print(f"{name}: {m['mean']:.3f} ± {m['error']:.3f} (thirds {t})")
    for key in ["theta_stress", "theta_fabric", "theta_inertia"]:
        if key in ss:
            t = ", ".join(f"{x:.1f}" for x in thirds(rows, key))
            print(f"{key}: {ss[key]['mean']:.1f} ± {ss[key]['error']:.1f}° (thirds {t})")
    for key, name in [("fabric_deviator", "F_yy − F_xx"), ("inertia_principal_quotient", "I_M/I_m")]:
        t = ", ".join(f"{x:.3f}" for x in thirds(rows, key))
        print(f"{name}: {ss[key]['mean']:.3f} ± {ss[key]['error']:.3f} (thirds {t})")
    layers = profile_mean(run)
    print(f"rotation profile (|Δθ|/Δγ over the layers): mean {layers[0]:.3f}, peak {layers[1]:.3f}")
    b, g = s["shear_band"], s["shear_band_signed"]
    print(f"band (time-averaged |Δθ|): {b['width']:.3f} h at {b['lower']:.2f}–{b['upper']:.2f} h; signed {g['width']:.3f} h")
    for est, st in s.get("band_statistics", {}).items():
        if isinstance(st, dict) and "width_mean" in st:
            print(
                f"band of one increment ({est}, {st['increments']}): {st['width_mean']:.2f} ± {st['width_sd']:.2f} h, "
                f"centre {st['centre_mean']:.2f} h, SD {st['centre_sd']:.2f} h"
            )
    print(f"mean accumulated rotation at the end: {rows[-1]['mean_rotation']:.1f} rad")
    near, top = pdf(run)
    print(f"rotation PDF: {100 * near:.0f} % within ±π/4 of 0; highest bin {top[0]:.1f}–{top[1]:.1f} rad")
    start = s.get("start", {}).get("tessellation_memory")
    fifth = s.get("end", {}).get("tessellation_memory_by_fifth")
    if start is not None:
        print(f"tessellation memory at the start: {start:.3f}")
    if fifth:
        print("tessellation memory by fifth of h, end: " + ", ".join(f"{x:.2f}" for x in fifth))
    print()


if __name__ == "__main__":
    for arg in sys.argv[1:]:
        report(Path(arg))

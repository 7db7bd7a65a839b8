#!/usr/bin/env python3
"""Void ratio of a polydem packing file in horizontal strips, bottom to top.

Usage: python3 scripts/packing_profile.py PACKING.json [--strips N] [--margin D]

The grains' vertical extent less `--margin` mean diameters at each end (default 1.5, to
leave out the loose rows at the compression walls) is cut into N strips (default 10). Each
grain polygon is clipped exactly to each strip; e = strip area / clipped grain area - 1,
with the strip's width the grains' horizontal extent (so the side walls' loose columns are
in it: compare strips with one another, not with the packing's e). Used in
docs/reproduction.md (*Where the band sits*) to ask whether a shear band's height is
written in the packing's density profile.
"""
import argparse
import json


def clip(poly, y0, keep_above):
    """The part of a convex polygon above (or below) the line y = y0."""
    out = []
    for i, p in enumerate(poly):
        q = poly[(i + 1) % len(poly)]
        p_in = p[1] >= y0 if keep_above else p[1] <= y0
        q_in = q[1] >= y0 if keep_above else q[1] <= y0
        if p_in:
            out.append(p)
        if p_in != q_in:
            t = (y0 - p[1]) / (q[1] - p[1])
            out.append([p[0] + t * (q[0] - p[0]), y0])
    return out


def area(v):
    if len(v) < 3:
        return 0.0
    return 0.5 * sum(v[i][0] * v[(i + 1) % len(v)][1] - v[(i + 1) % len(v)][0] * v[i][1] for i in range(len(v)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("packing")
    ap.add_argument("--strips", type=int, default=10)
    ap.add_argument("--margin", type=float, default=1.5, help="mean diameters left out at each end")
    a = ap.parse_args()
    with open(a.packing) as f:
        p = json.load(f)
    d = p["mean_diameter"]
    xs = [x for g in p["grains"] for x, _ in g["vertices"]]
    ys = [y for g in p["grains"] for _, y in g["vertices"]]
    lo, hi = min(ys) + a.margin * d, max(ys) - a.margin * d
    h = (hi - lo) / a.strips
    solid = [0.0] * a.strips
    for g in p["grains"]:
        for k in range(a.strips):
            solid[k] += area(clip(clip(g["vertices"], lo + k * h, True), lo + (k + 1) * h, False))
    width = max(xs) - min(xs)
    print("strip,y_lower_rel,y_upper_rel,void_ratio")
    for k, s in enumerate(solid):
        print(f"{k},{k / a.strips:.3f},{(k + 1) / a.strips:.3f},{width * h / s - 1:.4f}")


if __name__ == "__main__":
    main()

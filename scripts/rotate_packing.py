#!/usr/bin/env python3
"""Turn a polydem packing file by 180° about the centre of its box.

Usage: python3 scripts/rotate_packing.py IN.json OUT.json

Every vertex (x, y) becomes (W - x, H - y) in the box [0, W] x [0, H] (m), every centroid
velocity changes sign, angular velocities and the rotation since generation stay as they
are (a half turn of the whole packing turns no grain relative to the others). A proper
rotation keeps the vertices counter-clockwise, so the result is the same packing seen
upside down: what was at the bottom of the box is at the top. Used to tell whether a shear
band sits where it does because of the packing (it turns with it) or because of the cell
(it stays), see docs/reproduction.md, finding 8.
"""
import json
import sys


def rotate(packing):
    w = packing["box"]["width"]
    h = packing["box"]["height"]
    for g in packing["grains"]:
        g["vertices"] = [[w - x, h - y] for x, y in g["vertices"]]
        if g.get("velocity") is not None:
            g["velocity"] = [-g["velocity"][0], -g["velocity"][1]]
        if g.get("wall") in ("top", "bottom"):
            g["wall"] = "bottom" if g["wall"] == "top" else "top"
    return packing


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        packing = json.load(f)
    with open(sys.argv[2], "w") as f:
        json.dump(rotate(packing), f)


if __name__ == "__main__":
    main()

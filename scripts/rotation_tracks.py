#!/usr/bin/env python3
"""The rotation test of finding 9 (docs/reproduction.md): how single elongated grains turn.

Reads RUN/tracks.csv (`polydem shear --from … --track N`: the long axis and accumulated angle
of N grains at every sample) and the run's mean orientation θ_I (series.csv `theta_inertia`,
axial mean over the run). For the grains that turn by more than π/2 over the run (the flowing
ones), it reports:

* the share of the time their long axis lies within ±W of θ_I (W = 22.5°: a uniform turning
  would give 2W/180° = 0.25), and the durations of those dwells (in strain);
* between two dwells, the net rotation (rad): near ±π for "rotation every half turn";
* the rotation per sample interval |Δθ|: its quantiles, and the share of the total rotation
  done in the intervals above the 90th percentile (a grain that flips spends little time
  turning).

    python3 scripts/rotation_tracks.py docs/runs/v23-tracks [W_deg] [theta_ref_deg]

(theta_ref_deg replaces the run's θ_I, e.g. the flowing layers' 157° of V).

prints a Markdown table and writes RUN/rotation_tracks_<θ_I>.md.
"""
import csv
import math
import os
import statistics
import sys
from collections import defaultdict


def axial_mean_deg(values):
    c = sum(math.cos(math.radians(2 * v)) for v in values)
    s = sum(math.sin(math.radians(2 * v)) for v in values)
    return (math.degrees(math.atan2(s, c)) / 2) % 180


def main():
    run = sys.argv[1]
    w = float(sys.argv[2]) if len(sys.argv) > 2 else 22.5
    series = list(csv.DictReader(open(os.path.join(run, "series.csv"))))
    theta_i = axial_mean_deg([float(r["theta_inertia"]) for r in series])
    if len(sys.argv) > 3:
        theta_i = float(sys.argv[3])
    tracks = defaultdict(list)
    for r in csv.DictReader(open(os.path.join(run, "tracks.csv"))):
        tracks[int(r["id"])].append((float(r["strain"]), float(r["angle"]), float(r["long_axis"])))
    dgamma = None
    near_time = total_time = 0
    dwells, between, steps_abs = [], [], []
    flowing = 0
    for rows in tracks.values():
        rows.sort()
        if abs(rows[-1][1] - rows[0][1]) <= math.pi / 2:
            continue
        flowing += 1
        dgamma = rows[1][0] - rows[0][0]
        near = [abs(((a - theta_i + 90) % 180) - 90) <= w for _, _, a in rows]
        near_time += sum(near)
        total_time += len(near)
        steps_abs += [abs(rows[k + 1][1] - rows[k][1]) for k in range(len(rows) - 1)]
        # dwell episodes: runs of consecutive samples near θ_I
        k = 0
        last_end_angle = None
        while k < len(rows):
            if near[k]:
                j = k
                while j + 1 < len(rows) and near[j + 1]:
                    j += 1
                dwells.append((j - k + 1) * dgamma)
                if last_end_angle is not None:
                    between.append(rows[k][1] - last_end_angle)
                last_end_angle = rows[j][1]
                k = j + 1
            else:
                k += 1
    steps_abs.sort()
    q = lambda p: steps_abs[min(len(steps_abs) - 1, int(p * len(steps_abs)))]
    p90 = q(0.9)
    share_fast = sum(x for x in steps_abs if x > p90) / sum(steps_abs)
    half_turns = [b / math.pi for b in between]
    near_pi = sum(1 for h in half_turns if 0.75 <= abs(h) <= 1.25) / max(1, len(half_turns))
    near_zero = sum(1 for h in half_turns if abs(h) < 0.25) / max(1, len(half_turns))
    lines = [
        f"| quantity | value |",
        f"|---|---|",
        f"| grains tracked / turning by more than π/2 | {len(tracks)} / {flowing} |",
        f"| reference direction θ_I | {theta_i:.1f}° |",
        f"| sample interval Δγ | {dgamma:.4f} |",
        f"| share of time within ±{w}° of θ_I (uniform turning: {2 * w / 180:.2f}) | {near_time / total_time:.3f} |",
        f"| dwells: number, median and 90th percentile duration (strain) | {len(dwells)}, "
        f"{statistics.median(dwells):.3f}, {sorted(dwells)[int(0.9 * len(dwells))]:.3f} |",
        f"| net rotation between successive dwells: within 0.25 π of ±π / of 0 | {near_pi:.3f} / {near_zero:.3f} "
        f"(n = {len(half_turns)}) |",
        f"| \\|Δθ\\| per interval: median, 90th, 99th percentile (rad) | {q(0.5):.4f}, {p90:.4f}, {q(0.99):.4f} |",
        f"| share of all rotation done in the intervals above the 90th percentile | {share_fast:.3f} |",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    open(os.path.join(run, f"rotation_tracks_{theta_i:.0f}.md"), "w").write(text)


if __name__ == "__main__":
    main()

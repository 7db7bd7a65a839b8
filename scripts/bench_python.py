#!/usr/bin/env python3
"""The Python package's overhead against the CLI, side by side on the shipped packing.

Runs the README's main job (the 1500-grain iso packing, γ = 0.05, two threads) in turns: the
CLI (`polydem shear`), `polydem.Shear(...).run()` with no callback, and with a callback every
100 steps that reads the view's step and the measurements. Each run's shear-phase rate is
summary.json's `particle_steps_per_second`; the table gives the medians and the ratios.

    python3 scripts/bench_python.py [--binary PATH] [--repeats 5]
"""

import argparse
import json
import statistics
import subprocess
import tempfile
from pathlib import Path

import polydem

ROOT = Path(__file__).resolve().parent.parent
PACKING = ROOT / "data" / "packing-iso-1500-s1.json"


def rate(out: Path) -> float:
    return json.loads((out / "summary.json").read_text())["particle_steps_per_second"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--binary", default=str(ROOT / "target" / "release" / "polydem"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--strain", type=float, default=0.05)
    a = ap.parse_args()
    rates = {"cli": [], "python": [], "python, callback every 100 steps": []}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.repeats):
            out = Path(tmp) / f"cli{r}"
            subprocess.run([a.binary, "shear", "--packing", str(PACKING), "--strain", str(a.strain),
                            "--out", str(out), "--quiet"], check=True, capture_output=True)
            rates["cli"].append(rate(out))
            out = Path(tmp) / f"py{r}"
            with polydem.Shear(out, packing=PACKING, strain=a.strain) as sim:
                sim.run()
            rates["python"].append(rate(out))
            out = Path(tmp) / f"cb{r}"
            seen = []
            with polydem.Shear(out, packing=PACKING, strain=a.strain) as sim:
                sim.every(100, lambda v: seen.append((v.step, v.measurements().get("friction"))))
                sim.run()
            rates["python, callback every 100 steps"].append(rate(out))
    base = statistics.median(rates["cli"])
    print(f"{'':36} {'median M p-s/s':>15} {'vs CLI':>8}   runs")
    for k, v in rates.items():
        m = statistics.median(v)
        print(f"{k:36} {m / 1e6:15.3f} {m / base:8.3f}   " + " ".join(f"{x / 1e6:.2f}" for x in v))


if __name__ == "__main__":
    main()

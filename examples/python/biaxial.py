#!/usr/bin/env python3
"""The biaxial test of examples/biaxial.rs in Python: the packing between four smooth walls,
the sides a stress servo at p, the ends a servo too while the packing consolidates, then
moving in at a constant axial strain rate to 10 % axial strain; the series (ε_a, ε_v,
σ_1, σ_3, q, the wall pressures) every 200 steps into a CSV file.

    python3 examples/python/biaxial.py [PACKING] [OUT.csv]
"""

import sys

import pandas as pd

import polydem


def biaxial(packing, csv, p=1.6e5, rate=8.0, end=0.10):
    d, n = packing.mean_diameter, len(packing)
    servo = polydem.stress(p, relax_speed=5.0)
    box = polydem.WallBox(packing, sides=servo, ends=servo, thickness=0.5 * d, overhang=0.3 * packing.width)
    rows = []

    def record(v):
        m = v.measure()
        rows.append(dict(step=m["step"], eps_a=m["strain_y"], eps_v=m["volumetric_strain"], sigma_1=m["stress_yy"],
                         sigma_3=m["stress_xx"], q=m["stress_yy"] - m["stress_xx"],
                         p_sides=0.5 * sum(m["pressures"][:2]), p_ends=0.5 * sum(m["pressures"][2:])))

    box.every(200, record)
    at_rest = lambda v: max(abs(q / p - 1) for q in v.state()["pressures"]) < 0.01 and v.kinetic_energy() < 1e-6 * n * p * d * d
    consolidated = box.run_until(at_rest, check_every=1000, max_steps=200_000, name="consolidate")
    box.drive("ends", polydem.velocity(0.5 * rate * box.state()["height"]))
    compressed = box.run_until(lambda v: v.measure()["strain_y"] >= end, check_every=200, name="compress")
    pd.DataFrame(rows).to_csv(csv, index=False)
    return consolidated, compressed


if __name__ == "__main__":
    packing = polydem.Packing.read(sys.argv[1] if len(sys.argv) > 1 else "data/packing-iso-1500-s1.json")
    csv = sys.argv[2] if len(sys.argv) > 2 else "out/biaxial-py.csv"
    print("consolidation {}, compression {}: the series is in {}".format(*biaxial(packing, csv), csv))

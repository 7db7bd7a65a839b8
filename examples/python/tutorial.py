#!/usr/bin/env python3
"""Shear a small cell from Python and plot F_s/F_n and the rotation profile.

    pip install ./python matplotlib      # once, from the repository root
    python3 examples/python/tutorial.py [OUT]

A 392-grain sample is generated (30 × 15 mean diameters, seed 3), sheared to γ = 0.5 at the
paper's defaults (v = 0.4 m/s, p = 1.6e5 N/m, μ = 0.5), with a callback every 500 steps that
watches F_s/F_n; the run's files are then read back as DataFrames and plotted into OUT
(default out/tutorial).
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import polydem  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/tutorial")
out.mkdir(parents=True, exist_ok=True)

# 1. A sample: `polydem generate`'s options as keywords.
packing = polydem.generate(particles=392, width=30, height=15, seed=3)
packing.write(out / "packing.json")
print(f"{packing}; tessellation memory {packing.preparation['tessellation_memory']:.2f}")

# 2. The shear cell of `polydem shear`, its keys as keywords; profile_increment 0.1 so that a
#    short run has rotation increments.
sim = polydem.Shear(out / "run", packing=out / "packing.json", strain=0.5, steady_from=0.2,
                    profile_increment=0.1, overwrite=True)
watch = []
sim.every(500, lambda view: watch.append((view.strain, view.measurements().get("friction"))))
sim.run(strain=0.1)                                   # pause: the state is readable
g = sim.grains()
print(f"γ = {sim.strain:.3f}: {len(g['id'])} grains, {len(sim.contacts()['id_i'])} contacts, "
      f"top wall at {sim.walls()['top']['velocity'][0]:+.2f} m/s")
end = sim.run()                                       # on to γ = 0.5
print(f"{end['ending']} at γ = {end['strain']:.3f} after {end['step']} shear steps; "
      f"{len(watch)} callbacks")
sim.close()

# 3. The run read back: DataFrames with units, statistics as summary.json's.
run = polydem.load_run(out / "run")
f = run.steady_state()["friction"]
print(f"steady F_s/F_n = {f['mean']:.3f} ± {f['error']:.3f} over {f['samples']} samples "
      f"(summary.json: {run.summary['steady_state']['friction']['mean']:.3f})")

fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.5))
s = run.series
a.plot(s["strain"], s["friction"], lw=0.8)
a.set(xlabel="shear strain γ", ylabel="F_s/F_n", title="friction coefficient")
p = run.profile
b.plot(p["rotation_per_strain"], p["y_rel"], "o-")
b.set(xlabel="⟨|Δθ|⟩/Δγ (rad)", ylabel="y/h", title="rotation profile")
fig.tight_layout()
fig.savefig(out / "tutorial.png", dpi=120)
print(f"wrote {out / 'tutorial.png'}")

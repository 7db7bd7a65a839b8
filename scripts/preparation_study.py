#!/usr/bin/env python3
"""The preparation study of docs/validation.md (§ "Packings that forget their tessellation").

300-grain cells (20 x 15 d, seed 1 unless --seeds), one protocol per row: the spread factor f,
random turns (isoR), and the agitation stage (rms displacement of a frictionless gas, in d).
For each: `polydem generate` (tessellation memory and e at the end of the compression, from
the packing's `preparation` record), then `polydem shear --packing ... --strain 0.02` (the
same at the start of shear, from summary.json `start`). Two runs at a time, one thread each.

    python3 scripts/preparation_study.py target/release/polydem docs/runs/preparation

writes OUT/table.csv and OUT/table.md (the run directories go to OUT/runs/, not committed; a
run whose directory is complete is read back, not run again). Seed 1 of every protocol, and
seeds 2 and 3 of the chosen one. The orientation order is |<exp(2i φ)>| of the grains' long
axes in the compressed packing.
"""
import concurrent.futures as cf
import json
import os
import subprocess
import sys
import time

# (orientation, λ, spread f (None: the default), agitation (d), rotations held in the approach)
PROTOCOLS = []
for o, lam in (("iso", 1.0), ("V", 2.3)):
    for f in (1.2, 1.5, 2.0, 3.0, 5.0):
        PROTOCOLS.append((o, lam, f, 0.0, False))
for f in (None, 3.0, 5.0):
    PROTOCOLS.append(("isoR", 1.0, f, 0.0, False))
for o, lam in (("iso", 1.0), ("V", 2.3)):
    for d in (1.0, 2.0, 3.0, 4.0):
        PROTOCOLS.append((o, lam, 1.2, d, False))
    for d in (3.0, 6.0):
        PROTOCOLS.append((o, lam, 2.0, d, False))
# The protocol chosen (docs/validation.md): spread 2, agitation 6 d, rotations held.
CHOSEN = [("iso", 1.0, 2.0, 6.0, True), ("V", 2.3, 2.0, 6.0, True)]
PROTOCOLS += CHOSEN


def name(o, lam, f, d, hold, seed):
    return f"{o}_f{f if f else 'auto'}_a{d:g}{'_hold' if hold else ''}_s{seed}"


def nematic(path):
    """Nematic order |<exp(2i phi)>| of the grains' long axes (second moments of area)."""
    import cmath
    total = 0
    grains = json.load(open(path))["grains"]
    for g in grains:
        v = g["vertices"]
        n = len(v)
        a = cx = cy = 0.0
        for i in range(n):
            (x0, y0), (x1, y1) = v[i], v[(i + 1) % n]
            c = x0 * y1 - x1 * y0
            a += c
            cx += (x0 + x1) * c
            cy += (y0 + y1) * c
        cx, cy = cx / (3 * a), cy / (3 * a)
        ixx = iyy = ixy = 0.0
        for i in range(n):
            (x0, y0), (x1, y1) = (v[i][0] - cx, v[i][1] - cy), (v[(i + 1) % n][0] - cx, v[(i + 1) % n][1] - cy)
            c = x0 * y1 - x1 * y0
            ixx += (x0 * x0 + x0 * x1 + x1 * x1) * c
            iyy += (y0 * y0 + y0 * y1 + y1 * y1) * c
            ixy += (x0 * y1 + 2 * x0 * y0 + 2 * x1 * y1 + x1 * y0) * c
        total += cmath.exp(1j * cmath.phase(complex(ixx - iyy, ixy)))
    return abs(total) / len(grains)


def one(binary, out, proto, seed):
    o, lam, f, d, hold = proto
    run = os.path.join(out, "runs", name(o, lam, f, d, hold, seed))
    os.makedirs(run, exist_ok=True)
    packing = os.path.join(run, "packing.json")
    cmd = [binary, "generate", "--particles", "300", "--width", "20", "--height", "15", "--seed", str(seed),
           "--orientation", o, "--aspect", str(lam), "--threads", "1", "--quiet", "--out", packing]
    if f is not None:
        cmd += ["--spread", str(f)]
    if d > 0:
        cmd += ["--agitation", str(d)]
    if hold:
        cmd += ["--hold-rotations"]
    summary = os.path.join(run, "shear", "summary.json")
    t_gen = float("nan")
    if not os.path.exists(summary):  # done runs are read back, not run again
        t0 = time.time()
        gen = subprocess.run(cmd, capture_output=True, text=True)
        if gen.returncode != 0:
            return dict(protocol=proto, seed=seed, error=gen.stderr.strip())
        t_gen = time.time() - t0
        with open(os.path.join(run, "generate_seconds"), "w") as f:
            f.write(f"{t_gen:.1f}\n")
        shear = subprocess.run([binary, "shear", "--packing", packing, "--strain", "0.02", "--threads", "1",
                                "--out", os.path.join(run, "shear")], capture_output=True, text=True)
        if shear.returncode != 0:
            return dict(protocol=proto, seed=seed, error=shear.stderr.strip())
    else:
        t_gen = float(open(os.path.join(run, "generate_seconds")).read())
    prep = json.load(open(packing))["preparation"]
    start = json.load(open(os.path.join(run, "shear", "summary.json")))["start"]
    return dict(protocol=proto, seed=seed, spread=prep["spread"], agitation_steps=prep.get("agitation_steps", 0),
                steps=prep["steps"], e_end=prep["void_ratio"], memory_end=prep["tessellation_memory"],
                e_start=start["void_ratio"], memory_start=start["tessellation_memory"], seconds=t_gen,
                order=nematic(packing))


def main():
    binary, out = sys.argv[1], sys.argv[2]
    jobs = [(p, 1) for p in PROTOCOLS] + [(p, s) for p in CHOSEN for s in (2, 3)]
    with cf.ThreadPoolExecutor(2) as pool:
        rows = list(pool.map(lambda j: one(binary, out, *j), jobs))
    with open(os.path.join(out, "table.csv"), "w") as f:
        f.write("orientation,aspect,spread,agitation_d,hold_rotations,seed,agitation_steps,compression_steps,"
                "e_compressed,memory_compressed,e_start,memory_start,orientation_order,generate_seconds\n")
        for r in rows:
            o, lam, _, d, hold = r["protocol"]
            if "error" in r:
                f.write(f"{o},{lam},,{d},{hold},{r['seed']},,,,,,,,error: {r['error'].splitlines()[-1]}\n")
                continue
            f.write(f"{o},{lam},{r['spread']:.4f},{d},{hold},{r['seed']},{r['agitation_steps']},{r['steps']},"
                    f"{r['e_end']:.5f},{r['memory_end']:.4f},{r['e_start']:.5f},{r['memory_start']:.4f},"
                    f"{r['order']:.3f},{r['seconds']:.1f}\n")
    with open(os.path.join(out, "table.md"), "w") as f:
        f.write("| grains | spread f | agitation (d) | rotations held | seed | gas steps | compression steps | "
                "e compressed | memory compressed | e start of shear | memory start of shear | orientation order | "
                "generate (s, one thread) |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            o, lam, _, d, hold = r["protocol"]
            g = o if lam == 1.0 else f"{o} λ={lam}"
            h = "yes" if hold else ""
            if "error" in r:
                f.write(f"| {g} | | {d:g} | {h} | {r['seed']} | error: {r['error'].splitlines()[-1]} ||||||||\n")
                continue
            f.write(f"| {g} | {r['spread']:.2f} | {d:g} | {h} | {r['seed']} | {r['agitation_steps']} | {r['steps']} | "
                    f"{r['e_end']:.4f} | {r['memory_end']:.3f} | {r['e_start']:.4f} | {r['memory_start']:.3f} | "
                    f"{r['order']:.3f} | {r['seconds']:.0f} |\n")


if __name__ == "__main__":
    main()

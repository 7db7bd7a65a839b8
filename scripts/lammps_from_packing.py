#!/usr/bin/env python3
"""Convert a polydem packing (JSON) into a LAMMPS body rounded/polygon shear cell.

Used by scripts/bench_lammps.sh; Python 3 standard library only.

    python3 scripts/lammps_from_packing.py data/packing-iso-1500-s1.json --out DIR [--steps N] [--dt S]

Writes DIR/data.packing (atom_style body rounded/polygon), DIR/in.bench (the LAMMPS input)
and DIR/params.json (what was matched, in SI and in LAMMPS units), and prints a summary.

Geometry. Each grain is the packing's polygon (its vertices are in the lab frame; the
centroid becomes the LAMMPS atom position and the vertices are given relative to it). A
LAMMPS rounded polygon is its core polygon swept by a disk of radius r, so the core is the
polygon offset inward by r (clipped by each edge's half-plane moved in by r), and the
rounded grain is the original polygon with rounded corners. Core edges shorter than
`--merge` d are merged: LAMMPS decides on which side of an edge a vertex projects with an
absolute tolerance of 1e-3 length units and fails on edges shorter than that in x and y.
Mass and moment of inertia are the original polygon's (density read from the packing), so
both codes move the same masses.

Cell (as polydem's shear cell, src/shear/setup.rs): periodic in x with the packing's box
width (the compression box's left and right faces joined); grains reaching within one mean
diameter of the lowest (highest) vertex form the bottom (top) wall; the walls translate
rigidly at +v/2 (bottom) and -v/2 (top) without rotating (fix move), both fixed in y
(polydem's top wall carries F_n = pL instead); the other grains are integrated by fix
nve/body with fix viscous for the background damping.

Units. LAMMPS `units lj` with length unit d (mean diameter), mass unit rho d^2 and time unit
sqrt(rho d^2 / k_n): this keeps the grain size near 1, which the pair style's absolute
tolerances (1e-3) assume; the equations are the same as in SI.

Parameters (pair_style body/rounded/polygon c_n c_t mu delta_ua cutoff; pair_coeff k_n k_na):
- k_n(LAMMPS) = k_n/2: LAMMPS applies k_n x depth at each vertex-edge contact, and a contact
  of two grains has two of them (one vertex of each grain inside the other's edge: a face
  contact) or one of depth h (a corner into an edge); polydem's k_n a/|S| gives k_n x mean
  depth for a face and k_n h/2 for a corner, so k_n/2 matches both.
- c_n = m_eff nu_n / 2 and c_t = m_eff nu_t / 2 with m_eff = m_mean/2 (LAMMPS takes one
  constant, not per pair; two sub-contacts per contact, as above).
- mu = 0: in this LAMMPS version (29 Sep 2021 - Update 2, Debian 12) mu only adds mu x the elastic force along
  the normal ("no frictional history ... gross sliding" in its documentation; measured: the
  normal force of a static face contact grows by 1 + mu), so a nonzero mu would stiffen the
  contact, not add Coulomb friction. The tangential force is the viscous c_t v_t alone.
- delta_ua = 1e6 (j_a = 1: no scaling of the force with the contact length); cutoff 0
  (no cohesion, k_na = 0).
- fix viscous gamma = nu_b m_mean (force only; polydem also damps rotation).
- time step = polydem's (t_c/50 of the lightest free grain, as src/simulation.rs), or --dt.
"""

import argparse
import json
import math
import os
import statistics
import sys


def signed_area(poly):
    s = 0.0
    n = len(poly)
    for i in range(n):
        x0, y0 = poly[i]
        x1, y1 = poly[(i + 1) % n]
        s += x0 * y1 - x1 * y0
    return 0.5 * s


def mass_props(poly):
    """Area, centroid, and the second moments about the centroid (Ixx=int y^2, Iyy=int x^2, Pxy=int xy)."""
    a = 0.0
    cx = cy = 0.0
    n = len(poly)
    # centroid
    for i in range(n):
        x0, y0 = poly[i]
        x1, y1 = poly[(i + 1) % n]
        c = x0 * y1 - x1 * y0
        a += c
        cx += (x0 + x1) * c
        cy += (y0 + y1) * c
    a *= 0.5
    cx /= 6.0 * a
    cy /= 6.0 * a
    ixx = iyy = pxy = 0.0
    for i in range(n):
        x0, y0 = poly[i][0] - cx, poly[i][1] - cy
        x1, y1 = poly[(i + 1) % n][0] - cx, poly[(i + 1) % n][1] - cy
        c = x0 * y1 - x1 * y0
        ixx += (y0 * y0 + y0 * y1 + y1 * y1) * c
        iyy += (x0 * x0 + x0 * x1 + x1 * x1) * c
        pxy += (x0 * y1 + 2 * x0 * y0 + 2 * x1 * y1 + x1 * y0) * c
    return a, (cx, cy), ixx / 12.0, iyy / 12.0, pxy / 24.0


def clip(poly, px, py, nx, ny, off):
    """Keep the part of poly with (p - P).n >= off (Sutherland-Hodgman, one half-plane)."""
    out = []
    n = len(poly)
    for i in range(n):
        a = poly[i]
        b = poly[(i + 1) % n]
        da = (a[0] - px) * nx + (a[1] - py) * ny - off
        db = (b[0] - px) * nx + (b[1] - py) * ny - off
        if da >= 0:
            out.append(a)
        if (da >= 0) != (db >= 0):
            t = da / (da - db)
            out.append((a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])))
    return out


def core(poly, r, merge):
    """Inward offset by r of a CCW convex polygon; vertices closer than `merge` merged."""
    c = list(poly)
    n = len(poly)
    for i in range(n):
        (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % n]
        ex, ey = x1 - x0, y1 - y0
        ln = math.hypot(ex, ey)
        if ln == 0.0:
            continue
        c = clip(c, x0, y0, -ey / ln, ex / ln, r)
        if len(c) < 3:
            raise SystemExit("rounding radius too large for a grain")
    kept = []
    for p in c:
        if not kept or math.dist(p, kept[-1]) >= merge:
            kept.append(p)
    while len(kept) > 3 and math.dist(kept[0], kept[-1]) < merge:
        kept.pop()
    if len(kept) < 3:
        raise SystemExit("a grain's core has fewer than 3 vertices after merging")
    return kept


def vertex_depth(p, poly):
    """Depth of point p inside the CCW convex polygon (0 if outside)."""
    depth = math.inf
    n = len(poly)
    for i in range(n):
        (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % n]
        ex, ey = x1 - x0, y1 - y0
        ln = math.hypot(ex, ey)
        d = ((p[0] - x0) * -ey + (p[1] - y0) * ex) / ln  # >0 inside
        if d <= 0:
            return 0.0
        depth = min(depth, d)
    return depth


def max_overlap(polys, centres, radii, width):
    """Largest vertex depth of one grain into another (periodic in x), for the skin check."""
    reach = 2.0 * max(radii)
    items = [(i, 0.0) for i in range(len(polys))]
    items += [(i, width) for i, c in enumerate(centres) if c[0] < reach]
    items += [(i, -width) for i, c in enumerate(centres) if c[0] > width - reach]
    grid = {}
    for i, s in items:
        cx, cy = centres[i][0] + s, centres[i][1]
        grid.setdefault((math.floor(cx / reach), math.floor(cy / reach)), []).append((i, s))
    worst = 0.0
    for i, (cx, cy) in enumerate(centres):
        gx, gy = math.floor(cx / reach), math.floor(cy / reach)
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for j, s in grid.get((gx + dx, gy + dy), ()):
                    if j == i:
                        continue
                    if (centres[j][0] + s - cx) ** 2 + (centres[j][1] - cy) ** 2 > (radii[i] + radii[j]) ** 2:
                        continue
                    other = [(x + s, y) for x, y in polys[j]]
                    for p in polys[i]:
                        worst = max(worst, vertex_depth(p, other))
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("packing")
    ap.add_argument("--out", required=True)
    ap.add_argument("--rounding", type=float, default=0.02, help="rounding radius r, in mean diameters [0.02]")
    ap.add_argument("--merge", type=float, default=0.005, help="merge core vertices closer than this, in d [0.005]")
    ap.add_argument("--skin", type=float, default=0.1, help="neighbour-list skin, in d [0.1]")
    ap.add_argument("--steps", type=int, default=3000, help="steps of the timed run [3000]")
    ap.add_argument("--dt", type=float, default=None, help="time step, s [polydem's: t_c/50 of the lightest free grain]")
    ap.add_argument("--velocity", type=float, default=0.4, help="relative wall velocity v, m/s [0.4]")
    ap.add_argument("--wall-layer", type=float, default=1.0, help="wall layer thickness, in d [1]")
    ap.add_argument("--background-damping", type=float, default=12.0, help="nu_b, 1/s [12]")
    a = ap.parse_args()

    pk = json.load(open(a.packing))
    if pk.get("format") != "polydem-packing":
        raise SystemExit(f"{a.packing}: not a polydem packing")
    mat = pk["material"]
    rho = pk["density"]
    d = pk["mean_diameter"]
    width = pk["box"]["width"]
    k_n = mat["normal_stiffness"]
    nu_n = mat["normal_damping"]
    nu_t = mat["tangential_damping"]
    nu_b = a.background_damping

    polys, masses, inertias, centres, ptensors = [], [], [], [], []
    for g in pk["grains"]:
        p = [tuple(v) for v in g["vertices"]]
        if signed_area(p) < 0:
            p.reverse()
        area, c, ixx, iyy, pxy = mass_props(p)
        polys.append(p)
        centres.append(c)
        masses.append(rho * area)
        ptensors.append((rho * ixx, rho * iyy, rho * pxy))
    n = len(polys)
    radii = [max(math.dist(v, c) for v in p) for p, c in zip(polys, centres)]

    # wall layers, as src/shear/setup.rs
    lo = min(v[1] for p in polys for v in p)
    hi = max(v[1] for p in polys for v in p)
    layer = a.wall_layer * d
    types = []
    for p in polys:
        ya, yb = min(v[1] for v in p), max(v[1] for v in p)
        types.append(2 if ya < lo + layer else 3 if yb > hi - layer else 1)
    free = [m for m, t in zip(masses, types) if t == 1]
    m_mean = statistics.mean(masses)

    if a.dt is None:
        m_eff = 0.5 * min(free)
        dt = math.pi / math.sqrt(k_n / m_eff) / 50.0
        dt_source = "t_c/50 of the lightest free grain (polydem's rule)"
    else:
        dt = a.dt
        dt_source = "given"

    # LAMMPS units: length d, mass rho d^2, time sqrt(rho d^2 / k_n)
    L0, M0 = d, rho * d * d
    T0 = math.sqrt(M0 / k_n)
    F0 = M0 * L0 / T0**2
    kn_l = 0.5 * k_n
    cn_l = 0.5 * (0.5 * m_mean) * nu_n
    ct_l = 0.5 * (0.5 * m_mean) * nu_t
    gamma = nu_b * m_mean
    r = a.rounding * d
    cores = [core(p, r, a.merge * d) for p in polys]
    worst = max_overlap(polys, centres, radii, width)
    ymin = lo - 2 * d
    ymax = hi + 2 * d

    os.makedirs(a.out, exist_ok=True)
    nmax = max(len(c) for c in cores)
    nmin = min(len(c) for c in cores)
    with open(os.path.join(a.out, "data.packing"), "w") as f:
        f.write(f"LAMMPS body rounded/polygon data from {os.path.basename(a.packing)} (lengths in d = {d} m)\n\n")
        f.write(f"{n} atoms\n{n} bodies\n3 atom types\n\n")
        f.write(f"0 {width / L0!r} xlo xhi\n{ymin / L0!r} {ymax / L0!r} ylo yhi\n-0.5 0.5 zlo zhi\n\n")
        f.write("Atoms # body\n\n")
        for i in range(n):
            cx, cy = centres[i]
            f.write(f"{i + 1} {types[i]} 1 {masses[i] / M0!r} {cx / L0!r} {cy / L0!r} 0\n")
        f.write("\nBodies\n\n")
        for i in range(n):
            cx, cy = centres[i]
            ixx, iyy, pxy = (v / (M0 * L0 * L0) for v in ptensors[i])
            cv = cores[i]
            f.write(f"{i + 1} 1 {6 + 3 * len(cv) + 1}\n{len(cv)}\n")
            f.write(f"{ixx!r} {iyy!r} {ixx + iyy!r} {-pxy!r} 0 0\n")
            for x, y in cv:
                f.write(f"{(x - cx) / L0!r} {(y - cy) / L0!r} 0\n")
            f.write(f"{2 * r / L0!r}\n")

    v_l = 0.5 * a.velocity * T0 / L0
    inp = f"""# polydem packing {os.path.basename(a.packing)} as a LAMMPS body rounded/polygon shear cell
# (written by scripts/lammps_from_packing.py; units: length d = {d} m, mass rho d^2 = {M0:.6g} kg,
#  time sqrt(rho d^2/k_n) = {T0:.6g} s)
units        lj
dimension    2
boundary     p f p
atom_style   body rounded/polygon {nmin} {nmax}
atom_modify  map array
read_data    data.packing
group        free type 1
group        bottom type 2
group        top type 3
pair_style   body/rounded/polygon {cn_l * T0 / M0!r} {ct_l * T0 / M0!r} 0.0 1.0e6 0.0
pair_coeff   * * {kn_l / (M0 / T0**2)!r} 0.0
comm_modify  vel yes
neighbor     {a.skin!r} bin
neigh_modify every 1 delay 0 check yes
timestep     {dt / T0!r}
fix          integrate free nve/body
fix          damp free viscous {gamma * T0 / M0!r}
fix          wallb bottom move linear {v_l!r} 0 0
fix          wallt top move linear {-v_l!r} 0 0
fix          2d all enforce2d
thermo_style custom step ke pxx pyy
thermo       1000
run          {a.steps}
"""
    with open(os.path.join(a.out, "in.bench"), "w") as f:
        f.write(inp)

    params = {
        "grains": n,
        "free": types.count(1),
        "bottom": types.count(2),
        "top": types.count(3),
        "mean_vertices_packing": statistics.mean(len(p) for p in polys),
        "mean_vertices_core": statistics.mean(len(c) for c in cores),
        "core_vertices_min_max": [nmin, nmax],
        "density_kg_m2": rho,
        "mean_diameter_m": d,
        "mean_mass_kg": m_mean,
        "box_width_m": width,
        "grain_y_range_m": [lo, hi],
        "rounding_radius_m": r,
        "rounding_radius_d": a.rounding,
        "max_vertex_depth_in_packing_m": worst,
        "dt_s": dt,
        "dt_source": dt_source,
        "steps": a.steps,
        "wall_velocity_m_s": [0.5 * a.velocity, -0.5 * a.velocity],
        "si": {
            "pair_coeff_k_n_N_m": kn_l,
            "c_n_N_s_m": cn_l,
            "c_t_N_s_m": ct_l,
            "mu": 0.0,
            "viscous_gamma_N_s_m": gamma,
            "skin_m": a.skin * d,
        },
        "polydem": {"k_n": k_n, "k_t": mat["tangential_stiffness"], "nu_n": nu_n, "nu_t": nu_t,
                    "mu": mat["friction"], "nu_b": nu_b},
        "units": {"length_m": L0, "mass_kg": M0, "time_s": T0, "force_N": F0},
        # LAMMPS's pxx, pyy (over its box, which has 2 d of space above and below the grains)
        # times this = stress over the grains' region, N/m
        "lammps_pressure_to_stress_N_m": F0 / L0 * (ymax - ymin) / (hi - lo),
        "packing_stress_N_m": pk.get("preparation", {}).get("stress"),
    }
    with open(os.path.join(a.out, "params.json"), "w") as f:
        json.dump(params, f, indent=1)
    print(
        f"{n} grains ({types.count(2)} bottom, {types.count(3)} top wall), {params['mean_vertices_packing']:.2f} vertices "
        f"(cores {params['mean_vertices_core']:.2f}, {nmin}-{nmax}); rounding radius r = {a.rounding} d = {r:.3g} m; "
        f"deepest vertex overlap in the packing {worst:.3g} m ({worst / r:.2f} r); dt = {dt:.4g} s; "
        f"box {width:.6g} m periodic x {lo:.4g}..{hi:.4g} m in y"
    )
    if worst > 1.5 * r:
        print(f"warning: overlaps deeper than 1.5 r; raise --rounding", file=sys.stderr)


if __name__ == "__main__":
    main()

#!/usr/bin/env bash
# Side-by-side speed of polydem and LAMMPS (pair_style body/rounded/polygon) on the same
# dense packing of 1500 convex Voronoi polygons, on this machine, in one go.
#
#   scripts/bench_lammps.sh                 # from the repository root or anywhere
#   POLYDEM=path/to/polydem REPS=3 LMP_STEPS=3000 STRAIN=0.02 scripts/bench_lammps.sh
#
# What it does
#  1. Installs LAMMPS from Debian if no LAMMPS binary is found (apt-get update; apt-get install
#     -y lammps: the package includes the BODY package) and checks that `lmp -h` lists
#     body/rounded/polygon.
#  2. Converts data/packing-iso-1500-s1.json (1500 Voronoi grains, 6 vertices on average,
#     compressed by four frictionless walls to p = 1.6e5 N/m) with scripts/lammps_from_packing.py
#     into a LAMMPS data file for atom_style body rounded/polygon: each grain's core is its
#     polygon offset inward by the rounding radius r = 0.02 d = 20 um, so core + rounded skin
#     is the original polygon with rounded corners (the deepest overlap in the packing,
#     14 um, stays inside the two skins, 2r = 40 um); the mass and moment of inertia are the
#     polygon's, from the packing's density. The cell is polydem's shear cell: periodic in x
#     with the packing's box width, the grains within one mean diameter of the bottom and top
#     form rigid walls moving at +v/2 and -v/2 (v = 0.4 m/s), the others free.
#  3. Runs, REPS times each and interleaved: polydem shear --packing ... --strain 0.02 with
#     --threads 1 and 2 (rate = particle_steps_per_second of summary.json, over the shear
#     phase, measurements included), and LAMMPS for LMP_STEPS steps with 1 MPI rank and, if
#     the binary has MPI, 2 ranks (rate = atoms x steps / LAMMPS's own "Loop time").
#  4. Prints the medians and the ratio polydem/LAMMPS at the same number of threads/ranks.
#
# Matched parameters (polydem: k_n = 1.6e8 N/m, k_t/k_n = 1/3, nu_n = 4000 1/s,
# nu_t/nu_n = 1/3, mu = 0.5, nu_b = 12 1/s, dt = t_c/50):
#  - time step: polydem's, read from its summary.json (8.4e-8 s for this packing);
#  - LAMMPS applies k_n x depth at each vertex-edge sub-contact and a face contact has two of
#    them, a corner contact one of full depth h; polydem's k_n a/|S| gives k_n x mean depth
#    (face) and k_n h/2 (corner); so pair_coeff k_n = k_n/2 = 8e7 N/m gives the same elastic
#    force for both;
#  - damping c_n = m_eff nu_n / 2, c_t = m_eff nu_t / 2 (one constant for all pairs, with
#    m_eff = half the mean grain mass; per sub-contact, two per face contact);
#  - background damping: fix viscous with gamma = nu_b x mean mass (translation only);
#  - mu = 0 in LAMMPS: in this version (29 Sep 2021 - Update 2, Debian 12) its mu multiplies
#    the elastic force along the normal (a face contact's normal force grows by 1 + mu; no
#    Coulomb friction), so mu = 0.5 would stiffen contacts instead of adding friction;
#  - delta_ua = 1e6 (no scaling of the force with the contact length), cutoff 0 (no cohesion).
#  Check printed at the end: the static stress of the packing as LAMMPS reads it (step 0) is
#  1.77e5 (xx) and 2.15e5 (yy) N/m against polydem's 1.58e5 and 1.59e5 N/m: the contact
#  stiffness is matched to within 10-35 %, not exactly.
#  LAMMPS runs in `units lj` with length d, mass rho d^2 and time sqrt(rho d^2/k_n): the same
#  equations, with the grain size near 1 as the pair style's absolute tolerances (1e-3) need.
#
# The two models differ; this compares speed on the same grains, not the same physics:
#  - LAMMPS body/rounded/polygon: rounded vertices and edges (disks of radius r swept along
#    the core), a penalty force linear in the depth of each vertex into the other's rounded
#    skin (two such sub-contacts for a face contact, one for a corner); no tangential spring and no
#    tangential history (only a viscous tangential force c_t v_t), no Coulomb friction in
#    this version; one damping constant for all pairs; velocity-Verlet (fix nve/body);
#    walls moved at constant velocity in x and fixed in y (constant volume); no measurements.
#  - polydem: sharp polygons, the overlap-area law (f_n = k_n a/|S| at the overlap centroid),
#    a tangential spring with history and a Coulomb cap (mu = 0.5), damping with each pair's
#    effective mass, background damping of translation and rotation, Gear predictor-corrector;
#    the top wall carries F_n = pL (free in y); a settling phase before the timed shear phase;
#    ~500 samples of the measurements inside the timed phase.
#  - LAMMPS's timed loop starts from the packing as read (its left/right faces just joined);
#    polydem's starts after its settling.
#
# Environment: POLYDEM (binary; default $CARGO_TARGET_DIR/release/polydem, else
# ~/.cache/polydem-target/release/polydem, else target/release/polydem), REPS (3),
# LMP_STEPS (3000), STRAIN (0.02), THREADS ("1 2"), PACKING, BENCH_DIR (work directory,
# default a new one under /tmp; kept). On the two-core machine, with other jobs running: a
# LAMMPS run 11-18 s on 1 rank, 31-46 s on 2; a polydem run 38-58 s (settling included);
# the whole script about 8 minutes.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
PACKING=${PACKING:-$ROOT/data/packing-iso-1500-s1.json}
REPS=${REPS:-3}
LMP_STEPS=${LMP_STEPS:-3000}
STRAIN=${STRAIN:-0.02}
THREADS=${THREADS:-"1 2"}
BENCH_DIR=${BENCH_DIR:-$(mktemp -d /tmp/bench_lammps.XXXXXX)}
mkdir -p "$BENCH_DIR"
START=$(date +%s)
NCPU=$(getconf _NPROCESSORS_ONLN)

if [[ -z "${POLYDEM:-}" ]]; then
  for p in ${CARGO_TARGET_DIR:+"$CARGO_TARGET_DIR/release/polydem"} "$HOME/.cache/polydem-target/release/polydem" \
    "$ROOT/target/release/polydem"; do
    if [[ -x "$p" ]]; then POLYDEM=$p; break; fi
  done
fi
if [[ -z "${POLYDEM:-}" || ! -x "$POLYDEM" ]]; then
  echo "no polydem binary: build it (cargo build --release) or set POLYDEM" >&2
  exit 1
fi

find_lmp() {
  local b
  for b in lmp lmp_serial lmp_stable lmp_mpi; do
    if command -v "$b" >/dev/null 2>&1; then command -v "$b"; return 0; fi
  done
  return 1
}
if ! LMP=$(find_lmp); then
  echo "installing LAMMPS (Debian package lammps) ..."
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO=sudo; fi
  $SUDO apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq lammps >"$BENCH_DIR/apt.log" 2>&1 ||
    { tail -20 "$BENCH_DIR/apt.log" >&2; exit 1; }
  LMP=$(find_lmp) || { echo "lammps installed but no lmp binary found" >&2; exit 1; }
fi
"$LMP" -h >"$BENCH_DIR/lmp-help.txt" 2>&1 || true
if ! grep -q "body/rounded/polygon" "$BENCH_DIR/lmp-help.txt"; then
  echo "$LMP lacks pair_style body/rounded/polygon (BODY package)" >&2
  exit 1
fi
LMP_VERSION=$(grep -m1 -o "Large-scale Atomic/Molecular Massively Parallel Simulator - .*" "$BENCH_DIR/lmp-help.txt" |
  sed 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //' || true)
RANKS="1"
MPIRUN=()
if grep -q "^MPI v" "$BENCH_DIR/lmp-help.txt" && command -v mpirun >/dev/null 2>&1; then
  RANKS="1 2"
  MPIRUN=(mpirun -np 2)
  if [[ $(id -u) -eq 0 ]]; then MPIRUN+=(--allow-run-as-root); fi
  if [[ $NCPU -lt 2 ]]; then MPIRUN+=(--oversubscribe); fi
fi

RESULTS=$BENCH_DIR/results.tsv
: >"$RESULTS"
export OMP_NUM_THREADS=1

run_polydem() { # threads rep
  local out=$BENCH_DIR/polydem-t$1-r$2
  rm -rf "$out"
  "$POLYDEM" shear --packing "$PACKING" --out "$out" --strain "$STRAIN" --threads "$1" --quiet >"$out.log" 2>&1 ||
    { tail -20 "$out.log" >&2; exit 1; }
  python3 - "$out/summary.json" "$1" "$2" >>"$RESULTS" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"polydem\t{sys.argv[2]}\t{sys.argv[3]}\t{s['particle_steps_per_second']:.6g}\t{s['steps']} shear steps (+{s['settle_steps']} settling), {s['wall_time']:.1f} s")
EOF
  tail -1 "$RESULTS" | cut -f1-2,4- | tr '\t' ' ' | sed 's/^/  /'
}

run_lammps() { # ranks rep
  local log=$BENCH_DIR/lammps-n$1-r$2.log
  local cmd=("$LMP")
  if [[ $1 -gt 1 ]]; then cmd=("${MPIRUN[@]}" "$LMP"); fi
  (cd "$BENCH_DIR/lammps" && "${cmd[@]}" -in in.bench -log "$log" -screen none >"$log.out" 2>&1) ||
    { tail -20 "$log" "$log.out" >&2; exit 1; }
  awk -v n="$1" -v r="$2" '/^Loop time of/ { t = $4; s = $9; a = $12 }
    END { if (t == "") exit 1; printf "lammps\t%s\t%s\t%.6g\t%d steps, loop time %.2f s\n", n, r, s * a / t, s, t }' \
    "$log" >>"$RESULTS" || { echo "no loop time in $log" >&2; exit 1; }
  tail -1 "$RESULTS" | cut -f1-2,4- | tr '\t' ' ' | sed 's/^/  /'
}

echo "polydem: $POLYDEM"
echo "LAMMPS:  $LMP ($LMP_VERSION), ranks: $RANKS"
echo "packing: $PACKING; work directory $BENCH_DIR; $NCPU cores"

for rep in $(seq 1 "$REPS"); do
  echo "round $rep/$REPS"
  for t in $THREADS; do run_polydem "$t" "$rep"; done
  if [[ $rep -eq 1 ]]; then
    DT=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['dt'])" \
      "$BENCH_DIR/polydem-t${THREADS%% *}-r1/summary.json")
    python3 "$ROOT/scripts/lammps_from_packing.py" "$PACKING" --out "$BENCH_DIR/lammps" --steps "$LMP_STEPS" \
      --dt "$DT" | sed 's/^/  LAMMPS cell: /'
  fi
  for n in $RANKS; do run_lammps "$n" "$rep"; done
done

python3 - "$RESULTS" "$BENCH_DIR/lammps/params.json" "$(($(date +%s) - START))" "$BENCH_DIR/lammps-n1-r1.log" <<'EOF'
import json, statistics, sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1]) if l.strip()]
par = json.load(open(sys.argv[2]))
rates = {}
for code, n, rep, rate, _ in rows:
    rates.setdefault((code, int(n)), []).append(float(rate))
med = {k: statistics.median(v) for k, v in rates.items()}
lmp = {n: r for (c, n), r in med.items() if c == "lammps"}
best_lmp = max(lmp.values())
print()
print(f"{'code':<8} {'threads/ranks':>13} {'particle-steps/s (median)':>26} {'runs, M':>15} "
      f"{'polydem/LAMMPS':>15} {'/LAMMPS best':>13}")
for (code, n), r in sorted(med.items(), key=lambda kv: (kv[0][0] != "polydem", kv[0][1])):
    runs = "/".join(f"{x / 1e6:.2f}" for x in rates[(code, n)])
    ratio = best = ""
    if code == "polydem":
        ref = lmp.get(n)
        ratio = f"{r / ref:.1f}" if ref else ""
        best = f"{r / best_lmp:.1f}"
    print(f"{code:<8} {n:>13} {r / 1e6:>24.3f} M {runs:>15} {ratio:>15} {best:>13}")
print("(polydem/LAMMPS: at the same number of threads/ranks; /LAMMPS best: against LAMMPS's fastest median)")
best_pd = max(r for (c, _), r in med.items() if c == "polydem")
print(f"best polydem / best LAMMPS: {best_pd / best_lmp:.1f}")
si = par["si"]
print(
    f"\nsame grains: {par['grains']} Voronoi polygons ({par['mean_vertices_packing']:.2f} vertices; LAMMPS cores "
    f"{par['mean_vertices_core']:.2f}), density {par['density_kg_m2']} kg/m^2, periodic in x ({par['box_width_m']:.5g} m), "
    f"{par['bottom']} + {par['top']} wall grains at +-{par['wall_velocity_m_s'][0]} m/s, dt = {par['dt_s']:.4g} s (polydem's)"
)
print(
    f"LAMMPS: rounding radius {par['rounding_radius_m']:.3g} m ({par['rounding_radius_d']} d), pair_coeff k_n = "
    f"{si['pair_coeff_k_n_N_m']:.3g} N/m (= k_n/2 per vertex-edge sub-contact), c_n = {si['c_n_N_s_m']:.4g} N s/m, "
    f"c_t = {si['c_t_N_s_m']:.4g} N s/m, mu = 0, fix viscous {si['viscous_gamma_N_s_m']:.4g} N s/m, skin {si['skin_m']:.3g} m"
)
try:  # the static stress at step 0 (the packing as read) against polydem's
    lines = open(sys.argv[4]).read().splitlines()
    i = next(k for k, l in enumerate(lines) if l.split()[:4] == ["Step", "KinEng", "Pxx", "Pyy"])
    pxx, pyy = (float(x) * par["lammps_pressure_to_stress_N_m"] for x in lines[i + 1].split()[2:4])
    sp = par["packing_stress_N_m"]
    print(
        f"static stress of the packing as read by LAMMPS: sigma_xx = {pxx:.3g}, sigma_yy = {pyy:.3g} N/m; polydem's "
        f"(between its compression walls): {sp[0]:.3g}, {sp[3]:.3g} N/m"
    )
except (OSError, StopIteration, IndexError, ValueError, TypeError):
    pass
print("""model differences (speed on the same grains, not the same physics):
  LAMMPS body/rounded/polygon: rounded vertices and edges, penalty force linear in the depth into the rounded
    skin at each vertex-edge sub-contact (two for a face contact), no tangential spring or history (viscous
    tangential force only), no Coulomb friction in this version (its mu scales the normal force), one damping constant for all pairs,
    velocity Verlet; walls at constant velocity and fixed in y; no measurements.
  polydem: sharp polygons, overlap-area law (k_n a/|S| at the overlap centroid), tangential spring with history
    and Coulomb cap (mu = 0.5), damping with each pair's effective mass, background damping of translation and
    rotation, Gear predictor-corrector; top wall under F_n = pL; measurements sampled inside the timed phase.""")
print(f"total time of this script: {int(sys.argv[3])} s")
EOF

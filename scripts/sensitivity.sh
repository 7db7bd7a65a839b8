#!/usr/bin/env bash
# Sensitivity study of the shear cell (docs/validation.md, section 5; tracker issue 11, item 4).
#
# Usage:  scripts/sensitivity.sh [CASE ...]        (no case: all, in the order below)
# Env:    BIN     polydem binary          [target/release/polydem]
#         OUT     run directories         [runs/sensitivity]  (keep it outside the repo)
#         STRAIN  end strain γ            [0.8]
#         STEADY  start of the window     [0.3]
#         NICE    nice level              [10]
# Every run: one thread, from a shipped packing (the repo's data/), settled anew by the
# default settle unless the case says otherwise; all other parameters are the defaults.
# Then: python3 scripts/sensitivity_table.py "$OUT"/*
set -euo pipefail
REPO="$(cd "$(dirname "$0")/.." && pwd)"
BIN="${BIN:-$REPO/target/release/polydem}"
OUT="${OUT:-runs/sensitivity}"
STRAIN="${STRAIN:-0.8}"
STEADY="${STEADY:-0.3}"
NICE="${NICE:-10}"
ISO="$REPO/data/packing-iso-1500-s1.json"
H23="$REPO/data/packing-h23-1500-s1.json"

# run NAME PACKING "TOML lines" [extra flags...]
run() {
  local name="$1" packing="$2" toml="$3"; shift 3
  local dir="$OUT/$name"
  if [ -f "$dir/summary.json" ]; then echo "skip $name (done)"; return; fi
  rm -rf "$dir"; mkdir -p "$OUT"
  local cfg="$OUT/$name.toml"
  printf '%b\n' "$toml" > "$cfg"
  echo "$(date +%T) start $name"
  local t0=$SECONDS
  nice -n "$NICE" "$BIN" shear --config "$cfg" --packing "$packing" --out "$dir" \
    --strain "$STRAIN" --steady-from "$STEADY" --threads 1 --quiet "$@"
  echo "$(date +%T) done  $name  $((SECONDS - t0)) s" | tee -a "$OUT/times.txt"
}

# Δt as a fraction of t_c (t_c/50 is the base run)
case_base()     { run base      "$ISO" 'dt_fraction = 0.02'; }
case_dt100()    { run dt100     "$ISO" 'dt_fraction = 0.01'; }
case_dt25()     { run dt25      "$ISO" 'dt_fraction = 0.04'; }
case_dt20()     { run dt20      "$ISO" 'dt_fraction = 0.05'; }
# background damping ν_b (default 12 s⁻¹)
case_nub0()     { run nub0      "$ISO" 'dt_fraction = 0.02\nbackground_damping = 0.0'; }
case_nub120()   { run nub120    "$ISO" 'dt_fraction = 0.02\nbackground_damping = 120.0'; }
# contact damping ν_n × 10 (ν_t = ν_n/3 follows through damping_ratio)
case_nun10()    { run nun10     "$ISO" 'dt_fraction = 0.02\nnormal_damping = 40000.0'; }
# wall velocity v (0.4 m/s is the base run)
case_v01()      { run v0.1      "$ISO" 'dt_fraction = 0.02\nvelocity = 0.1'; }
case_v02()      { run v0.2      "$ISO" 'dt_fraction = 0.02\nvelocity = 0.2'; }
case_v08()      { run v0.8      "$ISO" 'dt_fraction = 0.02\nvelocity = 0.8'; }
# the older settle: frictionless, fixed period
case_oldsettle(){ run oldsettle "$ISO" 'dt_fraction = 0.02\nsettle_friction = 0.0\nsettle_lateral = false'; }
# wall layer thickness for the H packing (λ = 2.3)
case_h_wall1()  { run h-wall1   "$H23" 'dt_fraction = 0.02\nwall_layer = 1.0'; }
case_h_wall2()  { run h-wall2   "$H23" 'dt_fraction = 0.02\nwall_layer = 2.0'; }

# Δt for the H packing (λ = 2.3: a tip contact's rotational coupling shortens the real
# collision time below the t_c of the formula; h-wall1 is its t_c/50 run)
case_h_dt25()   { run h-dt25    "$H23" 'dt_fraction = 0.04'; }
case_h_dt100()  { run h-dt100   "$H23" 'dt_fraction = 0.01'; }   # not in ALL: not run (time)

# replicas of the base run: Δt changed by ±0.5 %, which changes nothing systematic but sends
# the chaotic trajectory elsewhere; their spread is the run-to-run scatter of a window mean
case_rep1()     { run rep1      "$ISO" 'dt_fraction = 0.0201'; }
case_rep2()     { run rep2      "$ISO" 'dt_fraction = 0.0199'; }

ALL="base dt25 dt100 dt20 nub0 nub120 nun10 v08 v02 oldsettle h_wall1 h_wall2 v01 rep1 rep2 h_dt25"
for c in ${@:-$ALL}; do "case_$c"; done

#!/usr/bin/env bash
# Fuzz polydem's readers with cargo-fuzz (libFuzzer, nightly Rust): the packing reader, the
# run configuration reader, the study file reader and the shear checkpoint reader.
#
#   bash scripts/fuzz.sh                 # 10^6 executions of each target (the issue's count)
#   bash scripts/fuzz.sh 20000           # a short run of each (what CI does)
#   FUZZ_TARGETS=checkpoint bash scripts/fuzz.sh   # some of them
#
# Limits per input: 1 s (a hang), 1024 MB allocated at once (-malloc_limit_mb), 2048 MB
# resident. The committed seeds in fuzz/corpus/TARGET are read, never written: what the
# fuzzer finds goes to a scratch corpus, crashes to fuzz/artifacts/TARGET/ (and the run fails).
# Installs cargo-fuzz from crates.io when missing; needs the nightly toolchain (rustup).
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-1000000}"
if ! rustup toolchain list | grep -q '^nightly'; then
  echo "fuzz: no nightly toolchain (rustup toolchain install nightly); cargo-fuzz needs it" >&2
  exit 1
fi
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
target_dir="${FUZZ_TARGET_DIR:-$HOME/.cache/polydem-fuzz-target}"
cargo +nightly fuzz build --fuzz-dir fuzz --target-dir "$target_dir" -O
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
for t in ${FUZZ_TARGETS:-packing shear_config study_file checkpoint}; do
  mkdir -p "$scratch/$t" "fuzz/artifacts/$t"
  max_len=8192
  [ "$t" = checkpoint ] && max_len=40000
  log="$scratch/$t.log"
  if ! cargo +nightly fuzz run --fuzz-dir fuzz --target-dir "$target_dir" -O "$t" "$scratch/$t" "fuzz/corpus/$t" -- \
      -runs="$runs" -timeout=1 -malloc_limit_mb=1024 -rss_limit_mb=2048 -max_len="$max_len" \
      -artifact_prefix="fuzz/artifacts/$t/" -print_final_stats=1 >"$log" 2>&1; then
    tail -40 "$log" >&2
    echo "fuzz: $t failed; the input is in fuzz/artifacts/$t/" >&2
    exit 1
  fi
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
  secs=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
  echo "fuzz: $t: $execs executions without a failure ($secs per second, $cov)"
done

#!/usr/bin/env bash
# The Python package on this tree: installs its build and test tools if missing (PyPI),
# builds and installs ./python (maturin, abi3, no Rerun), runs its pytest suite against the
# CLI binary given (bit-identity and messages), the tutorial, and plot_runs.py on a campaign run.
#   bash scripts/python_check.sh PATH/TO/polydem
set -euo pipefail
cd "$(dirname "$0")/.."
binary="$(realpath "${1:?usage: python_check.sh PATH/TO/polydem}")"
python3 -c "import maturin, numpy, pandas, pyarrow, pytest, matplotlib" 2>/dev/null \
    || python3 -m pip install --quiet "maturin>=1.9,<2" numpy pandas pyarrow pytest matplotlib
cargo fmt --check --manifest-path python/Cargo.toml
cargo clippy --release --manifest-path python/Cargo.toml -- -D warnings
start=$(date +%s)
python3 -m pip install --quiet ./python
echo "python package built and installed in $(( $(date +%s) - start )) s"
(cd /tmp && POLYDEM_BIN="$binary" python3 -m pytest -q "$OLDPWD/python/tests")
out=$(mktemp -d)
python3 examples/python/tutorial.py "$out/tutorial"
test -s "$out/tutorial/tutorial.png"
python3 scripts/plot_runs.py "$out/figures" iso=docs/runs/iso > "$out/plot.log"
test -s "$out/figures/table.md"
rm -rf "$out"

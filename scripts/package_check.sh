#!/usr/bin/env bash
# The crate as `cargo publish` would upload it: packaged from the `include` list of
# Cargo.toml, unpacked and built on its own (without the Rerun feature, so the check does not
# compile Rerun's crates a second time in another profile), and under crates.io's 10 MB.
set -euo pipefail
cd "$(dirname "$0")/.."
# Its own target directory: the check builds in the dev profile without default features,
# which shares nothing with the release build.
export CARGO_TARGET_DIR="${PACKAGE_TARGET_DIR:-$HOME/.cache/polydem-package-target}"
target="$CARGO_TARGET_DIR"
cargo package --allow-dirty --no-default-features
crate="$target/package/polydem-$(cargo pkgid | sed 's/.*[#@]//').crate"
bytes=$(stat -c %s "$crate")
files=$(tar tzf "$crate" | wc -l)
echo "package: $crate, $bytes bytes, $files files"
if [ "$bytes" -ge 10000000 ]; then
  echo "package: $bytes bytes, over crates.io's 10 MB" >&2
  exit 1
fi

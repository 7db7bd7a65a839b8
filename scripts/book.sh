#!/usr/bin/env bash
# Build the guide (docs/book, mdBook) into docs/book/book/. Installs mdBook from crates.io
# when it is missing. The column reference it holds is checked against the code by
# `cargo test` (tests/book.rs); the code it shows is included from files CI compiles.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v mdbook >/dev/null; then
  cargo install mdbook --locked --version 0.5.4
fi
mdbook build docs/book
echo "book: docs/book/book/index.html"

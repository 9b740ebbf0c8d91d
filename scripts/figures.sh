#!/usr/bin/env bash
# Regenerates the gallery's images: runs every `polyshade figure` command listed in
# docs/figures.md (the lines indented by four spaces) with the release binary.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
grep -E '^    polyshade figure ' docs/figures.md | sed 's/^    polyshade //' | while read -r line; do
    # shellcheck disable=SC2086
    target/release/polyshade $line > /dev/null
    echo "polyshade $line"
done

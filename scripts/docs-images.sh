#!/usr/bin/env bash
# Regenerates every image in docs/images from the command that makes it.
#
#   scripts/docs-images.sh
#
# Each `image NAME ARGS...` line below is one image: its file name in docs/images
# and the polyshade arguments that render it (run from the repository root, `-o`
# added). cli/tests/cli/docs.rs reads these lines too (plain words, no quoting) and fails
# when a committed image differs from a fresh render: run this script after any
# change that moves a pixel of them, look at the images, and commit them.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo build --release --quiet --bin polyshade
bin="${CARGO_TARGET_DIR:-target}/release/polyshade"

image() {
  local name="$1"
  shift
  echo "docs/images/$name: polyshade $*"
  "$bin" "$@" -o "docs/images/$name"
}

# The built-in scene (README, "polyshade render -o scene.png"): its default 1280x720.
image builtin.png render
# Mirror and glass spheres over a checker (README, docs/optics.md).
image optics.png render examples/scenes/optics.toml
# A spun-metal plate and a brushed gold sphere (README, docs/optics.md).
image brushed.png render examples/scenes/brushed.toml
image figures/terms.png figure terms
image figures/shading.png figure shading --diff
image figures/specular.png figure specular
image figures/tessellation.png figure tessellation --report
image figures/wireframe.png figure wireframe
image figures/normals.png figure normals
image figures/highlight.gif figure highlight --frames 24 --fps 8 --report
image figures/refraction.png figure refraction
image figures/lobes.png figure lobes
image figures/mach.png figure mach

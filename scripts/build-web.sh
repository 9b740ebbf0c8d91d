#!/usr/bin/env bash
# Builds the playground into target/web/: the static page (web/static) and the
# library compiled to WebAssembly with its JavaScript glue (target/web/pkg/).
# Serve the folder with any static server, e.g. `python3 -m http.server -d target/web`.
#
# Needs: the wasm32-unknown-unknown target (added here with rustup), wasm-bindgen-cli
# of the same version as the wasm-bindgen crate in Cargo.lock (installed here with
# cargo when missing), and clang with llvm-ar for meshopt's C++ (the glTF meshopt
# decoder) on wasm32 (Debian: `apt-get install clang llvm`).
set -euo pipefail
cd "$(dirname "$0")/.."

out=target/web
version=$(grep -A1 '^name = "wasm-bindgen"$' Cargo.lock | sed -n 's/^version = "\(.*\)"$/\1/p')
if [ -z "$version" ]; then
  echo "build-web.sh: no wasm-bindgen in Cargo.lock" >&2
  exit 1
fi

rustup target add wasm32-unknown-unknown
if [ "$(wasm-bindgen --version 2>/dev/null)" != "wasm-bindgen $version" ]; then
  # --locked where the registry still has every locked version; otherwise the
  # newest compatible ones (the CLI's own dependencies do not touch the output)
  cargo install wasm-bindgen-cli --version "$version" --locked ||
    cargo install wasm-bindgen-cli --version "$version"
fi
for tool in clang llvm-ar; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "build-web.sh: $tool is needed for meshopt's C++ on wasm32 (apt-get install clang llvm)" >&2
    exit 1
  fi
done

cargo build --release -p polyshade-web --target wasm32-unknown-unknown
rm -rf "$out"
mkdir -p "$out/pkg"
wasm-bindgen --target web --no-typescript --out-dir "$out/pkg" \
  target/wasm32-unknown-unknown/release/polyshade_web.wasm
cp web/static/* "$out/"
echo "build-web.sh: $out ($(stat -c %s "$out/pkg/polyshade_web_bg.wasm") bytes of wasm)"

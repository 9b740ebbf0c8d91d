#!/usr/bin/env bash
# Runs the cargo-fuzz targets under fuzz/ for a time budget each and prints how many
# executions each made.
#
#   scripts/fuzz.sh TARGET SECONDS [LIBFUZZER-ARGS...]
#   scripts/fuzz.sh all SECONDS [LIBFUZZER-ARGS...]
#   scripts/fuzz.sh list
#
# Targets: obj mtl ply stl gltf scene_toml case_json render.
#
# Needs cargo-fuzz (`cargo install cargo-fuzz`). cargo-fuzz passes nightly-only flags
# to rustc (-Zsanitizer=address, sancov passes); on a stable toolchain this script
# sets RUSTC_BOOTSTRAP=1, which lets stable rustc accept them. Set it to 0 in the
# environment to use a nightly toolchain the normal way (`cargo +nightly`, via
# CARGO_FUZZ_TOOLCHAIN=nightly).
#
# Environment:
#   FUZZ_SANITIZER  address (default) | none. AddressSanitizer also makes libFuzzer
#                   report a single allocation above the RSS limit at once, which is
#                   how a count read from a file and trusted shows up.
#   FUZZ_RSS_MB     RSS limit in MiB (default 2048): above it is an OOM finding.
#   FUZZ_TIMEOUT    seconds one input may take (default 10): above it is a hang.
#   FUZZ_RUNS       stop after this many executions instead of (or before) the time
#                   budget, e.g. FUZZ_RUNS=10000000 for the 10-million-run campaign
#                   (give SECONDS large enough, e.g. 86400).
#   FUZZ_JOBS       run this many libFuzzer processes in parallel (-fork=N).
#   FUZZ_LOG_DIR    where the logs go (default fuzz/logs), so that two campaigns of
#                   one target can run side by side.
#
# The working corpus is fuzz/corpus/TARGET (ignored by git; the committed seeds in
# fuzz/seeds/TARGET are read as a second corpus). Findings land in
# fuzz/artifacts/TARGET/ (crash-*, oom-*, timeout-*); logs in fuzz/logs/TARGET.log.
# Keep each finding as a regression test beside the parser it broke, then shrink
# the corpus with `cargo fuzz cmin TARGET`.
set -u -o pipefail

cd "$(dirname "$0")/.."
TARGETS=(obj mtl ply stl gltf scene_toml case_json render)
export RUSTC_BOOTSTRAP="${RUSTC_BOOTSTRAP:-1}"
SAN="${FUZZ_SANITIZER:-address}"
RSS="${FUZZ_RSS_MB:-2048}"
TIMEOUT="${FUZZ_TIMEOUT:-10}"

usage() {
    sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
}

[ $# -ge 1 ] || usage
if [ "$1" = list ]; then
    printf '%s\n' "${TARGETS[@]}"
    exit 0
fi
[ $# -ge 2 ] || usage
what="$1"
seconds="$2"
shift 2
case "$seconds" in '' | *[!0-9]*) echo "SECONDS must be a whole number" >&2; exit 2 ;; esac
if [ "$what" = all ]; then
    run=("${TARGETS[@]}")
else
    run=("$what")
    printf '%s\n' "${TARGETS[@]}" | grep -qx "$what" || {
        echo "unknown target '$what' (targets: ${TARGETS[*]})" >&2
        exit 2
    }
fi
command -v cargo-fuzz >/dev/null || {
    echo "cargo-fuzz is not installed: cargo install cargo-fuzz" >&2
    exit 2
}

LOGS="${FUZZ_LOG_DIR:-fuzz/logs}"
mkdir -p "$LOGS"
toolchain=()
[ -n "${CARGO_FUZZ_TOOLCHAIN:-}" ] && toolchain=("+$CARGO_FUZZ_TOOLCHAIN")

echo "building ${run[*]} (sanitizer $SAN)..."
for t in "${run[@]}"; do
    cargo "${toolchain[@]}" fuzz build -s "$SAN" "$t" >"$LOGS/build-$t.log" 2>&1 || {
        echo "build of $t failed; see $LOGS/build-$t.log" >&2
        tail -20 "$LOGS/build-$t.log" >&2
        exit 1
    }
done

status=0
summary=()
for t in "${run[@]}"; do
    mkdir -p "fuzz/corpus/$t" "fuzz/artifacts/$t"
    args=(-max_total_time="$seconds" -rss_limit_mb="$RSS" -timeout="$TIMEOUT"
        -print_final_stats=1 -artifact_prefix="fuzz/artifacts/$t/")
    [ -n "${FUZZ_RUNS:-}" ] && args+=(-runs="$FUZZ_RUNS")
    # The renderer starts a thread pool per frame; LeakSanitizer takes what rayon
    # workers still exiting hold (glibc's per-thread destructor lists, their Thread
    # handles: 64 to 112 bytes) for leaks, per input and at exit. Memory errors are
    # still caught.
    asan_options="${ASAN_OPTIONS:-}"
    if [ "$t" = render ] && [ "$SAN" = address ]; then
        args+=(-detect_leaks=0)
        asan_options="detect_leaks=0${asan_options:+:$asan_options}"
    fi
    [ -n "${FUZZ_JOBS:-}" ] && args+=(-fork="$FUZZ_JOBS" -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1)
    echo "fuzzing $t for ${seconds}s..."
    log="$LOGS/$t.log"
    ASAN_OPTIONS="$asan_options" \
        cargo "${toolchain[@]}" fuzz run -s "$SAN" "$t" "fuzz/corpus/$t" "fuzz/seeds/$t" -- \
        "${args[@]}" "$@" >"$log" 2>&1
    rc=$?
    runs=$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -oE '[0-9]+$' | tail -1)
    [ -n "$runs" ] || runs=$(grep -oE '^Done [0-9]+ runs' "$log" | grep -oE '[0-9]+' | tail -1)
    [ -n "$runs" ] || runs=$(grep -oE '^#[0-9]+' "$log" | tail -1 | tr -d '#')
    findings=$(find "fuzz/artifacts/$t" -type f | wc -l)
    corpus=$(find "fuzz/corpus/$t" -type f | wc -l)
    line=$(printf '%-11s %12s executions  %3s findings  corpus %5s  exit %s' \
        "$t" "${runs:-?}" "$findings" "$corpus" "$rc")
    echo "$line"
    summary+=("$line")
    if [ "$rc" -ne 0 ]; then
        status=1
        grep -E 'ERROR|panicked|deadly|Test unit written' "$log" | head -5
    fi
done
echo
echo "target          executions"
printf '%s\n' "${summary[@]}"
exit "$status"

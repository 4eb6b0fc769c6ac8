#!/usr/bin/env bash
# The plant's control period by stage, in instructions (docs/benchmarks.md, "Profile by stage"):
# `skyhook-robust` at 1.0 m/s on terrain 2's waves (crates/wlv-sim/examples/profile_step.rs),
# PERIODS periods (default 2000) after a second of warm-up, counted by callgrind (valgrind) and
# grouped by the functions each stage is. Instruction counts do not depend on the machine's
# load; they do on the build (release, this compiler).
set -euo pipefail
cd "$(dirname "$0")/.."
periods=${1:-2000}
command -v valgrind > /dev/null || { echo "needs valgrind (apt-get install valgrind)" >&2; exit 2; }
cargo build --release --quiet -p wlv-sim --example profile_step
out=$(mktemp)
trap 'rm -f "$out"' EXIT
valgrind --tool=callgrind --toggle-collect='*control_period*' --callgrind-out-file="$out" \
    target/release/examples/profile_step "$periods" > /dev/null 2>&1
callgrind_annotate --inclusive=yes --threshold=100 "$out" 2> /dev/null |
    python3 tools/profile_stages.py "$periods"

#!/bin/sh
# The numpy peer and the Rust lanes on the same electric grid, one core each, and the ratio.
# Needs numpy in a venv outside the repository, e.g.
#   python3 -m venv /tmp/hpea-peer && /tmp/hpea-peer/bin/pip install numpy
#   PYTHON=/tmp/hpea-peer/bin/python benches/peer/run.sh [POINTS_PER_AXIS] [WINDOW_S]
# Not part of `cargo test`. Both are pinned to core 0 (taskset) when taskset exists.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
n=${1:-316}
w=${2:-0.03}
py=${PYTHON:-python3}
pin=""
command -v taskset >/dev/null 2>&1 && pin="taskset -c 0"
cd "$here/../.."
cargo bench -q -p hpea-benches --bench peer_rust --no-run >/dev/null 2>&1
rust=$($pin cargo bench -q -p hpea-benches --bench peer_rust -- "$n" "$w")
peer=$($pin "$py" "$here/electric_sweep.py" --points-per-axis "$n" --window-s "$w")
echo "$rust"
echo "$peer"
r=$(echo "$rust" | awk '/rust_batch_ns_per_point_step/ {print $2}')
s=$(echo "$rust" | awk '/rust_scalar_ns_per_point_step/ {print $2}')
p=$(echo "$peer" | awk '/numpy_ns_per_point_step/ {print $2}')
awk -v r="$r" -v s="$s" -v p="$p" 'BEGIN {
  printf "numpy / rust lanes: %.1fx; numpy / rust scalar: %.1fx; lanes speed-up over scalar: %.1fx\n", p / r, p / s, s / r }'

#!/usr/bin/env bash
# Whole-process time of `resetlab hosidf` on 1000 log-spaced frequencies (0.1 … 1000 Hz) × 5
# harmonics, what a script pays per call, beside /bin/true (the cost of starting any process).
# usage: bench/cli_hosidf.sh [RUNS]   (builds the release binary first)
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-300}"
cargo build --release -q -p resetlab-cli
bin=target/release/resetlab
freqs=$(awk 'BEGIN { for (k = 0; k < 1000; k++) printf "%s%.6g", (k ? "," : ""), 0.1 * 10 ^ (4 * k / 999) }')
per_run() { # median of 5 batches, ms per process
  for b in 1 2 3 4 5; do
    t0=$(date +%s%N)
    for ((i = 0; i < runs / 5; i++)); do "$@" >/dev/null; done
    t1=$(date +%s%N)
    echo "scale=4; ($t1 - $t0) / 1000000 / ($runs / 5)" | bc
  done | sort -n | sed -n 3p
}
echo "resetlab hosidf, 1000 frequencies × 5 harmonics: $(per_run "$bin" hosidf --preset fig-fosre --freq-hz "$freqs" --harmonics 1,3,5,7,9) ms per process"
echo "/bin/true: $(per_run /bin/true) ms per process"
# build.rs links the binary statically where it can; say which this run measured.
echo "binary: $(ldd "$bin" 2>&1 | head -1 | sed 's/^[[:space:]]*//')"

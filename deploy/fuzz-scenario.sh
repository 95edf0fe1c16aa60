#!/usr/bin/env bash
# Fuzzes the scenario decoder/validator with libFuzzer (clang) for a bounded time.
#   deploy/fuzz-scenario.sh [SECONDS]     (default 60)
# Builds with ASan + UBSan into build-fuzz/, seeds the corpus with the built-in benchmark scenario
# and some edited copies, and fails if the fuzzer finds a crash, a hang or a round-trip mismatch.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_TO_RUN=${1:-60}
CXX=${CXX_FUZZ:-clang++}
command -v "$CXX" >/dev/null || { echo "fuzz-scenario: $CXX not found (apt-get install clang)"; exit 2; }
mkdir -p build-fuzz/corpus
SRC=server/sim
$CXX -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -I. \
  -DLANGGROUND_DATA_DIR="\"$PWD/server/sim/data\"" \
  tests/fuzz/scenario_fuzz.cpp $SRC/scenario.cpp $SRC/scenario_json.cpp $SRC/scenario_validate.cpp \
  $SRC/distractors.cpp -o build-fuzz/scenario_fuzz
cp server/sim/data/benchmark.json build-fuzz/corpus/benchmark.json
sed 's/"max_steps": 30/"max_steps": 0/' server/sim/data/benchmark.json > build-fuzz/corpus/bad-steps.json
head -c 4000 server/sim/data/benchmark.json > build-fuzz/corpus/truncated.json
./build-fuzz/scenario_fuzz -max_total_time="$SECONDS_TO_RUN" -timeout=10 -rss_limit_mb=2048 \
  -max_len=65536 build-fuzz/corpus

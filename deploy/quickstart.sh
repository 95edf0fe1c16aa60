#!/usr/bin/env bash
# The main job on a fresh machine: install, build, render sample frames, measure the simulator,
# then run the whole pipeline (embedded server + trainer over DDS): collect frames, train
# beta-DRAW, train the A3C policy on its latent, evaluate MT and ZSL, print the results table.
#   deploy/quickstart.sh [extra flags for `langground-train run`]
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/install-deps.sh
./deploy/build.sh
unset ROS_DISCOVERY_SERVER FASTRTPS_DEFAULT_PROFILES_FILE
export SKIP_DEFAULT_XML_FILE=1
mkdir -p out/frames
echo "== sample frames (out/frames) =="
./build/bin/langground-render --difficulty easy --seed 1 --width 400 --height 225 --out out/frames/easy.png
./build/bin/langground-render --difficulty hard --seed 2 --width 300 --height 168 --steps 2,2,0,2 \
  --frames out/frames/hard-episode --out out/frames/hard.png
echo "== simulator benchmark =="
./build/bin/langground-bench-sim --seconds 0.5
echo "== training pipeline (langground-train run --preset quick) =="
./build/bin/langground-train run --preset quick --out out/quick "$@"

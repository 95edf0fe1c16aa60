#!/usr/bin/env bash
# Installs dependencies, builds, and runs every test (unit + integration over loopback DDS).
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/install-deps.sh
./deploy/build.sh
# Tests must never pick up a user's DDS environment.
unset ROS_DISCOVERY_SERVER FASTRTPS_DEFAULT_PROFILES_FILE
export SKIP_DEFAULT_XML_FILE=1
ctest --test-dir build --output-on-failure -j 2 --timeout 600

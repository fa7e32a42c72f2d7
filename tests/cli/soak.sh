#!/usr/bin/env bash
# The 10-minute ground-station soak (docs/pilot.md, "Soak"): builds rov-sim and node-mavlink's fixture in
# build/host, then runs tests/cli/mavlink_soak.mjs for SECONDS (default 600) against rov-sim in real time.
# usage: tests/cli/soak.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/../.."
source .ci/deps.sh
rov_install_deps
cmake --preset host >/dev/null
cmake --build --preset host -j"$(nproc)" --target rov-sim
ctest --test-dir build/host -R '^cli\.npm_node_mavlink$' >/dev/null
cd build/host/npm
exec node ../../../tests/cli/mavlink_soak.mjs ../bin/rov-sim ../../.. ../soak "${1:-600}"

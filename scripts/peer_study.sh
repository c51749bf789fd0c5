#!/usr/bin/env bash
# One command for the pagmo2 peer of docs/studies.md ("Peer: pagmo2"): sets up (installs
# libpagmo-dev with the other packages) and builds, then runs build/bench/peer_pagmo through
# scripts/studies.py, which writes out/studies/peer_pagmo.json and this study's section of
# docs/studies.md. About two minutes on 2 idle cores.
#
#   scripts/peer_study.sh [--quick] [studies.py options…]    --quick: a small cell, a smoke test
#
# Honours CELLSCHED_BUILD_DIR (default build/).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${CELLSCHED_BUILD_DIR:-$root/build}"
"$root/scripts/setup.sh"
exec python3 "$root/scripts/studies.py" peer --cli "$build_dir/cellsched" "$@"

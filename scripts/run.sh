#!/usr/bin/env bash
# Sets everything up, then runs the main job on an example cell.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${CELLSCHED_BUILD_DIR:-$root/build}"
"$root/scripts/setup.sh"
config="${1:-$root/configs/facing_pumas.json}"
"$build_dir/cellsched" inspect "$config"

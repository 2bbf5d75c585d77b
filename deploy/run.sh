#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job.
# For now that is the offline tool on a shared recording; once the daemon exists, it starts it.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo > /dev/null
cmake --build build -j "$(nproc)" --target pdr
sample=../shared/datasets/tyrex-attitude/Guillaume_Nexus5_NoDist_Texting
if [ -e "$sample" ]; then
  build/pdr info "$sample"
else
  build/pdr --help
fi

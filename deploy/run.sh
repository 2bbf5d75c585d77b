#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job: the pdrd daemon with its default
# configuration (loopback only: HTTP/WebSocket on 8780, UDP on 8781), data in build/pdrd-data.
# Stop it with Ctrl-C (it saves every session first).
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
cmake --preset dev > /dev/null
cmake --build --preset dev -j "$(nproc)" --target pdr pdrd
echo "pdrd: dashboard http://127.0.0.1:8780/  health http://127.0.0.1:8780/healthz  data build/pdrd-data/"
echo "      replay a walk into it: build/dev/pdr replay ../shared/datasets/tyrex-attitude/Guillaume_Nexus5_NoDist_Texting --user alice"
exec build/dev/pdrd --config deploy/pdrd.conf --data-dir build/pdrd-data --mode-model deploy/models/modes-default.json

#!/usr/bin/env bash
# The main job on a bundled sample (set-up first: installs what is missing and builds).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
exec /usr/bin/python3 scripts/demo.py "$@"

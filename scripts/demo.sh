#!/usr/bin/env bash
# The main job on a bundled sample (set-up first: installs what is missing and builds): extract
# the skeleton of blend_samples/waving_arm.blend in headless Blender, build and bake the rig,
# save the rigged .blend and a PNG (segment colours and bones on the first, middle and last
# frame) into out/demo/ (never over the sample), and print segments, bones, error and time.
# Usage: scripts/demo.sh [SAMPLE OBJECT]   e.g. scripts/demo.sh walking_quadruped quadruped
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
SAMPLE=${1:-waving_arm}
OBJECT=${2:-arm}
OUT=out/demo
mkdir -p "$OUT"
blender -b --factory-startup "blend_samples/$SAMPLE.blend" --python-exit-code 1 \
  --python scripts/rig_animation.py -- --object "$OBJECT" --frames 1-24 \
  --out "$OUT/${SAMPLE}_rigged.blend" --render "$OUT/${SAMPLE}_rig.png" --json "$OUT/${SAMPLE}_rig.json" \
  | grep -E "^(rig_animation.py|Warning|Info|Error)"
echo "demo: rigged file $OUT/${SAMPLE}_rigged.blend, picture $OUT/${SAMPLE}_rig.png"

#!/usr/bin/env bash
# Side by side in one run: viewer bench vs three.js (npm) vs Panda3D (PyPI) on the same model,
# at 1 and 1000 instances. Installs the peers into a scratch folder, never into the project.
#   bash tools/peer_bench/run.sh [MODEL]   (default: ../shared/models/gltf/khronos/CesiumMan.glb)
set -euo pipefail
cd "$(dirname "$0")/../.."
MODEL="${1:-../shared/models/gltf/khronos/CesiumMan.glb}"
WORK="${PEER_BENCH_DIR:-/tmp/viewer-peer-bench}"
mkdir -p "$WORK"
[ -x "$WORK/venv/bin/python" ] || { python3 -m venv "$WORK/venv"; "$WORK/venv/bin/pip" install -q panda3d panda3d-gltf numpy; }
[ -d "$WORK/node_modules/three" ] || (cd "$WORK" && npm init -y >/dev/null && npm install -q three@0.170 >/dev/null)
.venv/bin/python tools/peer_bench/export_rig.py "$MODEL" "$WORK/rig.json"
cp tools/peer_bench/three_bench.mjs "$WORK/"
for n in 1 1000; do
  frames=$([ "$n" = 1 ] && echo 3000 || echo 300)
  .venv/bin/viewer bench "$MODEL" --instances "$n" --frames "$frames" --json
  .venv/bin/viewer bench "$MODEL" --instances "$n" --frames "$((frames / 4))" --backend numpy --json
  (cd "$WORK" && node three_bench.mjs rig.json "$n" "$((frames / 2))")
  "$WORK/venv/bin/python" tools/peer_bench/panda3d_bench.py "$MODEL" --instances "$n" --frames "$((frames / 4))" 2>/dev/null | tail -1
done

#!/usr/bin/env bash
# Render the engine's features on the bundled character as GIFs in out/demos/ (`make demos`).
set -euo pipefail
cd "$(dirname "$0")/.."
V=".venv/bin/viewer render-anim assets/skater.glb --size 480x360 --fps 30"
OUT=out/demos
mkdir -p "$OUT"
$V --clip walk --frames 34 --out "$OUT/walk_loop.gif"
$V --clip walk --interp nearest --speed 0.25 --frames 60 --out "$OUT/walk_nearest_slow.gif"
$V --clip walk --then wave --transition 0.4 --frames 90 --out "$OUT/transition_walk_wave.gif"
$V --clip walk --crossfade ride --at 0.5 --duration 0.8 --warp --frames 75 --out "$OUT/crossfade_walk_ride.gif"
$V --clip walk --layer wave:clavicle_r --frames 75 --yaw 0 --out "$OUT/layer_wave_on_walk.gif"
$V --clip idle --additive jump:0.4 --frames 60 --out "$OUT/additive_jump_on_idle.gif"
$V --clip ride --shake arm-shake --shake-set amplitude=0.8 --frames 60 --yaw -60 --out "$OUT/shake_arms_ride.gif"
$V --clip ride --bumps 0 --time 6.3 --frames 75 --yaw -60 --out "$OUT/bumps_ride.gif"
$V --clip idle --noise 0.08 --noise-frequency 2 --frames 60 --out "$OUT/noise_idle.gif"
$V --clip jump --spring ponytail_01 --frames 60 --yaw 120 --out "$OUT/spring_ponytail_jump.gif"
# LBS against DQS on a joint twisted by 180 degrees: the candy wrapper and its cure, side by side
.venv/bin/python -c "from tests.render.models import twisted_pair; twisted_pair('$OUT/twist.glb')"
for mode in lbs dqs; do
  .venv/bin/viewer shot "$OUT/twist.glb" --time 1 --skinning $mode --size 480x360 --yaw 30 --out "$OUT/twist_$mode.png" >/dev/null
done
.venv/bin/python -c "
from PIL import Image
a, b = Image.open('$OUT/twist_lbs.png'), Image.open('$OUT/twist_dqs.png')
w = Image.new('RGB', (a.width + b.width, a.height)); w.paste(a, (0, 0)); w.paste(b, (a.width, 0))
w.save('$OUT/twist_lbs_vs_dqs.png')"
# The look before and after PBR: the fast look (top row) and the default PBR look (bottom) on the
# bundled character and the shared models that are there
models="assets/skater.glb"
for m in gltf/khronos/CesiumMan.glb gltf/threejs/RobotExpressive.glb gltf/threejs/Xbot.glb gltf/threejs/Horse.glb; do
  [ -f "../shared/models/$m" ] && models="$models ../shared/models/$m"
done
i=0
for m in $models; do
  for look in fast pbr; do
    .venv/bin/viewer shot "$m" --look $look --size 320x320 --out "$OUT/look_${i}_$look.png" >/dev/null
  done
  i=$((i + 1))
done
.venv/bin/python -c "
from PIL import Image
n = $i
sheet = Image.new('RGB', (320 * n, 640))
for k in range(n):
    for row, look in enumerate(('fast', 'pbr')):
        sheet.paste(Image.open(f'$OUT/look_{k}_{look}.png'), (320 * k, 320 * row))
sheet.save('$OUT/look_fast_vs_pbr.png')"
echo "wrote $(ls "$OUT"/*.gif | wc -l) GIFs, twist_lbs_vs_dqs.png and look_fast_vs_pbr.png to $OUT"

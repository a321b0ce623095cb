#!/usr/bin/env bash
# The glTF contact sheet: every Khronos model in a folder of them (default ../shared/gltf)
# path traced by durer under assets/environments/sky_sun.exr, beside Khronos' screenshot.
# Writes OUT (default docs/images/gltf_contact_sheet.png): one row per model, in the order
# of `ls`, durer on the left. Usage: scripts/gltf_contact_sheet.sh [MODELS_DIR] [OUT] [SIZE] [SPP]
set -euo pipefail
cd "$(dirname "$0")/.."
models=${1:-../shared/gltf}
out=${2:-docs/images/gltf_contact_sheet.png}
size=${3:-160}
spp=${4:-64}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
tiles=()
for dir in "$models"/*/; do
  name=$(basename "$dir")
  file=$(find "$dir" \( -name '*.glb' -o -name '*.gltf' \) | sort | head -1)
  shot=$(find "$dir" -iname 'screenshot*' -type f | sort | head -1)
  [ -n "$file" ] && [ -n "$shot" ] || continue
  printf '{"include_gltf": "%s", "environment": {"file": "%s", "intensity": 1}}\n' \
    "$(realpath "$file")" "$(realpath assets/environments/sky_sun.exr)" > "$work/$name.json"
  build/bin/durer render "$work/$name.json" --integrator path --spp "$spp" --width "$size" --height "$size" \
    -o "$work/$name.png" > /dev/null 2> "$work/$name.log" || { echo "$name: render failed" >&2; cat "$work/$name.log" >&2; continue; }
  oiiotool "$work/$name.png" --ch R,G,B --fit:pad=1 "${size}x${size}" -o "$work/$name.a.png"
  oiiotool "$shot" --ch R,G,B --fit:pad=1 "${size}x${size}" -o "$work/$name.b.png"
  tiles+=("$work/$name.a.png" "$work/$name.b.png")
  echo "$name" >&2
done
# Four models to a row: durer, Khronos, durer, Khronos, ...
rows=$(( (${#tiles[@]} / 2 + 3) / 4 ))
oiiotool "${tiles[@]}" --mosaic:pad=2 8x"$rows" -o "$out"
echo "wrote $out (${#tiles[@]} tiles)" >&2

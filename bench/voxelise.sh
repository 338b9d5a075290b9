#!/usr/bin/env bash
# Voxelisation time against resolution and triangle count: `dsr voxelise` on
# the shared meshes (../shared/data/meshes, when present) at several
# resolutions, median wall time of 3 runs each. Prints a markdown table.
#   bench/voxelise.sh [RESOLUTIONS...]     (default: 64 128 256)
set -euo pipefail
cd "$(dirname "$0")/.."
dsr=target/release/dsr
[ -x "$dsr" ] || cargo build --release -p dsr-cli
meshes=../shared/data/meshes
[ -d "$meshes" ] || { echo "no $meshes: nothing to measure"; exit 0; }
res=("${@:-64 128 256}")
[ $# -eq 0 ] && res=(64 128 256)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "| mesh | triangles | closed | resolution | grid | seconds (median of 3) |"
echo "|---|---|---|---|---|---|"
for m in queen_heading_mdurbin.stl queen_diamond_hourglass_mdurbin.stl queen_knotted_chalice_mdurbin.stl stanford_bunny_decimated_closed.off armadillo_decimated.obj lucy_decimated.ply stanford_bunny.obj; do
  [ -f "$meshes/$m" ] || continue
  for r in "${res[@]}"; do
    times=()
    for i in 1 2 3; do
      s=$(date +%s.%N)
      "$dsr" voxelise "$meshes/$m" -o "$tmp/v.npy" --resolution "$r" 2> "$tmp/err" || { cat "$tmp/err"; exit 1; }
      e=$(date +%s.%N)
      times+=("$(echo "$e - $s" | bc)")
    done
    med=$(printf '%s\n' "${times[@]}" | sort -n | sed -n 2p)
    info=$(head -1 "$tmp/err")
    tri=$(echo "$info" | sed -E 's/.*: ([0-9]+) triangles.*/\1/')
    closed=$(echo "$info" | grep -q ", closed" && echo yes || echo no)
    grid=$(sed -n 's/^grid \([0-9x]*\),.*/\1/p' "$tmp/err" | head -1)
    printf '| %s | %s | %s | %s | %s | %.2f |\n' "$m" "$tri" "$closed" "$r" "$grid" "$med"
  done
done

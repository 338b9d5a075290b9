#!/usr/bin/env bash
# Renders every example scene with two dsr binaries and checks that the PNGs,
# depth and normal buffers are byte-identical and the work counters equal:
# the check for a change that must not alter behaviour (a refactor).
#   scripts/same-images.sh BASE_DSR NEW_DSR [SIZE]
set -euo pipefail
cd "$(dirname "$0")/.."
base=$1 new=$2 size=${3:-160}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
status=0
for scene in examples/*.toml; do
  name=$(basename "$scene" .toml)
  for shadows in fast naive off; do
    for who in base new; do
      bin=$base; [ "$who" = new ] && bin=$new
      "$bin" render "$scene" -o "$out/$name-$shadows-$who.png" --width "$size" --height "$size" \
        --shadows "$shadows" --quiet --stats "$out/$name-$shadows-$who.json" \
        --depth "$out/$name-$shadows-$who-depth.npy" --normals "$out/$name-$shadows-$who-normals.npy"
    done
    for ext in .png -depth.npy -normals.npy; do
      if ! cmp -s "$out/$name-$shadows-base$ext" "$out/$name-$shadows-new$ext"; then
        echo "DIFFERENT: $name shadows=$shadows $ext"; status=1
      fi
    done
    if ! python3 - "$out/$name-$shadows-base.json" "$out/$name-$shadows-new.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
timing = {k for k in a if k.endswith("_s")}
diff = {k: (a[k], b.get(k)) for k in a if k not in timing and a[k] != b.get(k)}
sys.exit(print("counters differ:", diff) or 1) if diff else None
PY
    then
      echo "DIFFERENT: $name shadows=$shadows stats"; status=1
    fi
  done
  echo "checked $name"
done
exit $status

#!/bin/sh
# Seed corpora for the fuzz targets: the repository's data/, the shared robustness and small
# meshes (../shared/data, or $APLOD_SHARED_DATA), Debian's assimp-testmodels (its OBJ, PLY,
# OFF and STL models and its invalid/ files), and small JSON documents for the manifest and
# material targets. Usage: fuzz/make_corpus.sh OUT_DIR
set -eu
out=${1:?usage: fuzz/make_corpus.sh OUT_DIR}
here=$(cd "$(dirname "$0")/.." && pwd)
shared=${APLOD_SHARED_DATA:-$here/../shared/data}
assimp=/usr/share/assimp/models
for f in obj ply off stl manifest material gltf map; do mkdir -p "$out/$f"; done
add() {  # extension, files...
  ext=$1; shift
  for file in "$@"; do
    [ -f "$file" ] || continue
    # Files over 1 MiB slow the fuzzer down more than they teach it.
    [ "$(wc -c < "$file")" -le 1048576 ] || continue
    cp "$file" "$out/$ext/$(echo "$file" | tr '/' '_')"
  done
}
for ext in obj ply off stl; do
  add $ext $(find "$here/data" "$shared/meshes/robustness" "$shared/meshes/small" -iname "*.$ext" 2>/dev/null)
  [ -d "$assimp" ] && add $ext $(find "$assimp" -iname "*.$ext" 2>/dev/null)
done
[ -d "$assimp/invalid" ] && for ext in obj ply off stl; do add $ext "$assimp"/invalid/*; done
# glTF: binary files only (a .gltf's buffers and images are files beside it, which the
# target cannot name), from the shared data and assimp-testmodels' glTF2 models.
add gltf $(find "$here/data" "$shared/meshes" "$assimp" -iname "*.glb" 2>/dev/null)
# JSON: a manifest the build wrote and material files, whole and truncated.
aplod=${APLOD_BINARY:-$here/build/cli/aplod}
if [ -x "$aplod" ]; then
  tmp=$(mktemp -d)
  "$aplod" build "$here/data/cgal/eight.off" -o "$tmp/eight.aplod" --min-triangles 100 > /dev/null
  cp "$tmp/eight.aplod/manifest.json" "$out/manifest/built.json"
  # Map files: the normal moments the build wrote, whole and cut short.
  for map in "$tmp"/eight.aplod/*normal_moments.exr; do
    [ -f "$map" ] || continue
    cp "$map" "$out/map/$(basename "$map")"
    head -c 2000 "$map" > "$out/map/truncated-$(basename "$map")"
  done
  "$aplod" export "$tmp/eight.aplod" -o "$out/gltf/eight-export.glb" > /dev/null
  head -c 300 "$tmp/eight.aplod/manifest.json" > "$out/manifest/truncated.json"
  rm -rf "$tmp"
fi
printf '{"format": "aplod", "version": 1}' > "$out/manifest/minimal.json"
printf '{"base_color": [0.8, 0.5, 0.2], "roughness": 0.4, "metallic": 0}' > "$out/material/full.json"
printf '{"roughness": 1e400}' > "$out/material/overflow.json"
printf '[1, 2' > "$out/material/truncated.json"
for f in obj ply off stl manifest material gltf map; do echo "$f: $(ls "$out/$f" | wc -l) seeds"; done

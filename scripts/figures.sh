#!/usr/bin/env bash
# Writes every figure the README quotes into docs/figures/*.csv. Each file starts with
# comment lines (#) naming the command that made it, the date and the machine's cores, then
# a CSV header and rows. Needs a Release build (scripts/setup.sh); these machines are shared,
# so timings are compared as ratios measured in one run.
#   scripts/figures.sh [all|bench|engines|micro|oracle|viewer|filters|selection|demo|memory|gltf|floor|chain|pictures|batch]...
# bench (aplod bench: simplify, bake, render, scale) takes about 20 minutes on 2 cores, the rest
# about 8 together (chain, with the shared scans: about 15 more, or 2 with APLOD_REFERENCE_CACHE warm).
set -euo pipefail
# glibc's tunables that the simplifier's micro-benchmarks like (no page faults) keep every
# freed page: a build's peak would then be the heap's high-water mark, not its need.
unset MALLOC_MMAP_THRESHOLD_ MALLOC_TRIM_THRESHOLD_

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${APLOD_BUILD_DIR:-$root/build}
aplod=$build/cli/aplod
out=$root/docs/figures
work=$(mktemp -d "${TMPDIR:-/tmp}/aplod-figures.XXXXXX")
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"
[[ -x $aplod ]] || { echo "figures: no $aplod (build first: scripts/setup.sh)" >&2; exit 1; }

# header FILE COMMAND: the comment lines every figures file starts with.
header() {
  {
    echo "# $2"
    echo "# $(date -u +%Y-%m-%d), $(nproc) cores, $("$aplod" --version)"
  } > "$1"
}

# test_figures FILE DESCRIPTION BINARY FILTER COLUMNS SED: the figures a test binary prints,
# picked out of its output by the sed script, under a header and the CSV columns.
test_figures() {
  local f=$1
  header "$f" "build/tests/$3 --gtest_filter='$4' ($2)"
  echo "$5" >> "$f"
  "$build/tests/$3" --gtest_filter="$4" | sed -n "$6" >> "$f"
  echo "figures: $f"
}

# `aplod bench`: the simplifiers against meshoptimizer, the bake against Embree's raw
# throughput, whole builds, the LOD renderer against the reference. Its own wall time too.
bench() {
  local f=$out/bench.csv start
  header "$f" "aplod bench --out DIR (DIR/bench.csv, then the run's wall time)"
  start=$(date +%s)
  "$aplod" bench --out "$work/bench" > "$work/bench.log"
  cat "$work/bench/bench.csv" >> "$f"
  echo "bench,wall_seconds,$(($(date +%s) - start)),s,,," >> "$f"
  echo "figures: $f"
  engines
}

# Per simplification engine, from bench.csv's per-mesh rows: the geometric means (and the
# ranges) of its time and its Hausdorff error as multiples of meshoptimizer's.
engines() {
  local f=$out/simplify_engines.csv
  header "$f" "from docs/figures/bench.csv (aplod bench): per engine over the meshes, ratios to meshoptimizer"
  python3 - "$out/bench.csv" >> "$f" <<'PY'
import csv, math, sys
rows = [r for r in csv.reader(l for l in open(sys.argv[1]) if not l.startswith("#")) if len(r) == 7]
ratios = {}
for benchmark, metric, value, unit, peer, peer_value, ratio in rows:
    if benchmark != "simplify" or metric.count(":") != 2:
        continue
    what, mesh, engine = metric.split(":")
    ratios.setdefault((engine, what), []).append(float(ratio))
print("engine,meshes,time_x_meshoptimizer,time_min,time_max,error_x_meshoptimizer,error_min,error_max,"
      "threads_speedup,threads_speedup_min,threads_speedup_max")
for engine in ["aplod", "cgal", "openmesh", "openmesh-mc"]:
    t, e = ratios.get((engine, "time"), []), ratios.get((engine, "hausdorff"), [])
    if not t:
        continue
    g = lambda v: math.exp(sum(math.log(max(x, 1e-12)) for x in v) / len(v))
    s = ratios.get((engine, "time_threaded"), [])  # its --threads time against its one-thread time
    speedup = f"{g(s):.3f},{min(s):.3f},{max(s):.3f}" if s else ",,"
    print(f"{engine},{len(t)},{g(t):.3f},{min(t):.3f},{max(t):.3f},{g(e):.3f},{min(e):.3f},{max(e):.3f},{speedup}")
PY
  echo "figures: $f"
}

# The Google Benchmark programs: map lookups (ours against OpenImageIO's TextureSystem),
# shading evaluations per variant, mesh loading (ours against OpenMesh), simplification
# alone (ours against meshoptimizer, with page faults), the LOD frame against the reference's
# 1-spp frame.
micro() {
  local name
  for name in sampler_bench shading_bench mesh_io_bench simplify_bench render_bench; do
    local f=$out/${name%_bench}.csv
    header "$f" "build/bench/$name --benchmark_format=csv --benchmark_repetitions=3 --benchmark_report_aggregates_only=true"
    "$build/bench/$name" --benchmark_format=csv --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
      2> /dev/null | grep -v '^$' >> "$f"
    echo "figures: $f"
  done
}

# Every variant against the brute-force footprint average (S4) on the oracle surfaces.
oracle() {
  test_figures "$out/variants_oracle.csv" "its oracle, lines" prefilter_tests 'VariantsOracle.OrderingsOfTheReadmeTable' \
    "table,surface,variant,mean_relative_error,worst_relative_error" '/^oracle,/p'
  test_figures "$out/shading_alternatives.csv" "its default-against-alternative lines" prefilter_tests \
    'VariantsOracle.DefaultsAreTheBetterAlternatives' "choice,variant,default_total_error,alternative_total_error" \
    's/^  \([a-z][a-z ]*[a-z]\) *\(V[0-9]\): default *\([0-9.]*\), alternative *\([0-9.]*\)$/\1,\2,\3,\4/p'
}

# The GLSL port against the CPU: per case and per rendered frame.
viewer() {
  test_figures "$out/viewer.csv" "its figure, lines" viewer_tests '*' "figure,what,variant,lod_or_worst,mean,p95" \
    '/^figure,/p'
}

# The LOD renderer's map filters on a glossy bumpy sphere: V3's error at 64 px, mean over
# the default views and lights.
filters() {
  local f=$out/map_filters.csv filter
  header "$f" "aplod gen bumpy-sphere --resolution 128 -o s.ply; aplod build s.ply -o s.aplod --roughness 0.15; aplod sweep s.aplod --sizes 64 --variants V3 --filter F --no-images"
  "$aplod" gen bumpy-sphere --resolution 128 -o "$work/s.ply" > /dev/null
  "$aplod" build "$work/s.ply" -o "$work/s.aplod" --roughness 0.15 > /dev/null
  echo "filter,size_px,variant,mean_rel_rmse_interior,rows" >> "$f"
  for filter in box anisotropic trilinear; do
    "$aplod" sweep "$work/s.aplod" --sizes 64 --variants V3 --filter "$filter" --no-images \
      --out "$work/sweep-$filter" --cache "$work/cache" > /dev/null
    python3 - "$work/sweep-$filter/sweep.csv" "$filter" >> "$f" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
mean = sum(float(r["rel_rmse_interior"]) for r in rows) / len(rows)
print(f"{sys.argv[2]},64,V3,{mean:.4f},{len(rows)}")
PY
  done
  echo "figures: $f"
}

# Map selection on the procedural surfaces at their default size and build: per LOD and
# map, the figure measured, the threshold and the decision.
selection() {
  local f=$out/map_selection.csv kind
  header "$f" "aplod gen KIND -o K.ply; aplod build K.ply -o K.aplod (manifest.json: maps[] and skipped[])"
  echo "surface,lod,triangles,map,measured,threshold,kept" >> "$f"
  for kind in plane v-grooves bumpy-sphere two-tone-bumps terrain brushed; do
    "$aplod" gen "$kind" -o "$work/$kind.ply" > /dev/null
    "$aplod" build "$work/$kind.ply" -o "$work/$kind.aplod" > /dev/null
    python3 - "$work/$kind.aplod/manifest.json" "$kind" >> "$f" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
for lod in m["lods"][1:]:
    for entry, kept in [(e, 1) for e in lod["maps"]] + [(s, 0) for s in lod["skipped"]]:
        name = entry.get("name", entry.get("map"))
        measured, threshold = entry.get("measured"), entry.get("threshold")
        fmt = lambda x: "" if x is None else f"{x:.4g}"
        print(f"{sys.argv[2]},{lod['index']},{lod['triangles']},{name},{fmt(measured)},{fmt(threshold)},{kept}")
PY
  done
  echo "figures: $f"
}

# The README's first command's run: aplod demo's wall time.
demo() {
  local f=$out/demo.csv start
  header "$f" "aplod demo --out DIR (its wall time)"
  start=$(date +%s.%N)
  "$aplod" demo --out "$work/demo" > "$work/demo.log"
  echo "figure,seconds" >> "$f"
  echo "demo_wall,$(python3 -c "print(round($(date +%s.%N) - $start, 1))")" >> "$f"
  echo "figures: $f"
}

# --max-memory's model against the measured peak of real builds.
memory() {
  test_figures "$out/memory.csv" "its estimated/measured lines" cli_tests 'Cli.MemoryEstimateBoundsTheMeasuredPeak' \
    "maps,estimated,measured" 's/^--maps \([^:]*\): estimated \(.*\), measured \(.*\)$/\1,\2,\3/p'
  test_figures "$out/memory_sweep_view.csv" "its estimated/measured lines" cli_tests \
    'Cli.SweepAndViewMemoryEstimatesBoundTheirPeaks' "run,estimated,measured" \
    's/^\(sweep at [^:]*\|view [^:]*\): estimated \(.*\), measured \(.*\)$/"\1",\2,\3/p'
}

# sweep_medians NAME FILTER MAIN.csv [LABEL=EXTRA.csv]...: per size, the median relative
# RMSE of V1, V6, V3, V5 from the main sweep and of V6 from each extra one, and the share of
# V3's gain over V1 (V1 - V3) that each V6 gets.
sweep_medians() {
  python3 - "$@" <<'PY'
import csv, statistics, sys
name, filt, main = sys.argv[1:4]
rows = list(csv.DictReader(open(main)))
extra = [(a.split("=", 1)[0], list(csv.DictReader(open(a.split("=", 1)[1])))) for a in sys.argv[4:]]
def median(table, size, variant):
    return statistics.median(float(r["rel_rmse_interior"]) for r in table if float(r["size_px"]) == size and r["variant"] == variant)
for size in sorted({float(r["size_px"]) for r in rows}, reverse=True):
    m = {v: median(rows, size, v) for v in ["V1", "V6", "V3", "V5"]}
    x = [median(t, size, "V6") for _, t in extra]
    lod = next(r["lod"] for r in rows if float(r["size_px"]) == size)
    gain = m["V1"] - m["V3"]
    share = lambda v: f"{(m['V1'] - v) / gain:.2f}" if gain > 0 else "nan"
    cells = [f"{m['V1']:.4f}", f"{m['V6']:.4f}"] + [f"{v:.4f}" for v in x] + [f"{m['V3']:.4f}", f"{m['V5']:.4f}"]
    print(",".join([name, filt, f"{size:g}", lod] + cells + [share(m["V6"])] + [share(v) for v in x]))
PY
}

# The glTF export in a stock engine (V6) against the plain normal map (V1), the moments (V3)
# and the full model (V5): the sweep's median relative RMSE over its default views and
# lights at 64 and 16 px, with the sweep's box filter and with an engine's trilinear one;
# V6 also with the textures from the maps' level 0 and with the KTX2 files' MIP levels.
gltf() {
  local f=$out/gltf.csv
  header "$f" "aplod build MESH -o A.aplod; aplod sweep A.aplod --sizes 64,16 --variants V1,V6,V3,V5 --filter F [--texture-level 0 | --ktx2] (medians over 3 views x 2 lights)"
  echo "mesh,filter,size_px,lod,V1,V6,V6_level0,V6_ktx2,V3,V5,v6_share_of_v3_gain,v6_level0_share,v6_ktx2_share" >> "$f"
  local meshes=() name
  "$aplod" gen bumpy-sphere --resolution 128 -o "$work/bumpy-sphere.ply" > /dev/null
  "$aplod" gen two-tone-bumps --resolution 128 -o "$work/two-tone-bumps.ply" > /dev/null
  meshes+=("$work/bumpy-sphere.ply" "$work/two-tone-bumps.ply")
  local shared=${APLOD_SHARED_DATA:-$root/../shared/data}
  [[ -f $shared/meshes/scans/igea.ply ]] && meshes+=("$shared/meshes/scans/igea.ply")
  for mesh in "${meshes[@]}"; do
    name=$(basename "${mesh%.*}")
    "$aplod" build "$mesh" -o "$work/$name.aplod" --force > /dev/null
    for filter in box trilinear; do
      "$aplod" sweep "$work/$name.aplod" --sizes 64,16 --variants V1,V6,V3,V5 --filter "$filter" \
        --out "$work/$name-$filter" > /dev/null
      for extra in "0:--texture-level 0" "ktx2:--ktx2"; do
        # shellcheck disable=SC2086 # the options are words
        "$aplod" sweep "$work/$name.aplod" --sizes 64,16 --variants V6 --filter "$filter" ${extra#*:} \
          --out "$work/$name-$filter-${extra%%:*}" --cache "$work/$name-$filter/reference-cache" > /dev/null
      done
      sweep_medians "$name" "$filter" "$work/$name-$filter/sweep.csv" "level0=$work/$name-$filter-0/sweep.csv" \
        "ktx2=$work/$name-$filter-ktx2/sweep.csv" >> "$f"
    done
  done
  echo "figures: $f"
  # KHR_materials_anisotropy: V6 with --anisotropy off, on and auto on the surfaces whose
  # normals spread along one axis (the v-grooves' coarse LOD pools grooves of both slopes;
  # the brushed cylinders' texels each see part of one cylinder).
  f=$out/gltf_anisotropy.csv
  header "$f" "aplod sweep A.aplod --sizes 64,16 --variants V1,V6,V3,V5 --filter trilinear --anisotropy off|on|auto (medians over 3 views x 2 lights)"
  echo "mesh,filter,size_px,lod,V1,V6_off,V6_on,V6_auto,V3,V5,v6_off_share,v6_on_share,v6_auto_share" >> "$f"
  "$aplod" gen v-grooves --resolution 32 -o "$work/v-grooves.ply" > /dev/null
  "$aplod" gen brushed --resolution 128 -o "$work/brushed.ply" > /dev/null
  for name in v-grooves brushed; do
    "$aplod" build "$work/$name.ply" -o "$work/$name.aplod" --force --max-atlas 1024 > /dev/null
    for a in off on auto; do
      "$aplod" sweep "$work/$name.aplod" --sizes 64,16 --variants V1,V6,V3,V5 --filter trilinear --anisotropy "$a" \
        --out "$work/$name-$a" --cache "$work/$name-cache" > /dev/null
    done
    sweep_medians "$name" trilinear "$work/$name-off/sweep.csv" "on=$work/$name-on/sweep.csv" \
      "auto=$work/$name-auto/sweep.csv" >> "$f"
  done
  echo "figures: $f"
  # What --anisotropy auto measured on every asset above (the nodes' extras.lobe_error).
  f=$out/gltf_lobe_error.csv
  header "$f" "aplod export A.aplod -o A.glb (--anisotropy auto: extras.lobe_error and the choice per coarse LOD)"
  echo "mesh,lod,triangles,isotropic,anisotropic,extension" >> "$f"
  for asset in "$work"/*.aplod; do
    name=$(basename "${asset%.aplod}")
    "$aplod" export "$asset" -o "$work/$name-auto.glb" > /dev/null
    python3 - "$work/$name-auto.glb" "$name" >> "$f" <<'PY'
import json, struct, sys
data = open(sys.argv[1], "rb").read()
doc = json.loads(data[20:20 + struct.unpack("<I", data[12:16])[0]])
for i, node in enumerate(doc["nodes"]):
    e = node["extras"]
    if "lobe_error" not in e:
        continue
    material = doc["materials"][doc["meshes"][node["mesh"]]["primitives"][0]["material"]]
    on = "KHR_materials_anisotropy" in material.get("extensions", {})
    print(f"{sys.argv[2]},{e['lod']},{e['triangles']},{e['lobe_error']['isotropic']:.4f},"
          f"{e['lobe_error']['anisotropic']:.4f},{'on' if on else 'off'}")
PY
  done
  echo "figures: $f"
  # The isotropic roughness fit's comparison, and three.js against V6 (the browser test).
  test_figures "$out/isotropic_fit.csv" "its isotropic_fit lines" prefilter_tests 'IsotropicFit.*' \
    "a1,a2,angle,mean,geometric-mean,largest,best-alpha2-error" '/^isotropic_fit,a1,/d; s/^isotropic_fit,//p'
  test_figures "$out/anisotropic_fit.csv" "its anisotropic_fit line: a lobe whose alpha_t would be 2" prefilter_tests \
    'AnisotropicRoughness.*' "case,anisotropic,isotropic" 's/^anisotropic_fit,\([a-z]*\),\([0-9.]*\),isotropic,\([0-9.]*\)$/\1,\2,\3/p'
  if [[ -d $build/js/node_modules/three ]]; then
    test_figures "$out/gltf_browser.csv" "three.js in Chromium against the sweep's V6" gltf_tests 'GltfBrowser.*' \
      "case,figure,value" 's/^browser,\([a-z0-9-]*\),\([a-z_]*\),\([0-9.]*\)$/\1,\2,\3/p'
  fi
  # The README's screenshot: three.js in headless Chromium (the test tools of
  # scripts/setup.sh test) drawing LOD 2 of the bumpy sphere's export at 110 px, a size it
  # is used at (133 px and below), enlarged 4x by pixel repetition.
  if [[ -d $build/js/node_modules/three ]]; then
    "$aplod" export "$work/bumpy-sphere.aplod" -o "$work/bumpy-sphere.glb" > /dev/null
    cat > "$work/scene.json" <<JSON
{"glb": "$work/bumpy-sphere.glb", "lod": 2, "width": 128, "height": 128, "frame": 128, "x0": 0, "y0": 0,
 "distance": 4.4, "eye": [0, 1.4, 4.17], "forward": [0, -0.318, -0.948], "up": [0, 0.948, -0.318], "light": [0.6, 0.8, 0.6]}
JSON
    node "$build/js/render.mjs" "$work/scene.json" "$work/three.png" > /dev/null
    # --nosoftwareattrib: no command line (and its paths) in the file's metadata.
    oiiotool --nosoftwareattrib "$work/three.png" --resample 512x512 -o "$root/docs/images/gltf-three.png"
    echo "figures: $root/docs/images/gltf-three.png"
  fi
}

# The sweep against its floor (verify/sweep.h): per mesh, size and variant the median over
# the default views and lights of the 1-ray error, the floor's, their ratio, the converged
# errors and the tone-mapped one; the baseline the accuracy work is measured against.
floor() {
  local f=$out/floor.csv name
  header "$f" "aplod build MESH -o A.aplod; aplod sweep A.aplod --sizes 64,32,16 (medians over 3 views x 2 lights)"
  echo "mesh,size_px,lod,variant,rmse,floor_rmse,ratio,converged_rmse,floor_converged_rmse,tonemapped_rmse,few_pixel_rows" >> "$f"
  "$aplod" gen bumpy-sphere -o "$work/bumpy-sphere.ply" > /dev/null
  "$aplod" gen two-tone-bumps -o "$work/two-tone-bumps.ply" > /dev/null
  "$aplod" gen v-grooves --resolution 32 -o "$work/v-grooves.ply" > /dev/null
  local meshes=("$work/bumpy-sphere.ply" "$work/two-tone-bumps.ply" "$work/v-grooves.ply" "$root/data/cgal/armadillo-52k.off")
  local shared=${APLOD_SHARED_DATA:-$root/../shared/data}
  [[ -f $shared/meshes/scans/igea.ply ]] && meshes+=("$shared/meshes/scans/igea.ply")
  for mesh in "${meshes[@]}"; do
    name=$(basename "${mesh%.*}")
    "$aplod" build "$mesh" -o "$work/$name-floor.aplod" --force --max-atlas 2048 > /dev/null
    "$aplod" sweep "$work/$name-floor.aplod" --sizes 64,32,16 --out "$work/$name-floor" --no-images > /dev/null
    python3 - "$work/$name-floor/sweep.csv" "$name" >> "$f" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for size in sorted({float(r["size_px"]) for r in rows}, reverse=True):
    for variant in sorted({r["variant"] for r in rows}):
        cell = [r for r in rows if float(r["size_px"]) == size and r["variant"] == variant]
        med = lambda key: statistics.median(float(r[key]) for r in cell)
        ratio = statistics.median(float(r["rel_rmse_interior"]) / float(r["floor_rmse"]) for r in cell if float(r["floor_rmse"]) > 0)
        few = sum(r["few_pixels"] == "1" for r in cell)
        print(f"{sys.argv[2]},{size:g},{cell[0]['lod']},{variant},{med('rel_rmse_interior'):.4f},{med('floor_rmse'):.4f},"
              f"{ratio:.2f},{med('converged_rmse'):.4f},{med('floor_converged_rmse'):.4f},{med('tonemapped_rmse'):.4f},{few}")
PY
  done
  echo "figures: $f"
}

# The default --pixel-error, measured at every switch: per tau, each shared scan and the Spot
# is built with it and swept (V5, the default views and lights) just above each level's switch
# size (the level before) and at it (the level itself). A switch that makes V5 worse shows as
# a ratio above 1. Also each level's maps against the full mesh's bytes. References are cached
# in APLOD_REFERENCE_CACHE where set (they depend on the full mesh and the size only).
chain() {
  local f=$out/chain.csv shared=${APLOD_SHARED_DATA:-$root/../shared/data} cache=${APLOD_REFERENCE_CACHE:-$work/cache}
  header "$f" "aplod build MESH -o A.aplod --pixel-error TAU [--min-triangles 100 for the Spot]; aplod sweep A.aplod --sizes D+1,D,... --variants V0,V5 --no-images --converged 0 --floor-samples 1"
  echo "mesh,tau,lod,triangles,switch_px,v5_above,v5_at,ratio,map_bytes_over_full_mesh" >> "$f"
  [[ -d $shared/meshes/scans ]] || { echo "figures: chain needs the shared scans ($shared)" >&2; return 0; }
  local mesh tau name extra
  for tau in 0.125 0.25 0.5 1; do
    for mesh in scans/stanford-bunny.obj scans/armadillo-52k.off scans/horse.ply scans/nefertiti.obj color_uv/spot/spot_triangulated.obj; do
      name=$(basename "${mesh%.*}")
      extra=()
      [[ $name == spot_triangulated ]] && extra=(--min-triangles 100)
      "$aplod" build "$shared/meshes/$mesh" -o "$work/$name-$tau.aplod" --force --pixel-error "$tau" "${extra[@]}" > /dev/null
      local sizes
      sizes=$(python3 -c '
import json, math, sys
m = json.load(open(sys.argv[1]))
print(",".join(str(x) for l in m["lods"][1:] for x in (math.floor(l["switch_size_px"]) + 1, math.floor(l["switch_size_px"])) if x >= 8))' "$work/$name-$tau.aplod/manifest.json")
      [[ -n $sizes ]] || continue
      "$aplod" sweep "$work/$name-$tau.aplod" --sizes "$sizes" --variants V0,V5 --no-images --converged 0 \
        --floor-samples 1 --cache "$cache" --out "$work/$name-$tau" > /dev/null
      python3 - "$work/$name-$tau.aplod/manifest.json" "$work/$name-$tau/sweep.csv" "$name" "$tau" >> "$f" <<'PY'
import csv, json, math, sys
m = json.load(open(sys.argv[1]))
full = m["lods"][0]["mesh_gpu_bytes"]
v5 = {}
for r in csv.DictReader(open(sys.argv[2])):
    if r["variant"] == "V5" and r["few_pixels"] == "0":  # too few pixels to judge: left out
        v5.setdefault((int(r["size_px"]), int(r["lod"])), []).append(float(r["rel_rmse_interior"]))
mean = lambda key: sum(v5[key]) / len(v5[key]) if key in v5 else None
for l in m["lods"][1:]:
    d = math.floor(l["switch_size_px"])
    above, at = mean((d + 1, l["index"] - 1)), mean((d, l["index"]))
    fmt = lambda x: "" if x is None else f"{x:.4f}"
    ratio = f"{at / above:.3f}" if above and at else ""
    print(f"{sys.argv[3]},{sys.argv[4]},{l['index']},{l['triangles']},{l['switch_size_px']:.1f},{fmt(above)},{fmt(at)},{ratio},{l['map_gpu_bytes'] / full:.2f}")
PY
    done
  done
  echo "figures: $f"
}

# The pictures of the README's section for the people who use aplod: the bundled Armadillo
# built as the demo builds it, its report's verdicts and LOD panels as Chromium shows them,
# and the viewer's split view (the full mesh left, LOD 2 right), whole and at 32 px magnified.
pictures() {
  local asset=$work/armadillo.aplod browser
  browser=$(command -v chromium || command -v chromium-browser || true)
  [[ -n $browser ]] || { echo "figures: pictures needs Chromium (Debian package chromium)" >&2; return 1; }
  "$aplod" build "$root/data/cgal/armadillo-52k.off" -o "$asset" --up y --min-triangles 500 > /dev/null
  "$aplod" sweep "$asset" --sizes 256,64,16 --view 30:20 --view 200:10 --light 60:45 --out "$work/sweep" > /dev/null
  local chrome=("$browser" --headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking
    --disable-component-update --disable-sync --user-data-dir="$work/profile" --hide-scrollbars)
  # Where the verdicts start on the page (a copy of it beside it that writes the offset into
  # the DOM Chromium dumps), then the page from there, 1200 x 1000 pixels of it.
  sed 's|</body>|<script>addEventListener("load",()=>{document.body.dataset.top=document.getElementById("verdicts").offsetTop})</script></body>|' \
    "$work/sweep/index.html" > "$work/sweep/probe.html"
  local top
  top=$("${chrome[@]}" --window-size=1200,1000 --dump-dom "file://$work/sweep/probe.html" 2> /dev/null | sed -n 's/.*data-top="\([0-9]*\)".*/\1/p')
  [[ -n $top ]] || { echo "figures: no verdicts in the report" >&2; return 1; }
  "${chrome[@]}" --window-size=1200,$((top + 1010)) --screenshot="$work/page.png" "file://$work/sweep/index.html" \
    > /dev/null 2>&1
  oiiotool --nosoftwareattrib "$work/page.png" --cut "1200x1000+0+$((top - 10))" \
    -o "$root/docs/images/report-verdicts-panels.png"
  echo "figures: $root/docs/images/report-verdicts-panels.png"
  "$aplod" view "$asset" --lod 2 --split --size 32 --width 48 --height 48 --view 30:20 --light 60:45 \
    --screenshot "$work/split.png" > /dev/null
  oiiotool --nosoftwareattrib "$work/split.png" --resize:filter=box 384x384 -o "$work/split-big.png"
  "$aplod" view "$asset" --lod 2 --split --width 640 --height 400 --view 30:20 --light 60:45 \
    --screenshot "$work/split-full.png" > /dev/null
  oiiotool --nosoftwareattrib "$work/split-full.png" "$work/split-big.png" --mosaic:pad=8 2x1 \
    -o "$root/docs/images/viewer-split.png"
  echo "figures: $root/docs/images/viewer-split.png"
}

# aplod batch over 20 generated props (bumpy spheres, terrains and two-tone bumps of 19k to
# 43k triangles, seeds 1-20): on this machine with --jobs 1 and 2 (one thread a build) and
# --jobs 1 with two threads, a rerun with nothing to do, and as a Slurm array (2 tasks at
# once, one CPU each; one asset a task, then 5) on a one-node cluster of its own (tests/pipeline/slurm_cluster.sh;
# needs slurm-wlm, munge and root, else that row is left out). Per run: the wall time, the
# builds' own seconds (batch.csv), and the overhead per asset: the wall time times the
# builds at once, less the builds' seconds, over the assets.
batch() {
  local f=$out/batch.csv meshes=$work/batch-meshes i kind res
  mkdir -p "$meshes"
  for i in $(seq 0 19); do
    case $((i % 3)) in
      0) kind=bumpy-sphere res=$((80 + 2 * i)) ;;
      1) kind=terrain res=$((100 + 2 * i)) ;;
      2) kind=two-tone-bumps res=$((100 + i)) ;;
    esac
    "$aplod" gen "$kind" --resolution "$res" --seed $((i + 1)) -o "$meshes/prop-$(printf %02d "$i")-$kind.ply" > /dev/null
  done
  header "$f" "scripts/figures.sh batch: aplod batch over 20 generated meshes (19k-43k triangles; the script says which)"
  echo "run,assets,built,at_once,threads,wall_seconds,build_seconds,overhead_seconds_per_asset,first_build_after_seconds,report_after_last_build_seconds,assets_per_hour,source_bytes_per_asset,output_bytes_per_asset,output_files_per_asset,mean_peak_mib" >> "$f"
  # row NAME AT_ONCE THREADS WALL DIR MESHES START: one line of the file from DIR/batch.csv and
  # DIR/status (the builds' start and end times against the run's START and end).
  row() {
    python3 - "$@" >> "$f" <<'PY'
import csv, os, sys
import json
name, at_once, threads, wall, d = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
start = float(sys.argv[7])
rows = list(csv.DictReader(open(os.path.join(d, "batch.csv"))))
status = [json.load(open(os.path.join(d, "status", r["asset"] + ".json"))) for r in rows]
built_status = [s for s in status if s["state"] == "ok"]
first = min((s["started"] for s in built_status), default=start) - start
tail = start + wall - max((s["finished"] for s in built_status), default=start + wall)
def count(p):
    if os.path.isfile(p): return 1
    return sum(len(fs) for _, _, fs in os.walk(p))
files = sum(count(os.path.join(d, r["asset"] + ".aplod")) + 4 for r in rows) / len(rows)  # + GLB, thumbnail, status, log
built = [r for r in rows if r["status"] == "ok"]
build = sum(float(r["seconds"]) for r in built)
src = sum(os.path.getsize(os.path.join(sys.argv[6], f)) for f in os.listdir(sys.argv[6])) / len(rows)
def size(p):
    if os.path.isfile(p): return os.path.getsize(p)
    return sum(os.path.getsize(os.path.join(a, f)) for a, _, fs in os.walk(p) for f in fs)
out = sum(size(os.path.join(d, r["asset"] + ".aplod")) + size(os.path.join(d, r["asset"] + ".glb")) +
          size(os.path.join(d, "thumbs", r["asset"] + ".png")) for r in rows) / len(rows)
peak = sum(float(r["peak_mib"]) for r in built) / max(1, len(built))
overhead = (wall * at_once - build) / len(rows)
print(f"{name},{len(rows)},{len(built)},{at_once},{threads},{wall:.2f},{build:.2f},{overhead:.3f},{first:.2f},{tail:.2f},"
      f"{3600 * len(rows) / wall:.0f},{src:.0f},{out:.0f},{files:.1f},{peak:.1f}")
PY
  }
  local start wall
  for run in "local-j1-t1 1 1" "local-j2-t1 2 1" "local-j1-t2 1 2"; do
    set -- $run
    start=$(date +%s.%N)
    "$aplod" batch "$meshes" -o "$work/$1" --jobs "$2" --threads "$3" > "$work/$1.log"
    wall=$(echo "$(date +%s.%N) - $start" | bc)
    row "$1" "$2" "$3" "$wall" "$work/$1" "$meshes" "$start"
  done
  start=$(date +%s.%N)
  "$aplod" batch "$meshes" -o "$work/local-j2-t1" --jobs 2 --threads 1 > "$work/rerun.log"
  wall=$(echo "$(date +%s.%N) - $start" | bc)
  row rerun-nothing-to-do 2 1 "$wall" "$work/local-j2-t1" "$meshes" "$start"
  if [[ $(id -u) -eq 0 ]] && command -v slurmctld > /dev/null && command -v munged > /dev/null; then
    cluster=$work/cluster  # global: the EXIT trap stops it
    chmod 755 "$work"  # mktemp's 0700 keeps the munge user out of its socket's folder
    "$root/tests/pipeline/slurm_cluster.sh" start "$cluster"
    trap '"$root/tests/pipeline/slurm_cluster.sh" stop "$cluster"; rm -rf "$work"' EXIT
    export SLURM_CONF=$cluster/slurm.conf
    local gather chunk
    for chunk in 1 5; do
      start=$(date +%s.%N)
      "$aplod" batch "$meshes" -o "$work/slurm-$chunk" --scheduler slurm --jobs 2 --threads 1 --chunk "$chunk" \
        > "$work/slurm-$chunk.log"
      gather=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["gather_job"])' "$work/slurm-$chunk/batch.json")
      until scontrol show job -o "$gather" | grep -qE 'JobState=(COMPLETED|FAILED)'; do sleep 0.2; done
      wall=$(echo "$(date +%s.%N) - $start" | bc)
      row "slurm-2-tasks-t1-chunk$chunk" 2 1 "$wall" "$work/slurm-$chunk" "$meshes" "$start"
    done
    "$root/tests/pipeline/slurm_cluster.sh" stop "$cluster"
    unset SLURM_CONF
  else
    echo "figures: batch: no Slurm row (needs root, slurm-wlm and munge)" >&2
  fi
  echo "figures: $f"
}

what=("$@")
((${#what[@]})) || what=(all)
for w in "${what[@]}"; do
  case "$w" in
    all) bench; micro; oracle; viewer; filters; selection; demo; memory; gltf; floor; chain; pictures; batch ;;
    bench|engines|micro|oracle|viewer|filters|selection|demo|memory|gltf|floor|chain|pictures|batch) "$w" ;;
    *) echo "usage: scripts/figures.sh [all|bench|engines|micro|oracle|viewer|filters|selection|demo|memory|gltf|floor|chain|pictures|batch]..." >&2; exit 2 ;;
  esac
done

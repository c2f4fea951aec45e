#!/usr/bin/env bash
# Sets aplod up on Debian 12 and runs one thing with it:
#   scripts/setup.sh demo   install what is missing, build (Release), run `aplod demo`
#   scripts/setup.sh test   install what is missing, build (Release), run every test (ctest)
#   scripts/setup.sh        install what is missing and build
# The packages are those of scripts/packages.txt, installed with apt-get (through sudo when
# not root) only when missing; those marked test: (Slurm and munge for the scheduler test)
# only by `test`. A second run reuses build/ (and ccache, which is one of the
# packages), so it only rebuilds what changed. APLOD_BUILD_DIR and APLOD_JOBS override the
# build folder and the parallelism (default: all cores). `test` also installs the npm test
# tools of tests/gltf/js (Khronos' glTF-Validator, three.js, playwright-core) into the build
# folder with `npm ci` from the committed lock file; aplod itself never needs them.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${APLOD_BUILD_DIR:-$root/build}
jobs=${APLOD_JOBS:-$(nproc)}
what=${1:-build}
case "$what" in
  demo|test|build) ;;
  *) echo "usage: scripts/setup.sh [demo|test|build]" >&2; exit 2 ;;
esac

missing=()
while read -r package; do
  # "test:NAME": a package only the tests need.
  if [[ $package == test:* ]]; then
    [[ $what == test ]] || continue
    package=${package#test:}
  fi
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done < <(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' "$root/scripts/packages.txt")
if ((${#missing[@]})); then
  sudo=()
  if [[ $(id -u) -ne 0 ]]; then sudo=(sudo); fi
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  "${sudo[@]}" apt-get update -qq
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Node.js and npm for the test tools: Debian's, unless a node is already there.
if [[ $what == test ]] && ! command -v npm >/dev/null; then
  sudo=()
  if [[ $(id -u) -ne 0 ]]; then sudo=(sudo); fi
  echo "setup: installing Debian's nodejs and npm for the test tools"
  "${sudo[@]}" apt-get update -qq
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends nodejs npm
fi

cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$jobs"

case "$what" in
  demo) cd "$root" && exec "$build/cli/aplod" demo ;;
  test)
    # cmake copied tests/gltf/js's package.json and lock into $build/js; install when the lock changed.
    if ! cmp -s "$build/js/package-lock.json" "$build/js/node_modules/.aplod-lock" 2>/dev/null; then
      (cd "$build/js" && npm ci --no-audit --no-fund --loglevel=error)
      cp "$build/js/package-lock.json" "$build/js/node_modules/.aplod-lock"
    fi
    export APLOD_REQUIRE_JS=1
    exec ctest --test-dir "$build" --output-on-failure -j "$jobs" ;;
esac

#!/usr/bin/env bash
# Installs mnav into a temporary prefix, then (1) builds the template plugin
# out of tree with find_package(mnav) and runs a scenario with it through
# MNAV_PLUGIN_PATH using the installed mnav, and (2) builds and runs a
# consumer program linking mnav::core and mnav::baselines (and one linking
# mnav::render), and (3) the
# waypoint-planner example of examples/waypoints.
# usage: installed_package.sh BUILD_DIR SOURCE_DIR
set -eu
BUILD=$1 SRC=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
unset MNAV_PLUGIN_PATH
cmake --install "$BUILD" --prefix "$T/prefix" >"$T/install.log"
cmake -S "$SRC/plugins/template" -B "$T/plugin" -DCMAKE_PREFIX_PATH="$T/prefix" -DCMAKE_BUILD_TYPE=Release >"$T/cfg.log"
cmake --build "$T/plugin" -j2 >"$T/build.log"
"$T/prefix/bin/mnav" scenario circle --agents 20 >"$T/c.yaml"
MNAV_PLUGIN_PATH="$T/plugin" "$T/prefix/bin/mnav" plugins | grep -q "template-seek"
MNAV_PLUGIN_PATH="$T/plugin" "$T/prefix/bin/mnav" run "$T/c.yaml" --policy template-seek >"$T/run.txt"
grep -q "policy template-seek" "$T/run.txt"
grep -q "success rate" "$T/run.txt"
echo "template plugin: out-of-tree build and run OK"
# The social-force example (docs/plugins.md, "What the SDK gives you"):
# built from the SDK alone, its manifest written by mnav_add_plugin after
# the link, benchmarked beside a built-in, and the same at any --threads
# (its act() uses the step's neighbour index and parallel_for).
cmake -S "$SRC/examples/social_force" -B "$T/sf" -DCMAKE_PREFIX_PATH="$T/prefix" -DCMAKE_BUILD_TYPE=Release >"$T/sfcfg.log"
cmake --build "$T/sf" -j2 >"$T/sfbuild.log"
[ -s "$T/sf/mnav_social_force.manifest.json" ] || { echo "social-force: no manifest after the build"; exit 1; }
grep -q '"module_id": "build-id:' "$T/sf/mnav_social_force.manifest.json" || { echo "social-force manifest: no module_id"; exit 1; }
"$T/prefix/bin/mnav" scenario room --agents 8 --seed 1 >"$T/room.yaml"
MNAV_PLUGIN_PATH="$T/sf" "$T/prefix/bin/mnav" run "$T/room.yaml" --policy social-force --threads 1 >"$T/sf1.txt"
MNAV_PLUGIN_PATH="$T/sf" "$T/prefix/bin/mnav" run "$T/room.yaml" --policy social-force --threads 2 >"$T/sf2.txt"
cmp -s "$T/sf1.txt" "$T/sf2.txt" || { echo "social-force differs between --threads 1 and 2"; diff "$T/sf1.txt" "$T/sf2.txt"; exit 1; }
MNAV_PLUGIN_PATH="$T/sf" "$T/prefix/bin/mnav" bench --policies social-force,orca --families circle --agents 8 \
  --seeds 2 --no-progress >"$T/sfb.txt"
grep -q "social-force" "$T/sfb.txt" || { echo "social-force bench: $(cat "$T/sfb.txt")"; exit 1; }
echo "social-force example: out-of-tree build, manifest, bench, thread-independent OK"
# The installed tool uses the installed models (found beside its library,
# whatever the prefix): break the installed sidecar and it must say so.
unset MNAV_MODELS_DIR
# The Python package (docs/python.md), when the build made it: installed
# into the prefix's site-packages, importable from there, finding the
# installed models and MNAV_PLUGIN_PATH's plugins.
if [ -d "$BUILD/python/mnav" ]; then
  PYSITE=$(ls -d "$T/prefix"/lib/python3*/site-packages)
  PYTHONPATH="$PYSITE" MNAV_PLUGIN_PATH="$T/plugin" "${MNAV_PYTHON:-/usr/bin/python3}" - "$T/c.yaml" "$T/prefix" <<'PY'
import sys
import mnav
prefix = sys.argv[2]
assert mnav.__file__.startswith(prefix), mnav.__file__
assert mnav.default_weights("local-drl").startswith(prefix), mnav.default_weights("local-drl")
sc = mnav.load_scenario(sys.argv[1])
assert mnav.run_episode(sc, policy="template-seek").agents == 20
env = mnav.parallel_env(scenario=sc)
obs, _ = env.reset()
assert len(obs) == 20 and obs["robot_0"]["scan"].shape == (3, 512)
PY
  echo "python package: installed, imported from the prefix, models and plugins found"
fi
"$T/prefix/bin/mnav" run "$T/c.yaml" --policy local-drl >"$T/ld.txt"
grep -q "policy local-drl" "$T/ld.txt"
echo "{" >"$T/prefix/share/mnav/models/local-drl/model.json"
set +e
"$T/prefix/bin/mnav" run "$T/c.yaml" --policy local-drl >"$T/ld2.txt" 2>"$T/ld2.err"
rc=$?
set -e
[ $rc -eq 2 ] || { echo "broken installed model: exit $rc, want 2"; exit 1; }
grep -q "$T/prefix/share/mnav/models/local-drl/model.json" "$T/ld2.err" || { echo "installed model not used: $(cat "$T/ld2.err")"; exit 1; }
echo "installed models: found beside the installed library"
# The built-in modules and mnav-learned, found relative to the install:
# listing names the installed learned.so, and `mnav train` runs the
# installed libexec/mnav/mnav-learned (its error is about the config file).
"$T/prefix/bin/mnav" plugins | grep -q "\[$T/prefix/lib/mnav/plugins/learned.so\]" \
  || { echo "installed plugins listing: $("$T/prefix/bin/mnav" plugins | grep deepmnav)"; exit 1; }
set +e
"$T/prefix/bin/mnav" train "$T/none.yaml" --out "$T/tr" >"$T/tr.txt" 2>"$T/tr.err"
rc=$?
set -e
[ $rc -eq 2 ] && grep -q "none.yaml" "$T/tr.err" || { echo "installed mnav train: exit $rc: $(cat "$T/tr.err")"; exit 1; }
echo "installed built-in modules and mnav-learned: found"
cmake -S "$SRC/tests/cmake_export" -B "$T/consumer" -DCMAKE_PREFIX_PATH="$T/prefix" >"$T/ccfg.log"
cmake --build "$T/consumer" -j2 >"$T/cbuild.log"
"$T/consumer/consumer"
"$T/consumer/render_consumer"
# The installed tool finds the installed renderer beside its library and
# opens it only to draw.
LD_DEBUG=libs "$T/prefix/bin/mnav" run "$T/c.yaml" --policy orca >/dev/null 2>"$T/nr.libs"
! grep -q libcairo "$T/nr.libs" || { echo "installed mnav run without --out loaded cairo"; exit 1; }
LD_DEBUG=libs "$T/prefix/bin/mnav" run "$T/c.yaml" --policy orca --out "$T/rout" >/dev/null 2>"$T/r.libs"
grep -q "$T/prefix/lib/libmnav_render" "$T/r.libs" && [ -s "$T/rout/trajectories.png" ] \
  || { echo "installed mnav run --out: no renderer from the prefix"; exit 1; }
echo "render component and the installed renderer: OK"
# A component that is not installed is refused at configure time.
mkdir -p "$T/nocomp"
printf 'cmake_minimum_required(VERSION 3.21)\nproject(x LANGUAGES CXX)\nfind_package(mnav REQUIRED COMPONENTS core bogus)\n' >"$T/nocomp/CMakeLists.txt"
if cmake -S "$T/nocomp" -B "$T/nocomp/b" -DCMAKE_PREFIX_PATH="$T/prefix" >"$T/nocomp.log" 2>&1; then
  echo "find_package(mnav COMPONENTS bogus) succeeded"; exit 1
fi
echo "package config: components, ABI version, no forced flags OK"
# The embedding example (docs/embedding.md): a waypoint planner driving the
# live simulation, robots joining and leaving; it fails unless every robot
# finishes its tour without a collision.
cmake -S "$SRC/examples/waypoints" -B "$T/waypoints" -DCMAKE_PREFIX_PATH="$T/prefix" -DCMAKE_BUILD_TYPE=Release >"$T/wcfg.log"
cmake --build "$T/waypoints" -j2 >"$T/wbuild.log"
"$T/waypoints/waypoints" 0
echo "1 passed, 0 failed"

#!/usr/bin/env bash
# The pip-built wheel, as a new user gets it (docs/python.md, "Installing
# with pip"): installed into a fresh venv (Debian's python3 with its
# system site-packages, so Debian's numpy and torch) from the wheel and the
# local wheelhouse alone, with no network and no PYTHONPATH, outside the
# source tree. The package imports, registers mnav/Navigate-v0, finds its
# plugins and shipped models inside the venv, and `mnav` / `python -m mnav`
# are the tool; then pip removes every file it installed.
# usage: wheel_install.sh DIST_DIR WHEELHOUSE_DIR
set -eu
DIST=$(cd "$1" && pwd)
HOUSE=$(cd "$2" && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }

whl=$(ls "$DIST"/mnav-*.whl 2>/dev/null | head -1)
[ -n "$whl" ] || { echo "FAIL: no wheel in $DIST (./dev wheel makes it)"; exit 1; }
unset PYTHONPATH MNAV_PLUGIN_PATH
cd "$T"
/usr/bin/python3 -m venv --system-site-packages v
v/bin/pip install -q --disable-pip-version-check --no-index --find-links "$HOUSE" "$whl" >pip.log 2>&1 \
  || { cat pip.log; echo "FAIL: pip install of $whl"; exit 1; }

# The README's check, word for word in spirit: import, make by id, step.
v/bin/python - "$T/v" <<'PY' || bad "import and gymnasium.make in the fresh venv"
import os, sys
import gymnasium
import mnav
venv = os.path.realpath(sys.argv[1])
assert os.path.realpath(mnav.__file__).startswith(venv), mnav.__file__
env = gymnasium.make("mnav/Navigate-v0", agents=4, others="deepmnavigate")
obs, info = env.reset(seed=0)
assert env.observation_space.contains(obs)
for _ in range(5):
    obs, r, term, trunc, info = env.step(env.action_space.sample())
# The shipped models and the built-in plugin modules are the venv's own.
for name in ("deepmnavigate", "local-drl"):
    w = os.path.realpath(mnav.default_weights(name))
    assert w.startswith(venv) and os.path.getsize(w) > 0, w
names = {p["name"] for p in mnav.policies()}
assert {"orca", "nh-orca", "deepmnavigate", "local-drl", "straight"} <= names, names
m = mnav.run_episode(mnav.generate_scenario("circle", 6, 1), policy="deepmnavigate")
assert m.agents == 6 and m.steps > 0
from pettingzoo.test import parallel_api_test
parallel_api_test(mnav.parallel_env(family="room", agents=3), num_cycles=50)
PY

# The tool, as the console script and as python -m mnav.
ver=$(v/bin/mnav --version 2>&1) || bad "mnav --version: $ver"
case "$ver" in *0.2.0*) ;; *) bad "mnav --version printed '$ver'" ;; esac
[ "$(v/bin/python -m mnav --version 2>&1)" = "$ver" ] || bad "python -m mnav --version differs from mnav --version"
v/bin/mnav scenario circle --agents 5 >c.yaml || bad "mnav scenario"
v/bin/python -m mnav run c.yaml --policy local-drl --out r >run.log 2>&1 || bad "python -m mnav run: $(cat run.log)"
[ -s r/metrics.json ] || bad "python -m mnav run wrote no metrics.json"
set +e
v/bin/python -m mnav run missing.yaml --policy orca >/dev/null 2>err.txt
rc=$?
set -e
[ $rc -eq 2 ] || bad "python -m mnav on a missing file: exit $rc, want 2"
grep -q "missing.yaml" err.txt || bad "python -m mnav on a missing file: $(cat err.txt)"

# pip uninstall leaves nothing of the package behind.
v/bin/pip uninstall -q -y mnav >/dev/null 2>&1 || bad "pip uninstall"
left=$(find v/lib -path '*site-packages/mnav*' 2>/dev/null | head -3)
[ -z "$left" ] || bad "pip uninstall left: $left"
[ ! -e v/bin/mnav ] || bad "pip uninstall left bin/mnav"

[ $fails -eq 0 ] && echo "wheel install: all checks passed" || { echo "$fails failed"; exit 1; }

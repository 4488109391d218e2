#!/bin/sh
# tests/apps/installed_ffmpc.sh BUILD_DIR SOURCE_DIR
# Installs the build into a temporary prefix outside both trees, then runs what a user runs with
# the installed ffmpc only: `run` of a shipped config by name, `plot`, `view`, a 2-run `study` and
# its `view`, `inspect`, a name that is no config, and ffmpc.run from the installed Python
# package. The source and build trees are hidden for those commands behind
# empty tmpfs mounts in a private mount namespace (unshare), so anything found there fails.
set -eu
build=$(cd "$1" && pwd -P)
source=$(cd "$2" && pwd -P)

if ! unshare -rm true 2>/dev/null; then
  echo "skipped: needs unprivileged user and mount namespaces (unshare -rm) to hide the trees"
  exit 77
fi

T=$(mktemp -d "${TMPDIR:-/tmp}/ffmpc-installed.XXXXXX")
trap 'rm -rf "$T"' EXIT
cmake --install "$build" --prefix "$T/prefix" >"$T/install.log"
mkdir "$T/work"

# Runs as an unprivileged "root" of its own namespace; the mounts vanish with it.
unshare -rm sh -eu -s "$T" "$build" "$source" <<'EOF'
T=$1
for tree in "$2" "$3"; do
  if [ -d "$tree" ]; then mount -t tmpfs -o ro none "$tree"; fi
done
if [ -e "$3/CMakeLists.txt" ] || [ -e "$2/CMakeCache.txt" ]; then
  echo "FAIL: the trees are still visible"; exit 1
fi
ffmpc=$T/prefix/bin/ffmpc
cd "$T/work"
export MPLCONFIGDIR="$T/work/mpl" CYCLONEDDS_URI="file://$T/prefix/share/ffmpc/configs/cyclonedds/loopback.xml"
unset FFMPC_PLOT_SCRIPT FFMPC_PLUGIN_PATH FFMPC_PYTHON

"$ffmpc" run polishing_force_feedback --set plant.duration=1 --out r >run.txt
grep -q "1.000 s simulated" run.txt || { echo "FAIL: run"; cat run.txt; exit 1; }

"$ffmpc" plot r
for f in force.png position_error.png solver.png; do
  [ -s "r/$f" ] || { echo "FAIL: plot wrote no r/$f"; ls r; exit 1; }
done

# The replay page, its sources embedded in the binary and three.js from libjs-three; the run's
# relative robot.urdf falls back to the installed robot.
"$ffmpc" view r >view.txt 2>&1 || { echo "FAIL: view"; cat view.txt; exit 1; }
for f in index.html data.js replay.js plot.js viewer.css three/three.min.js three/OrbitControls.js; do
  [ -s "r/view/$f" ] || { echo "FAIL: view wrote no r/view/$f"; ls r/view; exit 1; }
done
grep -q "robots/iiwa14_ft_shell.urdf" r/view/data.js ||
  { echo "FAIL: the replay names no robot"; cat view.txt; exit 1; }

cat >study.toml <<TOML
[study]
pid = [true]
seeds = [3, 5]
tilts_deg = [0.0]
set = ["plant.duration=0.5"]
threads = 2

[[study.variant]]
name = "force_feedback"
config = "$T/prefix/share/ffmpc/configs/polishing_force_feedback.toml"
TOML
"$ffmpc" study study.toml --out s >study.txt
grep -q "^2 runs" study.txt || { echo "FAIL: study"; cat study.txt; exit 1; }
[ -s s/study.json ] || { echo "FAIL: no s/study.json"; exit 1; }
"$ffmpc" view s >view_study.txt 2>&1 && [ -s s/view/index.html ] && [ -s s/view/study.js ] ||
  { echo "FAIL: view of the study"; cat view_study.txt; exit 1; }

"$ffmpc" inspect --urdf "$T/prefix/share/ffmpc/robots/iiwa14_ft_shell.urdf" >inspect.txt
[ -s inspect.txt ] || { echo "FAIL: inspect printed nothing"; exit 1; }

if "$ffmpc" run no_such_config 2>bad.txt; then echo "FAIL: an unknown config ran"; exit 1; fi
grep -q "polishing_force_feedback" bad.txt ||
  { echo "FAIL: the error does not list the shipped configs"; cat bad.txt; exit 1; }

# The Python package, when built: from the install alone, a shipped config by name with the
# installed plugins.
site=$(ls -d "$T"/prefix/lib/python3*/dist-packages 2>/dev/null || true)
if [ -n "$site" ] && [ -d "$site/ffmpc" ]; then
  PYTHONPATH="$site" /usr/bin/python3 -c "
import ffmpc
run = ffmpc.run('polishing_force_feedback', set={'plant.duration': 0.5}, out='py')
assert run.summary['completed'] and len(run.log) == run.summary['plant_cycles'], run.summary
print('python', ffmpc.__version__, run.folder)" >python.txt ||
    { echo "FAIL: the installed Python package"; cat python.txt; exit 1; }
fi
echo "installed ffmpc: run, plot, view, study, inspect, the unknown-config error and Python all passed"
EOF

#!/bin/sh
# tests/package/deb_package.sh BUILD_DIR "PLUGIN;PLUGIN;..."
# Builds the .deb of BUILD_DIR with cpack, then checks it as a Debian user meets it: the control
# fields, the files (binary, libraries, every plugin of the build, share/ffmpc, man page,
# completion, CMake package, copyright, changelog), `apt-get install --simulate` resolves its
# dependencies, the binary of an extracted root runs `ffmpc plugins` and a 1 s run on its own
# files only, and lintian reports no error. A native or sanitizer build must be refused instead.
set -eu
build=$(cd "$1" && pwd -P)
plugins=$(echo "$2" | tr ';' ' ')
T=$(cd "$(mktemp -d "${TMPDIR:-/tmp}/ffmpc-deb.XXXXXX")" && pwd -P)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
t0=$(date +%s)
step() { echo "$1 ($(($(date +%s) - t0)) s)"; }
cache() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }

arch=$(cache FFMPC_ARCH)
if [ "$arch" = native ] || [ "$(cache FFMPC_SANITIZE)" = ON ]; then
  if (cd "$build" && cpack -G DEB -B "$T/pkg") >"$T/cpack.log" 2>&1; then
    fail "cpack packaged a build with FFMPC_ARCH=$arch FFMPC_SANITIZE=$(cache FFMPC_SANITIZE)"
  fi
  grep -q "refusing to package" "$T/cpack.log" || { cat "$T/cpack.log"; fail "cpack's error"; }
  echo "skipped: cpack refuses this build (FFMPC_ARCH=$arch, FFMPC_SANITIZE=$(cache FFMPC_SANITIZE)), as it must; the package itself is tested in a portable build (-DFFMPC_ARCH=x86-64-v3)"
  exit 77
fi
for tool in cpack dpkg-deb dpkg-shlibdeps apt-get lintian; do
  command -v "$tool" >/dev/null ||
    { echo "skipped: $tool is missing (scripts/bootstrap installs it)"; exit 77; }
done

(cd "$build" && cpack -G DEB -B "$T/pkg") >"$T/cpack.log" 2>&1 || { cat "$T/cpack.log"; fail "cpack"; }
version=$(cache CMAKE_PROJECT_VERSION)
deb=$T/pkg/ffmpc_${version}_$(dpkg --print-architecture).deb
[ -f "$deb" ] || { ls "$T/pkg"; fail "no $deb"; }
step "built $(basename "$deb"), $(du -k "$deb" | cut -f1) KiB"

field() { dpkg-deb --field "$deb" "$1"; }
[ "$(field Package)" = ffmpc ] || fail "Package: $(field Package)"
[ "$(field Version)" = "$version" ] || fail "Version: $(field Version), not $version"
[ "$(field Section)" = science ] || fail "Section: $(field Section)"
field Maintainer | grep -qE '^[^<]+ <[^@>]+@[^>]+>$' || fail "Maintainer: $(field Maintainer)"
field Description | grep -q "force-feedback" || fail "Description: $(field Description)"
homepage=$(cache FFMPC_PACKAGE_HOMEPAGE)
[ "$(field Homepage)" = "$homepage" ] || fail "Homepage: '$(field Homepage)', not '$homepage'"
# The runtime libraries as dpkg-shlibdeps found them, and what no ELF file records.
for dependency in libc6 libstdc++6 libfmt9 libtomlplusplus3 liburdfdom-model python3-matplotlib; do
  field Depends | tr ',' '\n' | grep -q "^ *$dependency" ||
    fail "Depends has no $dependency: $(field Depends)"
done
field Recommends | grep -q libeigen3-dev || fail "Recommends: $(field Recommends)"

dpkg-deb --contents "$deb" | awk '{ print $6 }' | sed 's|^\./|/|' >"$T/contents.txt"
has() { grep -qx "$1" "$T/contents.txt" || fail "the package has no $1"; }
has /usr/bin/ffmpc
has /usr/lib/libffmpc_core.so.0
for plugin in $plugins; do has "/usr/lib/ffmpc/plugins/ffmpc_plugin_$plugin.so"; done
has /usr/share/ffmpc/configs/polishing_force_feedback.toml
has /usr/share/ffmpc/configs/cyclonedds/loopback.xml
has /usr/share/ffmpc/robots/iiwa14_ft_shell.urdf
has /usr/share/ffmpc/scripts/plot_run.py
has /usr/share/man/man1/ffmpc.1.gz
has /usr/share/bash-completion/completions/ffmpc
has /usr/lib/cmake/ffmpc/ffmpcConfig.cmake
has /usr/lib/cmake/ffmpc/ffmpcTargets.cmake
has /usr/lib/cmake/ffmpc/ffmpc_plugin.cmake
has /usr/include/ffmpc/plugin/abi.hpp
has /usr/share/doc/ffmpc/copyright
has /usr/share/doc/ffmpc/changelog.gz
if grep -v '^/usr' "$T/contents.txt" | grep -qv '^/$'; then fail "files outside /usr"; fi
step "control fields and $(wc -l <"$T/contents.txt") files checked"

apt-get install --simulate "$deb" >"$T/apt.txt" 2>&1 || { cat "$T/apt.txt"; fail "apt-get"; }
grep -q "^Inst ffmpc " "$T/apt.txt" || { cat "$T/apt.txt"; fail "apt-get would not install it"; }
step "apt-get install --simulate resolves"

# The extracted root's binary must use its own libraries, plugins and configs only.
dpkg-deb -x "$deb" "$T/root"
ffmpc=$T/root/usr/bin/ffmpc
for lib in $(ldd "$ffmpc" | awk '/libffmpc_/ { print $3 }'); do
  case $(readlink -f "$lib") in
    "$T/root/usr/lib/"*) ;;
    *) ldd "$ffmpc"; fail "$lib resolves outside the extracted root" ;;
  esac
done
unset FFMPC_PLUGIN_PATH FFMPC_PLOT_SCRIPT FFMPC_PYTHON
"$ffmpc" plugins >"$T/plugins.txt" 2>&1 || { cat "$T/plugins.txt"; fail "ffmpc plugins"; }
for plugin in $plugins; do
  grep -q "$T/root/usr/lib/ffmpc/plugins/ffmpc_plugin_$plugin.so" "$T/plugins.txt" ||
    { cat "$T/plugins.txt"; fail "ffmpc plugins does not list $plugin from the root"; }
done
if grep -q "$build" "$T/plugins.txt"; then cat "$T/plugins.txt"; fail "plugins from $build"; fi
mkdir "$T/work"
(cd "$T/work" &&
  CYCLONEDDS_URI="file://$T/root/usr/share/ffmpc/configs/cyclonedds/loopback.xml" \
  "$ffmpc" run polishing_force_feedback --set plant.duration=1 --out r --progress none) \
  >"$T/run.txt" 2>&1 || { cat "$T/run.txt"; fail "ffmpc run"; }
grep -q "1.000 s simulated" "$T/run.txt" || { cat "$T/run.txt"; fail "the run's output"; }
step "ffmpc plugins lists $(echo "$plugins" | wc -w) plugins and a 1 s run passes from the extracted root"

lintian --fail-on error "$deb" >"$T/lintian.txt" 2>&1 || { cat "$T/lintian.txt"; fail "lintian"; }
step "lintian: no error; $(grep -c '^W: ' "$T/lintian.txt" || true) warnings"
sed -n 's/^W: //p' "$T/lintian.txt"

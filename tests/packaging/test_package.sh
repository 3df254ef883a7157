#!/usr/bin/env bash
# Builds the Debian package, unpacks it into a scratch root and runs the installed CLI on an installed
# sample. Usage: test_package.sh BUILD_DIR
set -euo pipefail
build="$1"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
(cd "$build" && cpack -G DEB -B "$scratch/pkg" > "$scratch/cpack.log" 2>&1) || { cat "$scratch/cpack.log"; exit 1; }
deb="$(ls "$scratch"/pkg/*.deb)"
echo "package: $deb"
info="$(dpkg-deb --info "$deb")"
echo "$info" | grep -E "Package|Depends"
# The Qt runtime is a dependency only when the desktop app is built (RT_BUILD_GUI=ON).
if [ -e "$build/rigtransfer" ]; then
  case "$info" in *Depends:*libassimp*libqt6*) ;; *) echo "FAIL: no runtime library dependencies (assimp, Qt 6)"; exit 1 ;; esac
else
  case "$info" in *Depends:*libassimp*) ;; *) echo "FAIL: no runtime library dependencies (assimp)"; exit 1 ;; esac
fi
dpkg-deb -x "$deb" "$scratch/root"
root="$scratch/root/usr"
for f in bin/rigtransfer-cli share/applications/rigtransfer.desktop share/mime/packages/rigtransfer.xml \
         share/icons/hicolor/scalable/apps/rigtransfer.svg share/man/man1/rigtransfer-cli.1.gz \
         share/rigtransfer/samples/m_naked.gltf share/rigtransfer/samples/LICENSE.txt share/doc/rigtransfer/README.md; do
  [ -e "$root/$f" ] || { echo "FAIL: package lacks $f"; exit 1; }
done
if [ -e "$build/rigtransfer" ]; then
  [ -e "$root/bin/rigtransfer" ] || { echo "FAIL: package lacks bin/rigtransfer"; exit 1; }
  version="$(env -u DISPLAY "$root/bin/rigtransfer" --version)"   # answers without a display
  case "$version" in "rigtransfer "[0-9]*) ;; *) echo "FAIL: rigtransfer --version said: $version"; exit 1 ;; esac
fi
case "$("$root/bin/rigtransfer-cli" --help)" in *transfer*evaluate*) ;; *) echo "FAIL: rigtransfer-cli --help"; exit 1 ;; esac
out="$("$root/bin/rigtransfer-cli" inspect "$root/share/rigtransfer/samples/m_naked.gltf")"
case "$out" in *"vertices: 616   faces: 830"*) ;; *) echo "FAIL: installed CLI output:"; echo "$out"; exit 1 ;; esac
# The installed CLI runs a whole transfer from the installed samples and marker files.
s="$root/share/rigtransfer/samples"
"$root/bin/rigtransfer-cli" transfer --quiet --source "$s/m_naked.gltf" --target "$s/f_dress.obj" \
  --markers "$s/markers/m_naked_to_f_dress.json" -o "$scratch/dress.glb" > /dev/null
[ -s "$scratch/dress.glb" ] || { echo "FAIL: installed transfer wrote nothing"; exit 1; }
man="$(zcat "$root/share/man/man1/rigtransfer-cli.1.gz")"
case "$man" in *".SH NAME"*) ;; *) echo "FAIL: man page"; exit 1 ;; esac
if command -v desktop-file-validate > /dev/null; then desktop-file-validate "$root/share/applications/rigtransfer.desktop"; fi
echo "1 passed, 0 failed"

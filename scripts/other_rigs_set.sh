#!/usr/bin/env bash
# Rigs from outside the samples (Debian's assimp-testmodels), with suggested pairs (no marker file), scored by
# `rigtransfer-cli evaluate` (docs/quality.md, issue 18, "Session 12: ... rigs from outside the samples"):
# 1. each rigged model converted to glTF, transferred onto its own static OBJ, scored against the conversion;
# 2. BCN_Epileptic.X re-posed by its own rig (`rigtransfer-make-targets --repose`), scored against the re-posed
#    rig, beside the closest-point baseline.
# Usage: scripts/other_rigs_set.sh BUILD_DIR OUT_DIR
set -euo pipefail
build="${1:-build}"; out="${2:-/tmp/rt-other-rigs}"
cli="$build/rigtransfer-cli"; make="$build/rigtransfer-make-targets"; models=/usr/share/assimp/models
mkdir -p "$out"
score() {  # result reference -> "mean max" (or "failed")
  if [ -f "$1" ]; then "$cli" evaluate --json --result "$1" --reference "$2" |
    python3 -c 'import json,sys; e=json.load(sys.stdin)[0]; print("%.3f | %.3f | %.4f" % (e["deformMeanPct"], e["deformMaxPct"], e["weightL1"]))'
  else echo "failed | | "; fi
}
echo "| model onto its own shape | welded vertices | deform mean % | deform max % | weight L1 |"
echo "| --- | ---: | ---: | ---: | ---: |"
for m in glTF2/simple_skin/simple_skin.gltf FBX/animation_with_skeleton.fbx FBX/huesitos.fbx X/BCN_Epileptic.X \
         X/Testwuson.X X/anim_test.x SMD/WusonSMD.smd IQM/mrfixit.iqm MD5/SimpleCube.md5mesh; do
  [ -f "$models/$m" ] || continue
  b="$out/$(basename "${m%.*}")"
  "$cli" convert "$models/$m" "$b.glb" >/dev/null 2>&1 && "$cli" convert "$models/$m" "$b.obj" >/dev/null 2>&1 || continue
  rm -f "$b.self.glb"
  "$cli" transfer --quiet --source "$b.glb" --target "$b.obj" -o "$b.self.glb" >"$b.log" 2>&1 || true
  v=$("$cli" inspect "$b.glb" | sed -n 's/.* vertices: *\([0-9]*\).*/\1/p' | head -1)
  echo "| $m | $v | $(score "$b.self.glb" "$b.glb") |"
done
echo
echo "| BCN_Epileptic.X re-posed | deform mean % | deform max % | weight L1 | closest mean % | closest max % | closest L1 |"
echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"
src="$models/X/BCN_Epileptic.X"
while IFS='|' read -r pose turns; do
  p="$out/bcn_${pose// /_}"
  # shellcheck disable=SC2086  # the turns are a list
  "$make" --repose "$src" "$p.ref.glb" "$p.obj" $turns >/dev/null
  rm -f "$p.glb" "$p.closest.glb"
  "$cli" transfer --quiet --source "$src" --target "$p.obj" -o "$p.glb" >"$p.log" 2>&1 || true
  "$cli" transfer --quiet --baseline --source "$src" --target "$p.obj" -o "$p.closest.glb" >"$p.closest.log" 2>&1 || true
  echo "| $pose | $(score "$p.glb" "$p.ref.glb") | $(score "$p.closest.glb" "$p.ref.glb") |"
done <<'EOF'
arms raised 45|B_UpperArm_Left:0,1,0:45 B_UpperArm_Right:0,1,0:-45
ponytail raised 45|B_PTail1:1,0,0:45
legs apart 20|B_Hip_Left:0,1,0:20 B_Hip_Right:0,1,0:-20
all three and spine 20|B_UpperArm_Left:0,1,0:45 B_UpperArm_Right:0,1,0:-45 B_PTail1:1,0,0:45 B_Hip_Left:0,1,0:20 B_Hip_Right:0,1,0:-20 B_Spine2:1,0,0:20
head turned 40|B_Neck:0,0,1:40
spine bent 20|B_Spine2:1,0,0:20
arms raised 45 and spine 20|B_UpperArm_Left:0,1,0:45 B_UpperArm_Right:0,1,0:-45 B_Spine2:1,0,0:20
arms raised 45 and legs apart 20|B_UpperArm_Left:0,1,0:45 B_UpperArm_Right:0,1,0:-45 B_Hip_Left:0,1,0:20 B_Hip_Right:0,1,0:-20
arms lowered 30|B_UpperArm_Left:0,1,0:-30 B_UpperArm_Right:0,1,0:30
elbows bent 40|B_ForeArm_Left:1,0,0:40 B_ForeArm_Right:1,0,0:40
forearms twisted 40|B_ForeArm_Left:0,0,1:40 B_ForeArm_Right:0,0,1:-40
knee bent 40|B_Knee_Left:1,0,0:-40
EOF

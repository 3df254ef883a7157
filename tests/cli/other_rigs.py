"""A rig from outside the samples (Debian's assimp-testmodels: BCN_Epileptic.X, 54 joints with a face and a
ponytail, Z-down) re-posed by its own rig with `rigtransfer-make-targets --repose` (a known answer), then
transferred onto the static copy with suggested pairs (no marker file): each pose within issue 12's bounds
(mean <= 0.5 %, max <= 5 % of the diagonal) and below the closest-point baseline. A bad turn is refused.
usage: other_rigs.py CLI MAKE_TARGETS"""
import json
import os
import subprocess
import sys
import tempfile

MODEL = "/usr/share/assimp/models/X/BCN_Epileptic.X"
POSES = {
    "arms raised 45": ["B_UpperArm_Left:0,1,0:45", "B_UpperArm_Right:0,1,0:-45"],
    "ponytail raised 45": ["B_PTail1:1,0,0:45"],
    "legs apart 20": ["B_Hip_Left:0,1,0:20", "B_Hip_Right:0,1,0:-20"],
    # The head's round segment lies nearly on itself; only its ponytail, eyes and jaw show the turn
    # (LimbSearchParams::parentCarries; before it, mean 1.19 %).
    "head turned 40": ["B_Neck:0,0,1:40"],
    # The hands turn onto the thighs: fingers matched to the thigh they touch are a stray patch (weight_touchup's
    # replaceStrayWeights; before it, max 52 %).
    "forearms twisted 40": ["B_ForeArm_Left:0,0,1:40", "B_ForeArm_Right:0,0,1:-40"],
}


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit("FAIL: %s exited %d\n%s%s" % (" ".join(cmd), p.returncode, p.stdout, p.stderr))
    return p.stdout


def main():
    cli, make_targets = sys.argv[1], sys.argv[2]
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        for spec in ["B_Hip_Left:0,0,0:20", "B_Hip_Left:0,1,0:20abc", "B_Hip_Left:0,1:20", "B_Hip_Left"]:
            bad = subprocess.run([make_targets, "--repose", MODEL, os.path.join(tmp, "r.glb"), os.path.join(tmp, "s.obj"),
                                  spec], capture_output=True, text=True)
            if bad.returncode != 2 or "JOINT:X,Y,Z:DEGREES" not in bad.stderr:
                failures.append("turn %s: exit %d, %s" % (spec, bad.returncode, bad.stderr.strip()))
        unknown = subprocess.run([make_targets, "--repose", MODEL, os.path.join(tmp, "r.glb"), os.path.join(tmp, "s.obj"),
                                  "no_such_joint:0,1,0:20"], capture_output=True, text=True)
        if unknown.returncode != 2 or "no_such_joint" not in unknown.stderr:
            failures.append("an unknown joint: exit %d, %s" % (unknown.returncode, unknown.stderr.strip()))
        for pose, turns in POSES.items():
            ref, tgt = os.path.join(tmp, "ref.glb"), os.path.join(tmp, "tgt.obj")
            out, closest = os.path.join(tmp, "out.glb"), os.path.join(tmp, "closest.glb")
            run([make_targets, "--repose", MODEL, ref, tgt] + turns)
            run([cli, "transfer", "--quiet", "--source", MODEL, "--target", tgt, "-o", out])
            run([cli, "transfer", "--quiet", "--baseline", "--source", MODEL, "--target", tgt, "-o", closest])
            m = json.loads(run([cli, "evaluate", "--json", "--result", out, "--reference", ref]))[0]
            c = json.loads(run([cli, "evaluate", "--json", "--result", closest, "--reference", ref]))[0]
            print("%-20s mean %.3f %% max %.3f %% (closest point %.3f / %.3f)" %
                  (pose, m["deformMeanPct"], m["deformMaxPct"], c["deformMeanPct"], c["deformMaxPct"]))
            if m["deformMeanPct"] > 0.5 or m["deformMaxPct"] > 5.0:
                failures.append("%s: outside the bounds" % pose)
            if not (m["deformMeanPct"] < c["deformMeanPct"] and m["deformMaxPct"] < c["deformMaxPct"]):
                failures.append("%s: not below the closest-point baseline" % pose)
    if failures:
        raise SystemExit("FAIL: " + "; ".join(failures))
    print("ok")


if __name__ == "__main__":
    main()

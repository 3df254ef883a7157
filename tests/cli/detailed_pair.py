"""Issue 13's detailed pairs for the CLI tests: m_naked and f_dress refined alike by
`rigtransfer-make-targets --subdivide` (same surfaces, skin weights interpolated), the target written as a
static OBJ beside its reference rig; the committed marker file resolves against them by position."""
import json
import os
import subprocess


def make_pair(make_targets, root, out_dir, level):
    """Writes level `level` (1:4 midpoint subdivisions on both sides) into out_dir; returns
    (source, target, reference, markers)."""
    samples = os.path.join(root, "resources", "samples")
    src = os.path.join(out_dir, "m_naked_L%d.glb" % level)
    ref = os.path.join(out_dir, "f_dress_L%d.glb" % level)
    tgt = os.path.join(out_dir, "f_dress_L%d.obj" % level)
    run([make_targets, "--subdivide", str(level), "0", os.path.join(samples, "m_naked.gltf"), src])
    run([make_targets, "--subdivide", str(level), "0", os.path.join(samples, "f_dress.gltf"), ref, tgt])
    return src, tgt, ref, os.path.join(root, "tests", "data", "markers", "m_naked_to_f_dress.json")


def run(cmd, env=None):
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        raise SystemExit("FAIL: %s exited %d\n%s%s" % (" ".join(cmd), p.returncode, p.stdout, p.stderr))
    return p.stdout


def transfer(cli, pair, out, threads=None):
    src, tgt, _, markers = pair
    env = dict(os.environ)
    if threads is not None:
        env["OMP_NUM_THREADS"] = str(threads)
        env["OMP_DYNAMIC"] = "false"  # exactly that many, whatever the machine's load
    run([cli, "transfer", "--quiet", "--source", src, "--target", tgt, "--markers", markers, "-o", out], env)


def evaluate(cli, pair, result):
    return json.loads(run([cli, "evaluate", "--json", "--result", result, "--reference", pair[2]]))[0]

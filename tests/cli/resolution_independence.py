#!/usr/bin/env python3
"""Issue 13: the result does not depend on the meshes' resolution. m_naked onto f_dress (committed markers),
both sides unsubdivided and both subdivided LEVEL times (1:4 midpoint; same surfaces, weights interpolated),
each scored by `rigtransfer-cli evaluate` against f_dress's artist rig refined alike: the subdivided pair's
mean and max deformation error must lie within 10 % of the unsubdivided pair's.
Usage: resolution_independence.py CLI MAKE_TARGETS SOURCE_DIR [LEVEL]"""
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from detailed_pair import evaluate, make_pair, transfer  # noqa: E402


def main():
    cli, make_targets, root = sys.argv[1:4]
    level = int(sys.argv[4]) if len(sys.argv) > 4 else 2
    scores = {}
    with tempfile.TemporaryDirectory() as tmp:
        for lv in (0, level):
            pair = make_pair(make_targets, root, tmp, lv)
            out = os.path.join(tmp, "result_L%d.glb" % lv)
            transfer(cli, pair, out)
            scores[lv] = evaluate(cli, pair, out)
    failures = 0
    for key in ("deformMeanPct", "deformMaxPct"):
        base, fine = scores[0][key], scores[level][key]
        ok = abs(fine - base) <= 0.10 * base
        print("%s: level 0 %.4f, level %d %.4f (%+.1f %%) %s" % (key, base, level, fine, 100 * (fine / base - 1), "ok" if ok else "OUTSIDE 10 %"))
        failures += not ok
    print("FAIL" if failures else "PASS")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

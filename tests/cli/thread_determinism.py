#!/usr/bin/env python3
"""Issue 13: the transfer's result does not depend on the thread count. `rigtransfer-cli transfer` of a
detailed pair (m_naked onto f_dress, both subdivided once: every parallel loop runs on thousands of
vertices) with OMP_NUM_THREADS=1 and =2 must write byte-identical files, as must the committed sample pair.
Usage: thread_determinism.py CLI MAKE_TARGETS SOURCE_DIR"""
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from detailed_pair import make_pair, transfer  # noqa: E402


def main():
    cli, make_targets, root = sys.argv[1:4]
    samples = os.path.join(root, "resources", "samples")
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        pairs = {
            "committed": (os.path.join(samples, "m_naked.gltf"), os.path.join(samples, "f_dress.obj"), None,
                          os.path.join(root, "tests", "data", "markers", "m_naked_to_f_dress.json")),
            "subdivided once": make_pair(make_targets, root, tmp, 1),
        }
        for name, pair in pairs.items():
            outs = []
            for threads in (1, 2):
                out = os.path.join(tmp, "%s_%d.glb" % (name.replace(" ", "_"), threads))
                transfer(cli, pair, out, threads)
                with open(out, "rb") as f:
                    outs.append(f.read())
            same = outs[0] == outs[1] and len(outs[0]) > 1000
            print("%s: %d and %d bytes, %s" % (name, len(outs[0]), len(outs[1]), "identical" if same else "DIFFERENT"))
            failures += not same
    if failures:
        print("FAIL: %d pair(s) differ between 1 and 2 threads" % failures)
        return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())

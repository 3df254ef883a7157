#!/usr/bin/env python3
"""Issue 16: a fixed set of mutated inputs through `rigtransfer-cli transfer` itself, not only through the
file readers' fuzzers.

Each run mutates one of the three inputs of a sample transfer (m_naked.gltf onto f_dress.obj with the
committed marker file) with a seeded random edit: bytes flipped, the file cut short, a stretch repeated or
deleted, a number replaced by an extreme or non-finite one, or many numbers nudged by up to 10 % (a
plausible file that a full transfer runs on). Every run must end by itself (no signal, no
timeout), with exit 0, 1, 2 or 3 (64 is a usage error and cannot come from file contents), a message on
standard error when it fails, and, when it exits 0, an output file that `rigtransfer-cli inspect` reads as a
rigged character. Prints 'N passed, N failed'.
Usage: mutated_transfer.py CLI SOURCE_DIR [RUNS] [SEED]
"""
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile

EXTREMES = [b"1e30", b"-1e30", b"nan", b"inf", b"0", b"-0", b"99999999999", b"1e-300", b"-1", b"3.5"]


def mutate(data, rng):
    """One seeded edit of `data` (bytes); returns the new bytes and what was done."""
    kind = rng.choice(["flip", "cut", "repeat", "delete", "number", "number", "nudge", "nudge"])
    n = len(data)
    if n == 0:
        return data, "empty"
    if kind == "flip":
        out = bytearray(data)
        for _ in range(rng.randint(1, 8)):
            out[rng.randrange(n)] = rng.randrange(256)
        return bytes(out), kind
    if kind == "cut":
        at = rng.randrange(n)
        return data[:at], "cut at %d" % at
    a = rng.randrange(n)
    b = min(n, a + rng.randint(1, 4000))
    if kind == "repeat":
        return data[:b] + data[a:b] * rng.randint(1, 3) + data[b:], "repeat %d-%d" % (a, b)
    if kind == "delete":
        return data[:a] + data[b:], "delete %d-%d" % (a, b)
    numbers = [m.span() for m in re.finditer(rb"-?\d+(\.\d+)?(e-?\d+)?", data)]
    if not numbers:
        return data, "no number"
    if kind == "nudge":  # many numbers moved a little: a plausible but different file
        out = data
        for s, e in sorted(rng.sample(numbers, min(len(numbers), rng.randint(1, 200))), reverse=True):
            try:
                value = float(out[s:e]) * rng.uniform(0.9, 1.1)
            except ValueError:
                continue
            text = (b"%d" % round(value)) if b"." not in out[s:e] and b"e" not in out[s:e] else (b"%.6g" % value)
            out = out[:s] + text + out[e:]
        return out, "nudged"
    out = data
    for _ in range(rng.randint(1, 3)):
        s, e = rng.choice(numbers)
        if e <= len(out):
            out = out[:s] + rng.choice(EXTREMES) + out[e:]
    return out, "numbers"


def main():
    cli, source = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    runs = int(sys.argv[3]) if len(sys.argv) > 3 else 60
    rng = random.Random(int(sys.argv[4]) if len(sys.argv) > 4 else 20261217)
    inputs = {
        "source": os.path.join(source, "resources", "samples", "m_naked.gltf"),
        "target": os.path.join(source, "resources", "samples", "f_dress.obj"),
        "markers": os.path.join(source, "tests", "data", "markers", "m_naked_to_f_dress.json"),
    }
    passed = failed = 0
    codes = {}
    with tempfile.TemporaryDirectory() as scratch:
        for run in range(runs):
            which = ["source", "target", "markers"][run % 3]
            files = dict(inputs)
            original = open(inputs[which], "rb").read()
            data, how = mutate(original, rng)
            mutated = os.path.join(scratch, "%03d_%s%s" % (run, which, os.path.splitext(inputs[which])[1]))
            with open(mutated, "wb") as f:
                f.write(data)
            files[which] = mutated
            out = os.path.join(scratch, "%03d_out.glb" % run)
            args = [cli, "transfer", "--quiet", "--source", files["source"], "--target", files["target"],
                    "--markers", files["markers"], "-o", out]
            problem = None
            try:
                r = subprocess.run(args, capture_output=True, text=True, errors="replace", timeout=120)
                codes[r.returncode] = codes.get(r.returncode, 0) + 1
                if r.returncode < 0:
                    problem = "killed by signal %d" % -r.returncode
                elif r.returncode not in (0, 1, 2, 3):
                    problem = "exit %d" % r.returncode
                elif r.returncode != 0 and not r.stderr.strip():
                    problem = "exit %d without a message" % r.returncode
                elif r.returncode == 0:
                    i = subprocess.run([cli, "inspect", out], capture_output=True, text=True, errors="replace", timeout=60)
                    if i.returncode != 0 or "rigged character" not in i.stdout:
                        problem = "exit 0 but the output does not read as a rigged character"
            except subprocess.TimeoutExpired:
                problem = "timed out"
            if problem:
                failed += 1
                print("FAIL run %d (%s, %s): %s" % (run, which, how, problem))
                shutil.copy(mutated, os.path.join(tempfile.gettempdir(), os.path.basename(mutated)))
            else:
                passed += 1
            if os.path.exists(out):
                os.remove(out)
    print("exit codes: " + ", ".join("%d: %d runs" % (c, n) for c, n in sorted(codes.items())))
    print("%d passed, %d failed" % (passed, failed))
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Runs every example of docs/cli.md so the documentation never rots.

An example is a line inside a ```sh block that starts with `rigtransfer-cli`. It runs in a scratch
folder holding copies of resources/samples (as `samples/`) and tests/data (as `data/`); examples run
in document order, so a later one may use an earlier one's output. A trailing `# exit N` states the
expected exit code (default 0). Prints 'N passed, N failed'.
Usage: run_doc_examples.py CLI SOURCE_DIR
"""
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile


def main():
    cli, source = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    doc = os.path.join(source, "docs", "cli.md")
    examples = []
    in_block = False
    for number, line in enumerate(open(doc, encoding="utf-8"), 1):
        if line.startswith("```"):
            in_block = line.strip() == "```sh" if not in_block else False
            continue
        if in_block and line.startswith("rigtransfer-cli"):
            expected = 0
            m = re.search(r"#\s*exit\s+(\d+)\s*$", line)
            if m:
                expected = int(m.group(1))
            command = line.split("#")[0].strip()
            examples.append((number, command, expected))
    if not examples:
        print("no examples found in docs/cli.md")
        return 1
    scratch = tempfile.mkdtemp()
    shutil.copytree(os.path.join(source, "resources", "samples"), os.path.join(scratch, "samples"))
    shutil.copytree(os.path.join(source, "tests", "data"), os.path.join(scratch, "data"))
    passed = failed = 0
    for number, command, expected in examples:
        args = shlex.split(command)
        args[0] = cli
        proc = subprocess.run(args, cwd=scratch, capture_output=True, text=True, timeout=600)
        if proc.returncode == expected:
            passed += 1
        else:
            failed += 1
            print(f"docs/cli.md:{number}: `{command}` exited {proc.returncode}, expected {expected}")
            print(proc.stdout[-2000:], proc.stderr[-2000:])
    shutil.rmtree(scratch)
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

"""Shared by the set scripts' tables (quality_set.sh, suggest_set.sh)."""
import json
import sys


def arguments():
    """The table's arguments: cases.tsv, the results folder, the wall time in seconds, the name filter."""
    return sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]


def load(path):
    """The first score of an `evaluate --json` file, or None when the file is missing or unreadable."""
    try:
        with open(path) as f:
            return json.load(f)[0]
    except (OSError, ValueError, IndexError):
        return None

"""What tools/plot_*.py share: the headless matplotlib import, reading run-folder files with
errors that name the file and what is missing, and the exit-code convention (2 = bad input)."""

import csv
import json
import os
import sys


class InputError(Exception):
    pass


def import_pyplot(script):
    """numpy and matplotlib.pyplot on the Agg backend (no display on CI or the robot PC)."""
    try:
        import numpy
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot
    except ImportError as e:  # the pyenv python on PATH has no numpy
        sys.exit("%s: error: %s (use /usr/bin/python3 with python3-matplotlib and "
                 "python3-numpy)" % (script, e))
    return numpy, matplotlib.pyplot


def read_csv(path, required=()):
    """Header and rows of a run-folder CSV; a torn last line (killed run) is dropped."""
    if not os.path.isfile(path):
        raise InputError("%s: no such file" % path)
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise InputError("%s: empty file (no header)" % path)
    header = rows[0]
    body = [r for r in rows[1:] if len(r) == len(header)]
    missing = [c for c in required if c not in header]
    if missing:
        raise InputError("%s: missing column%s %s" % (path, "s" if len(missing) > 1 else "",
                                                      ", ".join(missing)))
    return header, body


def read_json(path):
    if not os.path.isfile(path):
        raise InputError("%s: no such file" % path)
    with open(path) as f:
        try:
            return json.load(f)
        except ValueError as e:
            raise InputError("%s: not JSON: %s" % (path, e))


def run(main, script):
    """sys.exit(main(argv)); bad input prints '<script>: error: ...' and exits 2."""
    try:
        sys.exit(main(sys.argv[1:]))
    except InputError as e:
        print("%s: error: %s" % (script, e), file=sys.stderr)
        sys.exit(2)

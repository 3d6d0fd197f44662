"""Reading the JSON-lines training logs that `choreo train-cau --log` and `choreo train-inpaint
--log` write, for the plot scripts beside this file."""
import json
import sys


def read_log(path):
    """The log's rows as dicts; exits naming the file and line on anything that is not JSON."""
    rows = []
    try:
        f = open(path)
    except OSError as e:
        sys.exit(f"{path}: {e.strerror}")
    with f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError as e:
                sys.exit(f"{path}:{n}: not a JSON line ({e.msg})")
    if not rows:
        sys.exit(f"{path}: empty training log")
    return rows

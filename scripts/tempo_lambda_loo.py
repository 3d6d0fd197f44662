#!/usr/bin/env python3
"""Leave-one-out over the beat tracker's tempo-change penalty, from `choreo eval-tempo -o` tables.

For each song: choose the penalty on the other songs (most songs at the experts' level, then the
highest mean beat F against madmom where madmom is at that level), and score the held-out song with
the table of the chosen penalty. Prints each penalty's own figures and the leave-one-out figures.

  for L in 50 100 200 300 400 600 1000; do
    ./build/choreo eval-tempo --tracking auto --transition-lambda $L -o lambda-$L.md
  done
  python3 scripts/tempo_lambda_loo.py 50=lambda-50.md 100=lambda-100.md ...
"""
import re
import sys


def read_table(path):
    """song -> (choreo's level verdict, madmom's level verdict, beat F against madmom)"""
    rows = {}
    with open(path) as f:
        for line in f:
            if not re.match(r"^\| [A-Z]/\d", line):
                continue
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            rows[cells[0]] = (cells[3], cells[5], float(cells[7]))
    if not rows:
        sys.exit(f"tempo_lambda_loo: {path}: no song rows (expected a `choreo eval-tempo -o` table)")
    return rows


def score(rows, songs):
    """(songs at the experts' level, mean F where madmom is at that level) over `songs`"""
    at_level = sum(rows[s][0] == "ok" for s in songs)
    fair = [rows[s][2] for s in songs if rows[s][1] == "ok"]
    return at_level, sum(fair) / len(fair) if fair else 0.0


def main(args):
    if len(args) < 2:
        sys.exit(__doc__)
    tables = {}
    for a in args:
        value, sep, path = a.partition("=")
        if not sep:
            sys.exit(f"tempo_lambda_loo: '{a}' is not LAMBDA=FILE")
        tables[value] = read_table(path)
    songs = sorted(next(iter(tables.values())))
    for value, rows in tables.items():
        if sorted(rows) != songs:
            sys.exit(f"tempo_lambda_loo: the table for {value} has other songs than the first")
    for value, rows in tables.items():
        n, f = score(rows, songs)
        print(f"lambda {value}: {n} songs at the experts' level, mean F {f:.3f} where madmom is at it")
    at_level = counted = 0
    fair = []
    chosen = {}
    for s in songs:
        others = [o for o in songs if o != s]
        best = max(tables, key=lambda v: score(tables[v], others))
        chosen[best] = chosen.get(best, 0) + 1
        level, madmom_level, f = tables[best][s]
        if level != "-":  # a song that does not count for the level
            counted += 1
            at_level += level == "ok"
        if madmom_level == "ok":
            fair.append(f)
    picks = ", ".join(f"{v} in {k}" for v, k in chosen.items())
    print(f"leave-one-out: {at_level} of {counted} at the experts' level, mean F {sum(fair) / len(fair):.3f} "
          f"over {len(fair)} songs where madmom is at it (chosen: {picks})")


if __name__ == "__main__":
    main(sys.argv[1:])

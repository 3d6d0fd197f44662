#!/usr/bin/env python3
"""The stage-1 ablation table for docs/models.md, from `choreo eval-cau --json` reports:

  python3 scripts/stage1_ablation.py "paper's recipe=base.json" "dropout 0.3=drop3.json" ...

One row per report: held-out NLL, then single-reference BLEU-4 of the model on its own music (greedy,
sampled), on another song (sampled), and the bigram (sampled), then the multi-reference BLEU-4 of
the model's sampled runs, and the auto-style accuracy.
"""
import json
import sys


def row(report, method, music, decoding):
    for r in report["rows"]:
        if r["method"] == method and r["music"] == music and r["decoding"] == decoding:
            return r
    return None


def fmt(r, key):
    if r is None:
        return "–"
    v = r[key]
    m = sum(v) / len(v)
    if len(v) == 1:
        return f"{m:.3f}"
    sd = (sum((x - m) ** 2 for x in v) / len(v)) ** 0.5
    return f"{m:.3f} ± {sd:.3f}"


def main(args):
    if not args or any("=" not in a for a in args):
        sys.exit(__doc__)
    print("| recipe | held-out NLL | own music, greedy | own music, sampled | other song, sampled | bigram, sampled "
          "| own music, sampled (multi-ref) | style auto |")
    print("|---|---|---|---|---|---|---|---|")
    for a in args:
        label, path = a.split("=", 1)
        try:
            with open(path) as f:
                rep = json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            sys.exit(f"{path}: {e}")
        nll = sum(rep["fold_val_nll"]) / len(rep["fold_val_nll"])
        print(f"| {label} | {nll:.2f} | {fmt(row(rep, 'choreonet', 'own', 'greedy'), 'bleu_single')} "
              f"| {fmt(row(rep, 'choreonet', 'own', 'sampled'), 'bleu_single')} "
              f"| {fmt(row(rep, 'choreonet', 'other song', 'sampled'), 'bleu_single')} "
              f"| {fmt(row(rep, 'bigram', 'none', 'sampled'), 'bleu_single')} "
              f"| {fmt(row(rep, 'choreonet', 'own', 'sampled'), 'bleu_multi')} "
              f"| {100 * rep['style_accuracy']:.0f} % |")


if __name__ == "__main__":
    main(sys.argv[1:])

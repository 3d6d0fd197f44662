#!/usr/bin/env python3
"""Stage-1 figures for docs/: training curves from `choreo train-cau --log` (JSON lines) and the
BLEU table from `choreo eval-cau --json`, rendered with Debian's python3-matplotlib.

  python3 scripts/plot_stage1.py --log train.jsonl --eval eval.json -o docs/figures
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from training_log import read_log  # noqa: E402


def plot_curves(rows, out):
    ep = [r["epoch"] for r in rows]
    fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=120)
    ax.plot(ep, [r["train_nll"] for r in rows], label="train NLL")
    val = [(r["epoch"], r["val_nll"]) for r in rows if r.get("val_nll") is not None]
    if val:
        ax.plot([e for e, _ in val], [v for _, v in val], label="validation NLL (held-out dances)")
    ax.set_xlabel("epoch")
    ax.set_ylabel("NLL per CAU step (nats)")
    ax.set_title("Stage 1: CAU predictor training")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out)
    print("wrote", out)


def plot_bleu(report, out):
    rows = report["rows"]
    labels = [f"{r['method']} ({r['music']}, {r['decoding']})" for r in rows]
    mean = lambda v: sum(v) / len(v)
    sd = lambda v: (sum((x - mean(v)) ** 2 for x in v) / len(v)) ** 0.5
    xs = range(len(rows))
    fig, ax = plt.subplots(figsize=(9, 5), dpi=120)
    w = 0.38
    ax.bar([x - w / 2 for x in xs], [mean(r["bleu_single"]) for r in rows], w,
           yerr=[sd(r["bleu_single"]) for r in rows], label="single reference", capsize=3)
    ax.bar([x + w / 2 for x in xs], [mean(r["bleu_multi"]) for r in rows], w,
           yerr=[sd(r["bleu_multi"]) for r in rows], label="multi reference", capsize=3)
    ax.set_xticks(list(xs))
    ax.set_xticklabels(labels, fontsize=7, rotation=35, ha="right")
    ax.set_ylabel("corpus BLEU-4")
    o = report["options"]
    ax.set_title(f'Stage 1, {o["folds"]}-fold cross-validation by dance ({len(report["dances"])} dances)')
    ax.grid(axis="y", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out)
    print("wrote", out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--log", help="a train-cau --log file (JSON lines)")
    p.add_argument("--eval", help="an eval-cau --json report")
    p.add_argument("-o", default="docs/figures", help="output folder")
    a = p.parse_args()
    if not a.log and not a.eval:
        p.error("give --log and/or --eval")
    os.makedirs(a.o, exist_ok=True)
    if a.log:
        plot_curves(read_log(a.log), os.path.join(a.o, "stage1_training.png"))
    if a.eval:
        try:
            with open(a.eval) as f:
                report = json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            sys.exit(f"{a.eval}: {e}")
        plot_bleu(report, os.path.join(a.o, "stage1_bleu.png"))


if __name__ == "__main__":
    main()

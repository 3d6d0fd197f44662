#!/usr/bin/env python3
"""Stage-2 figures for docs/: training curves from `choreo train-inpaint --log` (JSON lines; the
nets' gap errors as ratios to linear blending on the same windows) and one ground-truth transition
from `choreo eval-inpaint --curves` (joint angles and the root path: truth, blend, nets), rendered
with Debian's python3-matplotlib.

  python3 scripts/plot_stage2.py --log train.jsonl --curves curves.json -o docs/figures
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
    steps = [r["step"] for r in rows]
    panels = [("joint", "joint angle"), ("root", "root position"), ("foot", "foot position")]
    if all("train_skate_ratio" in r for r in rows):  # logs written since the skating was scored
        panels += [("skate", "foot skating"), ("jerk", "jerk")]
    fig, axes = plt.subplots(1, len(panels), figsize=(3.7 * len(panels), 3.4), dpi=120, sharey=False)
    for ax, (key, title) in zip(axes, panels):
        ax.plot(steps, [r[f"train_{key}_ratio"] for r in rows], label="train windows")
        if any(f"val_{key}_ratio" in r for r in rows):
            ax.plot(steps, [r.get(f"val_{key}_ratio") for r in rows], label="validation capture")
        ax.axhline(1.0, color="grey", lw=0.8, ls="--", label="linear blend")
        ax.set_title(f"{title}: nets / blend")
        ax.set_xlabel("step")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("error ratio to the blend")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out)
    print(f"wrote {out}")


def plot_transition(c, out):
    methods = c["methods"]
    fps, gs, gap = c["fps"], c["gap_start"], c["gap"]
    joints = list(methods["truth"]["joint_deg"].keys())[:4]
    fig, axes = plt.subplots(1, len(joints) + 1, figsize=(3.0 * (len(joints) + 1), 3.2), dpi=120)
    style = {"truth": ("black", "-"), "linear": ("tab:blue", "--"), "inpaint": ("tab:red", "-")}
    for ax, jn in zip(axes, joints):
        for name, m in methods.items():
            y = m["joint_deg"][jn]
            t = [i / fps for i in range(len(y))]
            ax.plot(t, y, color=style[name][0], ls=style[name][1], lw=1.2, label=name)
        ax.axvspan(gs / fps, (gs + gap) / fps, color="grey", alpha=0.15)
        ax.set_title(f"{jn} (deg)")
        ax.set_xlabel("s")
    ax = axes[-1]
    for name, m in methods.items():
        ax.plot(m["root_x_mm"][gs - 1:gs + gap + 1], m["root_y_mm"][gs - 1:gs + gap + 1],
                color=style[name][0], ls=style[name][1], lw=1.2, label=name)
    ax.set_title("root path in the gap (mm)")
    ax.set_aspect("equal", adjustable="datalim")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out)
    print(f"wrote {out}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--log", help="train-inpaint --log JSON lines")
    ap.add_argument("--curves", help="eval-inpaint --curves JSON")
    ap.add_argument("-o", "--out", default="docs/figures", help="output folder")
    a = ap.parse_args()
    if not a.log and not a.curves:
        sys.exit("plot_stage2.py: give --log and/or --curves")
    os.makedirs(a.out, exist_ok=True)
    if a.log:
        plot_curves(read_log(a.log), os.path.join(a.out, "stage2_training.png"))
    if a.curves:
        try:
            with open(a.curves) as f:
                c = json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            sys.exit(f"{a.curves}: {e}")
        plot_transition(c, os.path.join(a.out, "stage2_transition.png"))


if __name__ == "__main__":
    main()

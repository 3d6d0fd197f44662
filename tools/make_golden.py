#!/usr/bin/python3
"""Writes the golden files in tests/golden/ that tests/nn compares choreo against: inputs, parameters,
outputs and gradients of each layer and loss (computed in float64 by PyTorch from float32-exact
inputs), optimizer trajectories (float32, torch.optim) and the parameter names/shapes of both
networks. Run once with Debian's interpreter: /usr/bin/python3 tools/make_golden.py
The files are committed; rerunning gives the same bytes (fixed seeds).
"""
import json
import os
import sys

import torch
import torch.nn as nn
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import choreo_torch as ct  # noqa: E402

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "golden")
torch.manual_seed(1234)


def rnd(*shape, scale=1.0):
    """float32-exact values held in float64, requiring grad."""
    return (torch.randn(*shape) * scale).to(torch.float64).requires_grad_(True)


def seed_like(t):
    return torch.randn(t.shape).to(torch.float64)


def layer_cases():
    T, meta = [], {}

    def add(prefix, **kv):
        for k, v in kv.items():
            T.append((f"{prefix}.{k}", v.detach()))

    def run(prefix, fn, inputs, cfg):
        """inputs: dict name -> leaf; fn(**inputs) -> output (or tuple of outputs)."""
        out = fn(**inputs)
        outs = out if isinstance(out, tuple) else (out,)
        loss = 0
        seeds = {}
        for i, o in enumerate(outs):
            s = seed_like(o)
            seeds[f"seed{i}"] = s
            loss = loss + (o * s).sum()
        loss.backward()
        add(prefix, **inputs)
        add(prefix, **{f"out{i}": o for i, o in enumerate(outs)})
        add(prefix, **seeds)
        add(prefix, **{f"grad_{k}": v.grad for k, v in inputs.items()})
        meta[prefix] = cfg

    run("linear", lambda x, w, b: F.linear(x, w, b), {"x": rnd(3, 5), "w": rnd(4, 5), "b": rnd(4)}, {})
    run("linear3d", lambda x, w, b: F.linear(x, w, b), {"x": rnd(2, 3, 5), "w": rnd(4, 5), "b": rnd(4)}, {})
    for name, (s, p, d, k) in {"conv1d_s2p1d2": (2, 1, 2, 3), "conv1d_s1p2k5": (1, 2, 1, 5),
                               "conv1d_s2p2k5": (2, 2, 1, 5)}.items():
        run(name, lambda x, w, b, s=s, p=p, d=d: F.conv1d(x, w, b, stride=s, padding=p, dilation=d),
            {"x": rnd(2, 3, 13), "w": rnd(4, 3, k), "b": rnd(4)}, {"stride": s, "padding": p, "dilation": d})
    for name, (s, p, k) in {"conv2d_s1p1": (1, 1, 3), "conv2d_s2p1": (2, 1, 3), "conv2d_k1": (1, 0, 1)}.items():
        run(name, lambda x, w, b, s=s, p=p: F.conv2d(x, w, b, stride=s, padding=p),
            {"x": rnd(2, 3, 7, 6), "w": rnd(4, 3, k, k), "b": rnd(4)}, {"stride": s, "padding": p})
    run("convt2d_s2", lambda x, w, b: F.conv_transpose2d(x, w, b, stride=2),
        {"x": rnd(2, 4, 3, 5), "w": rnd(4, 3, 2, 2), "b": rnd(3)}, {"stride": 2, "padding": 0})
    run("convt2d_s1p1", lambda x, w, b: F.conv_transpose2d(x, w, b, stride=1, padding=1),
        {"x": rnd(1, 2, 4, 4), "w": rnd(2, 3, 3, 3), "b": rnd(3)}, {"stride": 1, "padding": 1})
    run("maxpool2d", lambda x: F.max_pool2d(x, 2), {"x": rnd(2, 3, 6, 9)}, {"kernel": 2})

    def gru_fn(x, h0, w_ih, w_hh, b_ih, b_hh):
        out, hn = torch._VF.gru(x, h0, [w_ih, w_hh, b_ih, b_hh], True, 1, 0.0, False, False, True)
        return out, hn

    H, I = 3, 4
    run("gru", gru_fn, {"x": rnd(2, 5, I), "h0": rnd(1, 2, H), "w_ih": rnd(3 * H, I, scale=0.5),
                        "w_hh": rnd(3 * H, H, scale=0.5), "b_ih": rnd(3 * H, scale=0.5), "b_hh": rnd(3 * H, scale=0.5)},
        {"hidden": H})
    # Cross-check the functional GRU against nn.GRU with the same parameters (names, gate order).
    g = nn.GRU(I, H, batch_first=True).double()
    d = dict(T)
    with torch.no_grad():
        for n in ("weight_ih_l0", "weight_hh_l0", "bias_ih_l0", "bias_hh_l0"):
            key = {"weight_ih_l0": "w_ih", "weight_hh_l0": "w_hh", "bias_ih_l0": "b_ih", "bias_hh_l0": "b_hh"}[n]
            getattr(g, n).copy_(d[f"gru.{key}"])
        o, _ = g(d["gru.x"], d["gru.h0"])
    assert torch.allclose(o, d["gru.out0"])
    return T, meta


def loss_cases():
    T, meta = [], {}

    def case(name, fn, inputs, cfg, extra=None):
        loss = fn(**inputs)
        loss.backward()
        for k, v in inputs.items():
            T.append((f"{name}.{k}", v.detach()))
            T.append((f"{name}.grad_{k}", v.grad))
        T.append((f"{name}.loss", loss.detach().reshape(1)))
        for k, v in (extra or {}).items():
            T.append((f"{name}.{k}", v))
        meta[name] = cfg

    tgt = torch.tensor([0, 3, -100, 4, 1, -100])
    case("nll", lambda z: F.nll_loss(F.log_softmax(z, -1), tgt, ignore_index=-100), {"z": rnd(6, 5)},
         {"ignore_index": -100, "targets": tgt.tolist(), "input": "log_softmax(z)"})
    tgt2 = torch.tensor([2, 0, 2, 4, 1])
    case("cross_entropy", lambda z: F.cross_entropy(z, tgt2, ignore_index=2), {"z": rnd(5, 5, scale=2.0)},
         {"ignore_index": 2, "targets": tgt2.tolist()})
    case("l1", lambda p, t: F.l1_loss(p, t), {"p": rnd(3, 4), "t": rnd(3, 4)}, {})
    case("mse", lambda p, t: F.mse_loss(p, t), {"p": rnd(3, 4), "t": rnd(3, 4)}, {})
    qt = torch.randn(2, 3, 4)
    qt = (qt / qt.norm(dim=-1, keepdim=True)).to(torch.float32).to(torch.float64)
    qt.requires_grad_(True)
    case("geodesic_sum", lambda p, t: ct.geodesic_loss(p, t, "sum"), {"p": rnd(2, 3, 4), "t": qt}, {"reduction": "sum"})
    qt2 = qt.detach().clone().requires_grad_(True)
    case("geodesic_mean", lambda p, t: ct.geodesic_loss(p, t, "mean"), {"p": rnd(2, 3, 4, scale=3.0), "t": qt2},
         {"reduction": "mean"})
    # The geodesic angle equals the reference's rotation-matrix form (acos of the trace) here.
    with torch.no_grad():
        p = dict(T)["geodesic_sum.p"]
        q = p / p.norm(dim=-1, keepdim=True)

        def rotm(q):
            w, x, y, z = q.unbind(-1)
            return torch.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                                2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                                2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1).view(q.shape[:-1] + (3, 3))
        tr = (rotm(q) * rotm(qt.detach())).sum((-1, -2))
        ref = torch.acos(((tr - 1) / 2).clamp(-1, 1)).sum()
        assert abs(ref.item() - dict(T)["geodesic_sum.loss"].item()) < 1e-5, (ref.item(), dict(T)["geodesic_sum.loss"].item())
    return T, meta


def optim_cases():
    T, meta = [], {}
    g = torch.Generator().manual_seed(7)
    n = 10
    w0 = torch.randn(n, generator=g)
    c = torch.rand(n, generator=g) * 1.5 + 0.5
    t = torch.randn(n, generator=g)
    T += [("quad.w0", w0), ("quad.c", c), ("quad.t", t)]
    steps = 8
    configs = {
        "sgd_momentum": (torch.optim.SGD, {"lr": 0.05, "momentum": 0.9}),
        "sgd_nesterov_wd": (torch.optim.SGD, {"lr": 0.05, "momentum": 0.8, "nesterov": True, "weight_decay": 0.1}),
        "sgd_dampening": (torch.optim.SGD, {"lr": 0.1, "momentum": 0.5, "dampening": 0.3}),
        "adam": (torch.optim.Adam, {"lr": 0.1}),
        "adam_amsgrad_wd": (torch.optim.Adam, {"lr": 0.05, "betas": (0.8, 0.9), "weight_decay": 0.05, "amsgrad": True}),
        "rmsprop": (torch.optim.RMSprop, {"lr": 0.01}),
        "rmsprop_centered_momentum": (torch.optim.RMSprop, {"lr": 0.01, "alpha": 0.9, "centered": True, "momentum": 0.5,
                                                            "weight_decay": 0.01}),
    }
    for name, (cls, kw) in configs.items():
        w = w0.clone().requires_grad_(True)
        opt = cls([w], **kw)
        traj = []
        for _ in range(steps):
            with torch.no_grad():
                w.grad = (2.0 * c) * (w - t)  # the gradient of Σ c (w − t)², same float order as the C++ test
            opt.step()
            traj.append(w.detach().clone())
        T.append((f"{name}.traj", torch.stack(traj)))
        cfg = dict(kw)
        if "betas" in cfg:
            cfg["betas"] = list(cfg["betas"])
        meta[name] = {"optimizer": cls.__name__, "options": cfg, "steps": steps}
    # ReduceLROnPlateau on fixed metric sequences.
    seq = torch.tensor([1.0, 0.9, 0.95, 0.9, 0.91, 0.9, 0.8, 0.85, 0.85, 0.85, 0.85, 0.85, 0.7, 0.7, 0.7,
                        0.7, 0.7, 0.7, 0.7, 0.7, 0.69999, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7])
    T.append(("plateau.metrics", seq))
    pcfgs = {
        "plateau_min_rel": {"mode": "min", "factor": 0.5, "patience": 2, "cooldown": 1, "min_lr": 0.05},
        "plateau_max_abs": {"mode": "max", "threshold_mode": "abs", "threshold": 0.02, "patience": 1, "factor": 0.3},
        "plateau_default": {},
    }
    for name, kw in pcfgs.items():
        w = torch.zeros(1, requires_grad=True)
        opt = torch.optim.SGD([w], lr=1.0)
        sch = torch.optim.lr_scheduler.ReduceLROnPlateau(opt, **kw)
        lrs = []
        for m in seq.tolist():
            sch.step(m)
            lrs.append(opt.param_groups[0]["lr"])
        T.append((f"{name}.lr", torch.tensor(lrs, dtype=torch.float64)))
        meta[name] = kw
    return T, meta


def model_cases():
    meta = {}

    def describe(m):
        return [[n, list(p.shape)] for n, p in m.named_parameters()]

    meta["cau"] = describe(ct.CAUPredictor(ct.CAU_DEFAULT))
    for part in ("joint", "root"):
        for plan in ("flat32", "32-64-128-256"):
            meta[f"inpaint_{part}_{plan}"] = describe(ct.InpaintNet(ct.inpaint_config(part, plan)))
    return [], meta


def main():
    os.makedirs(OUT, exist_ok=True)
    for fname, fn, dtype in (("layers", layer_cases, "F32"), ("losses", loss_cases, "F32"),
                             ("optim", optim_cases, "F32"), ("models", model_cases, "F32")):
        T, meta = fn()
        path = os.path.join(OUT, fname + ".safetensors")
        ct.save_safetensors(path, T, {k: json.dumps(v) for k, v in meta.items()}, dtype=dtype)
        print(f"{path}: {len(T)} tensors, {os.path.getsize(path)} bytes")


if __name__ == "__main__":
    main()

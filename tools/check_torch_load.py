#!/usr/bin/python3
"""Checks that PyTorch loads choreo's checkpoints: for each case in <dir>/manifest.json (written by
tests/nn/test_torch_load.cpp), builds the equivalent torch module from tools/choreo_torch.py and the
checkpoint's config, load_state_dict(strict=True) on the "model." tensors, runs forward on the saved
input and compares with choreo's saved output (|a − b| ≤ tol · max(1, |b|), default 1e-4).
Exit status: 0 all match, 1 a mismatch or load error, 3 python3-torch missing.
Usage: /usr/bin/python3 tools/check_torch_load.py DIR
"""
import json
import os
import sys

try:
    import torch
except ImportError:
    print("check_torch_load: python3-torch is not installed for this interpreter "
          f"({sys.executable}); run scripts/setup.sh (apt-get install python3-torch)")
    sys.exit(3)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import choreo_torch as ct  # noqa: E402


def compare(what, a, b, tol):
    if a.shape != b.shape:
        raise AssertionError(f"{what}: torch shape {tuple(a.shape)} vs choreo {tuple(b.shape)}")
    err = ((a - b).abs() / b.abs().clamp(min=1.0)).max().item()
    if not err <= tol:
        raise AssertionError(f"{what}: worst scaled error {err:.3g} > {tol}")
    return err


def build(model_type, cfg):
    if model_type == "CAUPredictor":
        return ct.CAUPredictor(cfg)
    if model_type == "InpaintNet":
        return ct.InpaintNet(cfg)
    raise ValueError(f"unknown model type {model_type}")


def check_case(d, case, tol):
    ck_path = os.path.join(d, case["checkpoint"])
    tensors, meta = ct.load_safetensors(ck_path)
    if meta.get("format") != "choreo-checkpoint-1":
        raise AssertionError(f"{ck_path}: not a choreo checkpoint")
    model = build(meta["model_type"], json.loads(meta["config"]))
    state = {k[len("model."):]: v for k, v in tensors.items() if k.startswith("model.")}
    model.load_state_dict(state, strict=True)  # raises on any missing/unexpected name or shape
    n_optim = sum(1 for k in tensors if k.startswith("optim."))
    model.eval()
    io, _ = ct.load_safetensors(os.path.join(d, case["io"]))
    errs = []
    with torch.no_grad():
        if meta["model_type"] == "CAUPredictor":
            y = io["y_prev"].round().long()
            errs.append(compare(case["name"] + " forward", model(io["x"], y), io["out"], tol))
            logp, h = model.step(io["m_t"], io["step_y"].round().long(), io["h0"])
            errs.append(compare(case["name"] + " step logp", logp, io["step_logp"], tol))
            errs.append(compare(case["name"] + " step h", h, io["step_h"], tol))
            errs.append(compare(case["name"] + " encode", model.enc(io["x"][0]), io["enc"], tol))
        else:
            errs.append(compare(case["name"] + " forward", model(io["x"]), io["out"], tol))
    n = sum(p.numel() for p in model.parameters())
    print(f"ok {case['name']}: {meta['model_type']} {n} params loaded strict, {n_optim} optimizer tensors "
          f"alongside, worst scaled error {max(errs):.2g}")


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    d = sys.argv[1]
    with open(os.path.join(d, "manifest.json")) as f:
        manifest = json.load(f)
    torch.set_num_threads(1)
    failed = 0
    for case in manifest["cases"]:
        try:
            check_case(d, case, manifest.get("tol", 1e-4))
        except Exception as e:  # report every case, then fail
            print(f"FAIL {case['name']}: {type(e).__name__}: {e}")
            failed += 1
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()

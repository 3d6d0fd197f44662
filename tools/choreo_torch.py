"""choreo's two networks written in PyTorch, module for module, so a choreo checkpoint loads with
load_state_dict(strict=True) and the outputs can be compared. Used by tools/check_torch_load.py and
tools/make_golden.py. Mirrors nn/cau_predictor.h and nn/inpaint_net.h (and their options JSON).
Also: a minimal safetensors reader/writer with plain struct + json (no `safetensors` package).
"""
import json
import struct

import torch
import torch.nn as nn
import torch.nn.functional as F


# ---- safetensors -------------------------------------------------------------------------------

_DTYPES = {"F32": (torch.float32, 4), "F64": (torch.float64, 8), "F16": (torch.float16, 2), "BF16": (torch.bfloat16, 2)}


def save_safetensors(path, tensors, metadata=None, dtype="F32"):
    """tensors: list of (name, tensor) or dict; written in order as F32 (or F64)."""
    items = list(tensors.items()) if isinstance(tensors, dict) else list(tensors)
    tdt = _DTYPES[dtype][0]
    header, blobs, off = {}, [], 0
    if metadata:
        header["__metadata__"] = {k: str(v) for k, v in metadata.items()}
    for name, t in items:
        b = t.detach().to(tdt).contiguous().numpy().tobytes()
        header[name] = {"dtype": dtype, "shape": list(t.shape), "data_offsets": [off, off + len(b)]}
        blobs.append(b)
        off += len(b)
    h = json.dumps(header, separators=(",", ":")).encode()
    h += b" " * ((8 - len(h) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(h)))
        f.write(h)
        for b in blobs:
            f.write(b)


def load_safetensors(path):
    """Returns (dict name -> float32 tensor, metadata dict)."""
    with open(path, "rb") as f:
        raw = f.read()
    (n,) = struct.unpack("<Q", raw[:8])
    header = json.loads(raw[8:8 + n])
    meta = header.pop("__metadata__", {})
    data = raw[8 + n:]
    out = {}
    for name, e in header.items():
        dt, size = _DTYPES[e["dtype"]]
        a, b = e["data_offsets"]
        t = torch.frombuffer(bytearray(data[a:b]), dtype=dt) if b > a else torch.zeros(0, dtype=dt)
        out[name] = t.reshape(e["shape"]).to(torch.float32)
    return out, meta


# ---- CAUPredictor ------------------------------------------------------------------------------

class MusicEncoder(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        layers, L, cin, k = [], cfg["window"], cfg["in_channels"], cfg["kernel"]
        for c in cfg["enc_channels"]:
            layers += [nn.Conv1d(cin, c, k, stride=cfg["stride"], padding=k // 2), nn.ReLU()]
            L = (L + 2 * (k // 2) - k) // cfg["stride"] + 1
            cin = c
        self.convs = nn.Sequential(*layers)
        self.mlp = nn.Sequential(nn.Linear(cin * L, cfg["m_dim"]), nn.ReLU())

    def forward(self, x):  # (N, C, W) -> (N, M)
        return self.mlp(self.convs(x).flatten(1))


class CAUPredictor(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        self.cfg = cfg
        f = cfg["m_dim"] + cfg["emb_dim"]
        self.enc = MusicEncoder(cfg)
        self.emb = nn.Embedding(cfg["vocab"], cfg["emb_dim"])
        self.fuse = nn.Sequential(nn.Linear(f, f), nn.ReLU())
        self.gru = nn.GRU(f, cfg["hidden"], batch_first=True)
        self.out = nn.Linear(cfg["hidden"], cfg["vocab"])

    def forward(self, windows, y_prev):  # (B, T, C, W), (B, T) long -> (B, T, V)
        B, T = y_prev.shape
        m = self.enc(windows.reshape(B * T, self.cfg["in_channels"], self.cfg["window"])).view(B, T, -1)
        h, _ = self.gru(self.fuse(torch.cat([m, self.emb(y_prev)], dim=-1)))
        return F.log_softmax(self.out(h), dim=-1)

    def step(self, m_t, y_prev, h):  # (B, M), (B,) long, (1, B, H) or None
        z = self.fuse(torch.cat([m_t, self.emb(y_prev)], dim=-1)).unsqueeze(1)
        o, h = self.gru(z, h)
        return F.log_softmax(self.out(o[:, 0]), dim=-1), h


CAU_DEFAULT = {"in_channels": 14, "window": 1000, "enc_channels": [32, 32, 64, 64, 64], "kernel": 5, "stride": 2,
               "m_dim": 64, "emb_dim": 128, "hidden": 64, "vocab": 167}


# ---- InpaintNet --------------------------------------------------------------------------------

def conv1d_stack(cin, cout, hidden, n, k):
    layers = []
    for i in range(n):
        a = cin if i == 0 else hidden
        b = cout if i == n - 1 else hidden
        layers.append(nn.Conv1d(a, b, k, padding=k // 2))
        if i < n - 1:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


def double_conv(cin, cout):
    return nn.Sequential(nn.Conv2d(cin, cout, 3, padding=1), nn.ReLU(), nn.Conv2d(cout, cout, 3, padding=1), nn.ReLU())


class UNet(nn.Module):
    def __init__(self, chans, bottleneck):
        super().__init__()
        self.downs = nn.ModuleList()
        cin = 1
        for c in chans:
            self.downs.append(double_conv(cin, c))
            cin = c
        self.pool = nn.MaxPool2d(2)
        self.bottleneck = double_conv(cin, bottleneck)
        self.ups, self.up_convs = nn.ModuleList(), nn.ModuleList()
        cin = bottleneck
        for c in reversed(chans):
            self.ups.append(nn.ConvTranspose2d(cin, c, 2, stride=2))
            self.up_convs.append(double_conv(2 * c, c))
            cin = c
        self.head = nn.Conv2d(chans[0], 1, 1)

    def forward(self, x):
        skips = []
        for d in self.downs:
            x = d(x)
            skips.append(x)
            x = self.pool(x)
        x = self.bottleneck(x)
        for up, uc, s in zip(self.ups, self.up_convs, reversed(skips)):
            x = uc(torch.cat([up(x), s], dim=1))
        return self.head(x)


class InpaintNet(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        self.cfg = cfg
        self.frame_enc = conv1d_stack(cfg["params"], cfg["feat"], cfg["hidden"], cfg["frame_layers"], cfg["kernel"])
        self.unet = UNet(cfg["unet_channels"], cfg["bottleneck"])
        self.frame_dec = conv1d_stack(cfg["feat"], cfg["params"], cfg["hidden"], cfg["frame_layers"], cfg["kernel"])

    def forward(self, x):  # (N, T, P) -> (N, T, P)
        c = self.cfg
        h = self.frame_enc(x.transpose(1, 2))
        img = h.transpose(1, 2).unsqueeze(1)
        p = (c["feat_pad"] - c["feat"]) // 2
        img = F.pad(img, (p, c["feat_pad"] - c["feat"] - p))
        img = self.unet(img)[..., p:p + c["feat"]]
        return self.frame_dec(img.squeeze(1).transpose(1, 2)).transpose(1, 2)


def inpaint_config(part="joint", plan="flat32"):
    chans, bott = ([32, 32, 32, 32], 32) if plan == "flat32" else ([32, 64, 128, 256], 256)
    return {"params": 96 if part == "joint" else 7, "frames": 192, "feat": 84, "feat_pad": 96, "hidden": 128,
            "frame_layers": 6, "kernel": 3, "unet_channels": chans, "bottleneck": bott}


# ---- losses as choreo defines them -------------------------------------------------------------

def geodesic_loss(pred, target, reduction="sum"):
    """pred, target (..., 4) quaternions (w, x, y, z); pred normalised; θ = 2·atan2(|v|, |w|) of conj(q̂)⊗q."""
    q = pred / pred.norm(dim=-1, keepdim=True)
    w1, v1 = q[..., :1], -q[..., 1:]  # conjugate
    w2, v2 = target[..., :1], target[..., 1:]
    w = w1 * w2 - (v1 * v2).sum(-1, keepdim=True)
    v = w1 * v2 + w2 * v1 + torch.cross(v1, v2, dim=-1)
    theta = 2 * torch.atan2(v.norm(dim=-1), w[..., 0].abs())
    return theta.sum() if reduction == "sum" else theta.mean()

#!/usr/bin/python3
"""choreo vs PyTorch on CPU, side by side in one invocation, as a table of ratios choreo/PyTorch.

For each thread count (default 1 and 2) this runs the PyTorch versions of choreo's benchmark cases in a
worker subprocess, then `choreo bench --threads N --json ...`, and prints median times and the ratios
choreo_median / torch_median and choreo_min / torch_min per case (< 1 means choreo is faster).

The PyTorch models are tools/choreo_torch.py's mirrors of choreo's own modules (nn/inpaint_net.h, nn/cau_predictor.h, core/ops.h):
same layers, shapes, losses (choreo's geodesic loss is 2·atan2(|v|, |w|) of the relative quaternion,
summed), optimizers and hyper-parameters, and the same timing method as choreo's harness: warm-up,
then >= --min-reps repetitions and >= --min-seconds, median and min wall time.

PyTorch's BLAS: Debian's default libblas.so.3 is the reference BLAS; this script re-executes itself with
LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-openmp (libopenblas0-openmp) unless --blas default,
and reports which BLAS library is really mapped into the worker.

Usage:
  /usr/bin/python3 benchmarks/torch_compare.py [--choreo build/choreo] [--threads 1,2] [--quick]
        [--case SUBSTR] [--json-out FILE] [--no-wait] [--blas openblas|default]
  /usr/bin/python3 benchmarks/torch_compare.py --table-from FILE   # the table of a saved report
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
OPENBLAS_DIR = "/usr/lib/x86_64-linux-gnu/openblas-openmp"


# ---- shared machine: wait until the others are quiet ------------------------------------------------
def _machine_busy_s():
    with open("/proc/stat") as f:
        v = f.readline().split()
    return (int(v[1]) + int(v[2]) + int(v[3]) + int(v[6]) + int(v[7])) / os.sysconf("SC_CLK_TCK")


def _own_cpu_s():
    r = resource.getrusage(resource.RUSAGE_SELF)
    c = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime + c.ru_utime + c.ru_stime


def wait_for_quiet(max_wait_s, window_s=2.0, thresh=0.25):
    """Waits until other processes use < thresh CPUs over window_s (or max_wait_s passed)."""
    t_start = time.perf_counter()
    while True:
        b0, o0, t0 = _machine_busy_s(), _own_cpu_s(), time.perf_counter()
        time.sleep(window_s)
        foreign = max(0.0, (_machine_busy_s() - b0) - (_own_cpu_s() - o0)) / (time.perf_counter() - t0)
        if foreign < thresh or time.perf_counter() - t_start > max_wait_s:
            return {"waited_s": round(time.perf_counter() - t_start, 1), "foreign_cpus": round(foreign, 2)}


# ---- the PyTorch worker -------------------------------------------------------------------------------
def worker(args):
    import torch
    import torch.nn as nn
    import torch.nn.functional as F

    torch.set_num_threads(args.threads)
    try:
        torch.set_num_interop_threads(1)
    except RuntimeError:
        pass
    torch.manual_seed(0)

    def bench(fn, warmup=2):
        for _ in range(warmup):
            fn()
        ts = []
        start = time.perf_counter()
        while len(ts) < args.min_reps or time.perf_counter() - start < args.min_seconds:
            t0 = time.perf_counter()
            fn()
            ts.append((time.perf_counter() - t0) * 1e3)
            if len(ts) >= 1000:
                break
        return {"reps": len(ts), "median_ms": statistics.median(ts), "min_ms": min(ts)}

    # -- the networks: tools/choreo_torch.py mirrors nn/inpaint_net.h and nn/cau_predictor.h module for
    # module (the same file the checkpoint-loading test uses), and choreo's geodesic loss
    sys.path.insert(0, os.path.join(REPO, "tools"))
    from choreo_torch import CAU_DEFAULT, CAUPredictor, InpaintNet, geodesic_loss, inpaint_config

    def motion_batch(N, P, gen):
        gt = torch.randn(N, 192, P, generator=gen)
        if P == 96:
            gt = F.normalize(gt.view(N, 192, 24, 4), dim=-1).view(N, 192, 96)
        else:
            gt = torch.cat([gt[..., :3] * 0.1, F.normalize(gt[..., 3:], dim=-1)], dim=-1)
        x = gt.clone()
        x[:, 64:128] = 0
        return x, gt

    # -- the cases (names as in `choreo bench --list`)
    cases = {}

    def micro(name, mod, x_shape, bwd):
        x = torch.randn(*x_shape, requires_grad=bwd)
        with torch.no_grad():
            y = mod(x)
            y = y[0] if isinstance(y, tuple) else y
        g = torch.randn_like(y)

        def fwd():
            with torch.no_grad():
                mod(x)

        def fwd_bwd():
            x.grad = None
            for p in mod.parameters():
                p.grad = None
            y = mod(x)
            y = y[0] if isinstance(y, tuple) else y
            y.backward(g)

        cases[name] = fwd_bwd if bwd else fwd

    for bwd in (False, True):
        sfx = "_fwd_bwd" if bwd else "_fwd"
        micro("conv2d" + sfx, nn.Conv2d(32, 32, 3, padding=1), (48, 32, 192, 96), bwd)
        micro("conv_transpose2d" + sfx, nn.ConvTranspose2d(32, 32, 2, stride=2), (48, 32, 96, 48), bwd)
        micro("max_pool2d" + sfx, nn.MaxPool2d(2), (48, 32, 192, 96), bwd)
        micro("conv1d" + sfx, nn.Conv1d(64, 64, 5, padding=2), (8, 64, 1000), bwd)
        micro("gru" + sfx, nn.GRU(192, 64, batch_first=True), (8, 60, 192), bwd)

    pred = torch.randn(48, 192, 24, 4, requires_grad=True)
    target = F.normalize(torch.randn(48, 192, 24, 4), dim=-1)

    def geo():
        pred.grad = None
        geodesic_loss(pred, target).backward()

    cases["geodesic_fwd_bwd"] = geo

    def add_inpaint(part, plan):
        P = 96 if part == "joint" else 7
        cfg = inpaint_config(part, "flat32" if plan == "flat32" else "32-64-128-256")
        tag = "inpaint_" + part + ("" if plan == "flat32" else "_unet256")
        gen = torch.Generator().manual_seed(0)

        def make_train():
            model = InpaintNet(cfg).train()
            x, gt = motion_batch(48, P, gen)
            opt = torch.optim.Adam(model.parameters(), lr=1e-3)
            gtq = gt.view(48, 192, 24, 4) if P == 96 else None

            def step():
                opt.zero_grad(set_to_none=False)
                out = model(x)
                loss = geodesic_loss(out.view(48, 192, 24, 4), gtq) if P == 96 else F.l1_loss(out, gt)
                loss.backward()
                opt.step()
            return step

        cases[tag + "_train"] = ("lazy", make_train)
        for N in (1, 48):
            def make_infer(N=N):
                model = InpaintNet(cfg).eval()
                x, _ = motion_batch(N, P, gen)

                def fwd():
                    with torch.no_grad():
                        model(x)
                return fwd
            cases[f"{tag}_infer_b{N}"] = ("lazy", make_infer)

    for plan in ("flat32", "32-64-128-256"):
        for part in ("joint", "root"):
            add_inpaint(part, plan)

    def make_cau_train():
        model = CAUPredictor(CAU_DEFAULT).train()
        windows = torch.randn(8, 60, 14, 1000)
        tgt = torch.randint(0, 167, (8, 60))
        y_prev = torch.cat([torch.full((8, 1), 164), tgt[:, :-1]], dim=1)
        opt = torch.optim.RMSprop(model.parameters(), lr=1e-3)

        def step():
            opt.zero_grad(set_to_none=False)
            loss = F.nll_loss(model(windows, y_prev).reshape(480, 167), tgt.reshape(480))
            loss.backward()
            opt.step()
        return step

    def make_cau_infer():
        model = CAUPredictor(CAU_DEFAULT).eval()
        windows = torch.randn(60, 1, 14, 1000)

        def infer():
            with torch.no_grad():
                y, h = torch.tensor([164]), None
                for t in range(60):
                    logp, h = model.step(model.enc(windows[t]), y, h)
                    y = logp.argmax(-1)
        return infer

    cases["cau_train"] = ("lazy", make_cau_train)
    cases["cau_infer_b1"] = ("lazy", make_cau_infer)

    results = {}
    for name, fn in cases.items():
        if args.case and args.case not in name:
            continue
        if any(k and k in name for k in args.skip.split(",")):
            continue
        if isinstance(fn, tuple):
            fn = fn[1]()
        results[name] = bench(fn)
        results[name]["threads"] = args.threads
        print(f"  torch {name:32s} {results[name]['median_ms']:10.3f} ms", file=sys.stderr, flush=True)

    # which BLAS is really mapped (after the work, so a lazily loaded BLAS has been loaded)
    with open("/proc/self/maps") as f:
        libs = sorted({os.path.realpath(l.split()[-1]) for l in f if "blas" in l and ".so" in l and "/" in l})
    env = {"torch": torch.__version__, "threads": torch.get_num_threads(), "blas_libs_mapped": libs,
           "mkldnn": torch.backends.mkldnn.is_available(), "LD_LIBRARY_PATH": os.environ.get("LD_LIBRARY_PATH")}
    if any("openblas" in p for p in libs):
        try:
            import ctypes
            lib = ctypes.CDLL("libopenblas.so.0")
            lib.openblas_get_corename.restype = ctypes.c_char_p
            lib.openblas_get_config.restype = ctypes.c_char_p
            env["openblas_core"] = lib.openblas_get_corename().decode()
            env["openblas_config"] = lib.openblas_get_config().decode()
        except OSError as e:
            env["openblas_core"] = repr(e)
    print(json.dumps({"env": env, "cases": results}))


# ---- the driver -----------------------------------------------------------------------------------------
def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--choreo", default=os.path.join(REPO, "build", "choreo"), help="the choreo binary")
    ap.add_argument("--threads", default="1,2", help="comma-separated thread counts")
    ap.add_argument("--quick", action="store_true", help="a fast look: no 32-64-128-256 plan, 0.3 s / 3 reps per case")
    ap.add_argument("--skip", default="", help="comma-separated: leave out cases whose name contains any of these")
    ap.add_argument("--case", default="", help="only cases whose name contains this")
    ap.add_argument("--min-seconds", type=float, default=None)
    ap.add_argument("--min-reps", type=int, default=None)
    ap.add_argument("--json-out", default=None, help="write everything measured here")
    ap.add_argument("--no-wait", action="store_true", help="do not wait for the machine to be quiet")
    ap.add_argument("--max-wait", type=float, default=120, help="seconds to wait for quiet before each run")
    ap.add_argument("--blas", choices=["openblas", "default"], default="openblas")
    ap.add_argument("--table-from", default=None, metavar="FILE",
                    help="print the ratio table of a report saved with --json-out, measuring nothing")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--threads-one", type=int, default=1, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.quick and "unet256" not in args.skip:
        args.skip = ",".join(filter(None, [args.skip, "unet256"]))
    if args.min_seconds is None:
        args.min_seconds = 0.3 if args.quick else 1.0
    if args.min_reps is None:
        args.min_reps = 3 if args.quick else 10

    if args.worker:
        args.threads = args.threads_one
        return worker(args)
    if args.table_from:
        try:
            with open(args.table_from) as f:
                report = json.load(f)
            threads = sorted(int(n) for n in report["choreo"])
        except (OSError, ValueError, KeyError) as e:
            sys.exit(f"torch_compare: {args.table_from}: not a report written by --json-out ({e})")
        print_table(report, threads)
        return

    if not os.path.exists(args.choreo):
        sys.exit(f"torch_compare: {args.choreo}: no such file (build choreo first, or pass --choreo PATH)")
    env = dict(os.environ)
    if args.blas == "openblas":
        if not os.path.isdir(OPENBLAS_DIR):
            sys.exit(f"torch_compare: {OPENBLAS_DIR} missing: apt-get install libopenblas0-openmp (or --blas default)")
        env["LD_LIBRARY_PATH"] = OPENBLAS_DIR + (":" + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")

    threads = [int(t) for t in args.threads.split(",") if t]
    report = {"torch": {}, "choreo": {}, "quiet": {}}
    for n in threads:
        cmd = [sys.executable, os.path.abspath(__file__), "--worker", "--threads-one", str(n),
               "--min-seconds", str(args.min_seconds), "--min-reps", str(args.min_reps), "--case", args.case,
               "--skip", args.skip]
        wenv = dict(env, OMP_NUM_THREADS=str(n))
        q = None if args.no_wait else wait_for_quiet(args.max_wait)
        print(f"[{n} thread(s)] PyTorch ... (quiet check: {q})", file=sys.stderr, flush=True)
        out = subprocess.run(cmd, env=wenv, stdout=subprocess.PIPE, check=True, text=True).stdout
        report["torch"][n] = json.loads(out.strip().splitlines()[-1])
        report["quiet"][f"torch_{n}"] = q

        with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as tf:
            jpath = tf.name
        ccmd = [args.choreo, "bench", "--threads", str(n), "--json", jpath, "--min-seconds", str(args.min_seconds),
                "--min-reps", str(args.min_reps)]
        if args.case:
            ccmd += ["--case", args.case]
        if args.skip:
            ccmd += ["--skip", args.skip]
        q = None if args.no_wait else wait_for_quiet(args.max_wait)
        print(f"[{n} thread(s)] choreo bench ... (quiet check: {q})", file=sys.stderr, flush=True)
        rc = subprocess.run(ccmd, env=dict(os.environ, OMP_NUM_THREADS=str(n)), stdout=sys.stderr).returncode
        with open(jpath) as f:
            report["choreo"][n] = json.load(f)
        os.unlink(jpath)
        report["quiet"][f"choreo_{n}"] = q
        if rc != 0:
            print(f"torch_compare: choreo bench exited {rc} (a case failed validation)", file=sys.stderr)
        if args.json_out:  # keep what was measured so far (long runs may be interrupted)
            with open(args.json_out, "w") as f:
                json.dump(report, f, indent=1)

    report["table"] = print_table(report, threads)
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump(report, f, indent=1)


def print_table(report, threads):
    """Prints the ratio table of a report (this run's, or one loaded by --table-from) and returns its rows.

    ratio = choreo median / PyTorch median; min_ratio = choreo min / PyTorch min. On a shared VM,
    interference only ever adds time, so the ratio of the minima is the steadier of the two."""
    key = lambda part, n: n if n in report[part] else str(n)  # JSON turns the thread counts into strings
    t_env = report["torch"][key("torch", threads[0])]["env"]
    print(f"PyTorch {t_env['torch']}, BLAS mapped: {', '.join(t_env['blas_libs_mapped']) or 'none'}"
          + (f" (OpenBLAS core {t_env.get('openblas_core')})" if "openblas_core" in t_env else "")
          + f", mkldnn {t_env['mkldnn']}")
    for n in threads:
        print(f"choreo FP32 FMA peak at {n} thread(s): {report['choreo'][key('choreo', n)]['fma_peak_gflops']:.1f} GFLOP/s")
    print()
    hdr = f"{'case':28s}" + "".join(f" {'torch_ms@' + str(n):>11s} {'choreo_ms@' + str(n):>12s} {'ratio@' + str(n):>8s}"
                                      f" {'min_ratio@' + str(n):>12s}" for n in threads) + "  choreo check"
    print(hdr)
    print("-" * len(hdr))
    names = [c["name"] for c in report["choreo"][key("choreo", threads[0])]["cases"]]
    rows = []
    for name in names:
        tname = name.replace("_direct", "")
        line = f"{name:28s}"
        check = ""
        row = {"case": name}
        for n in threads:
            cc = {c["name"]: c for c in report["choreo"][key("choreo", n)]["cases"]}.get(name)
            tc = report["torch"][key("torch", n)]["cases"].get(tname)
            ok = cc and cc["validation"] == "ok"
            cm, cmin = (cc["median_ms"], cc["min_ms"]) if ok else (None, None)
            tm, tmin = (tc["median_ms"], tc["min_ms"]) if tc else (None, None)
            ratio = cm / tm if cm and tm else None
            min_ratio = cmin / tmin if cmin and tmin else None
            check = cc["validation"] if cc else "missing"
            fmt = lambda v, w, f: f" {v:{w}.{f}f}" if v else f" {'-':>{w}s}"
            line += fmt(tm, 11, 3) + fmt(cm, 12, 3) + fmt(ratio, 8, 2) + fmt(min_ratio, 12, 2)
            row.update({f"torch_ms_{n}": tm, f"choreo_ms_{n}": cm, f"ratio_{n}": ratio,
                        f"torch_min_ms_{n}": tmin, f"choreo_min_ms_{n}": cmin, f"min_ratio_{n}": min_ratio})
        print(line + "  " + check)
        rows.append(row)
    return rows

if __name__ == "__main__":
    main()

"""Overheads of the Python package against Rust, measured in the same run, and fracal against
differint (PyPI) on the Grünwald–Letnikov and Riemann–Liouville half-derivative of f(t) = t.

    python python/bench/bench.py            # needs the release `ftc` (cargo build --release -p ftc-cli)
    pip install differint && python python/bench/bench.py --differint

Prints Markdown tables (the numbers of docs/python.md).
"""

import argparse
import json
import math
import pathlib
import subprocess
import time

import numpy as np

import fonftsm_ftc as ftc

ROOT = pathlib.Path(__file__).resolve().parents[2]


def best(f, repeats=5):
    """The fastest of `repeats` timings of `f()` (s)."""
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        out.append(time.perf_counter() - t0)
    return min(out)


def rust_rows(filter_):
    exe = ROOT / "target" / "release" / "ftc"
    p = subprocess.run([str(exe), "bench", "--json", "--filter", filter_], check=True, capture_output=True, text=True)
    return [json.loads(line) for line in p.stdout.splitlines()]


def control_overhead():
    # The controller of `ftc bench`'s smc-ftc/step/fonftsm-ftc-soe row: §6.2 gains, the default SOE.
    spec = ftc.run(ROOT / "scenarios/paper/section_6_2.toml", set={"simulation.horizon": 1e-3}, trace=False).result[
        "scenario"
    ]["controller"]
    spec["backend"] = {"kind": "soe", "tolerance": 1e-12, "window": 64, "horizon": 1 << 30}
    n = 20000
    refs = [ftc.reference_paper(k * 1e-3) for k in range(n)]
    states = [(r[0] + 1e-4 * math.sin(7e-3 * k), r[1] + 7e-4 * math.cos(7e-3 * k)) for k, r in enumerate(refs)]

    def loop():
        c = ftc.Controller(spec, "puma560-akb-explicit", 1e-3)
        for k in range(n):
            q, qd = states[k]
            qr, qdr, qddr = refs[k]
            c.control(k, q, qd, qr, qdr, qddr)

    # Sample indices must grow: each timing steps a fresh controller over the same samples.
    py = best(loop, repeats=3) / n
    rust = rust_rows("smc-ftc/step/fonftsm-ftc-soe")[0]["ns_per_op"] * 1e-9
    print("| call | Python (µs) | Rust step (µs, `ftc bench`, same run) | overhead (µs) |")
    print("|---|---|---|---|")
    print(f"| `Controller.control` (§6.2 FONFTSM-FTC) | {py * 1e6:.2f} | {rust * 1e6:.2f} | {(py - rust) * 1e6:.2f} |")


def stream_speed():
    n = 1_000_000
    x = np.sin(np.arange(n) * 1e-3)
    py = best(lambda: ftc.Operator("integral", 0.5, 1e-3, method="gl", backend="soe").run(x), repeats=3) / n
    soe = [r for r in rust_rows("fracal/soe/integral") if r["name"] == "fracal/soe/integral"]
    row = max(soe, key=lambda r: r["history"])
    rust = row["ns_per_op"] * 1e-9
    print(
        f"| `Operator.run`, 10⁶ samples, GL integral α = 0.5, SOE | {py * 1e9:.1f} ns/sample | "
        f"{rust * 1e9:.1f} ns/sample (history {row['history']}) | speed {rust / py:.2f}× Rust |"
    )


def differint_comparison():
    import differint.differint as df

    alpha = 0.5
    print("\n| samples | method | fracal, full history (s) | fracal, SOE (s) | differint (s) | fracal error (full / SOE) | differint error |")
    print("|---|---|---|---|---|---|---|")
    for n in (1_000, 10_000, 100_000):
        h = 1.0 / (n - 1)
        t = np.arange(n) * h
        exact = 2.0 * np.sqrt(t[-1] / math.pi)  # D^0.5 t at t = 1
        for name, method, dfun in (("GL", "gl", df.GL), ("RL (L1)", "trapezoid", df.RL)):
            fr = lambda: ftc.Operator("derivative", alpha, h, method=method, backend="full", capacity=n).run(t)[-1]
            soe = lambda: ftc.Operator("derivative", alpha, h, method=method, backend="soe").run(t)[-1]
            t_fr, t_soe = best(fr, repeats=3), best(soe, repeats=3)
            e_fr = f"{abs(fr() - exact):.1e} / {abs(soe() - exact):.1e}"
            if n <= 10_000 or name == "GL":
                d = lambda: dfun(alpha, lambda x: x, 0.0, 1.0, n)[-1]
                t_df = best(d, repeats=1)
                e_df = abs(d() - exact)
                print(f"| {n} | {name} | {t_fr:.4f} | {t_soe:.4f} | {t_df:.4f} | {e_fr} | {e_df:.1e} |")
            else:
                print(f"| {n} | {name} | {t_fr:.4f} | {t_soe:.4f} | (not run: 60 s at 10⁴, O(n²)) | {e_fr} | — |")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--differint", action="store_true")
    a = p.parse_args()
    control_overhead()
    stream_speed()
    if a.differint:
        differint_comparison()


if __name__ == "__main__":
    main()

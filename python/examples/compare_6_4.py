"""The paper's §6.4 comparison from Python: FONFTSM-FTC against NFTSMC-FTC (time-delay
estimation), both started on the reference with the §6.4 faults (joint 2's additive fault from
10 s, joint 3's 75 % loss from 20 s), 30 s each; the tracking error of every joint plotted when
matplotlib is installed.

    python python/examples/compare_6_4.py [--plot FILE.png]
"""

import argparse
import pathlib

import numpy as np

import fonftsm_ftc as ftc

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "paper" / "faults_on_reference.toml"

# NFTSMC-FTC with the gains the robustness campaign compares (scenarios/campaigns/robustness.toml).
NFTSMC_FTC = {"law": "nftsmc_ftc", "k1": 0.01, "k2": 10.0, "gamma1": 2.0, "gamma2": 5.0 / 3.0, "ka": 3.4588187648536746, "kb": 0.8840057864401462}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", type=pathlib.Path, help="write the figure here (needs matplotlib)")
    args = parser.parse_args()
    runs = {
        "FONFTSM-FTC": ftc.run(SCENARIO),
        "NFTSMC-FTC": ftc.run(SCENARIO, set={"controller": NFTSMC_FTC}),
    }
    print("| controller | RMSE per joint (rad) | max abs e after the first fault (rad) | peak abs τ (N·m) |")
    print("|---|---|---|---|")
    for name, r in runs.items():
        m = r.metrics
        fmt = lambda v: ", ".join(f"{x:.2e}" for x in v)
        print(f"| {name} | {fmt(m['rmse'])} | {fmt(m['max_abs_error_after_fault'])} | {fmt(m['peak_torque'])} |")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 7))
        for name, r in runs.items():
            for j, ax in enumerate(axes):
                ax.plot(r.trace["t"], np.abs(r.trace["e"][:, j]) + 1e-12, label=name)
                ax.set_yscale("log")
                ax.set_ylabel(f"|e{j + 1}| (rad)")
        axes[0].legend()
        axes[-1].set_xlabel("t (s)")
        fig.suptitle("§6.4: faults at 10 s (joint 2) and 20 s (joint 3)")
        fig.savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Chatter evidence of docs/controller.md section 1 from `quadmc rerun --csv` files.

Usage: scripts/controller_chatter.py RAW.csv FILTERED.csv [-o docs/figures/controller-chatter.png]
       [--window 10.0 10.3] [--rate 100]

Each CSV is one variant of one sample written by `quadmc rerun ... --csv DIR` at decimation 1
(every integrator step). Prints, per file, the per-update command jump (median, 95th
percentile over the updates after t = 1 s, all rotors) and the fraction of steps with a motor at
a voltage limit, and plots rotor 1's command, speed and voltage over the window.
"""
import argparse

import numpy as np


def load(path):
    d = np.genfromtxt(path, delimiter=",", names=True)
    names = d.dtype.names

    def cols(prefix):
        return np.column_stack([d[n] for n in names if n.startswith(prefix)])

    return {"t": d["ts"], "cmd": cols("rotor_speed_cmd"), "w": cols("rotor_speed_") [:, :4],
            "U": cols("motor_voltage")}


def stats(run, rate, vmax):
    t = run["t"]
    dt = t[1] - t[0]
    ratio = int(round(1.0 / (rate * dt)))
    c = run["cmd"][::ratio]
    jumps = np.abs(np.diff(c, axis=0))[t[::ratio][1:] > 1.0].ravel()
    U = run["U"]
    sat = ((U <= 0.0) | (U >= vmax)).any(axis=1).mean()
    return np.median(jumps), np.percentile(jumps, 95), sat


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("raw")
    ap.add_argument("filtered")
    ap.add_argument("-o", "--output", default="docs/figures/controller-chatter.png")
    ap.add_argument("--window", nargs=2, type=float, default=[10.0, 10.3])
    ap.add_argument("--rate", type=float, default=100.0, help="controller.rate_hz")
    ap.add_argument("--vmax", type=float, default=12.0, help="motor.voltage_max")
    a = ap.parse_args()
    runs = {"raw": load(a.raw), "filtered": load(a.filtered)}
    print("| derivative | command jump per update, median [rad/s] | 95th percentile [rad/s] |"
          " steps with a motor at a voltage limit |")
    print("|---|---|---|---|")
    for name, run in runs.items():
        med, p95, sat = stats(run, a.rate, a.vmax)
        print(f"| {name} | {med:.2f} | {p95:.2f} | {100 * sat:.1f} % |")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for name, run, style in (("raw", runs["raw"], "C3"), ("filtered", runs["filtered"], "C0")):
        t = run["t"]
        m = (t >= a.window[0]) & (t <= a.window[1])
        ax[0].step(t[m], run["cmd"][m, 0], where="post", color=style, label=f"{name}: command w_d1")
        ax[0].plot(t[m], run["w"][m, 0], color=style, ls=":", label=f"{name}: speed w_1")
        ax[1].plot(t[m], run["U"][m, 0], color=style, label=f"{name}: voltage U_1")
    ax[0].set_ylabel("rotor 1 [rad/s]")
    ax[1].set_ylabel("motor 1 voltage [V]")
    ax[1].axhline(a.vmax, color="k", lw=0.5)
    ax[1].axhline(0.0, color="k", lw=0.5)
    ax[1].set_xlabel("t [s]")
    for x in ax:
        x.legend(fontsize=7, loc="upper right", ncol=2)
        x.grid(alpha=0.3)
    fig.suptitle("factor-ablation sample 0, variant wind: raw vs filtered derivative")
    fig.tight_layout()
    fig.savefig(a.output, dpi=110)
    print("wrote", a.output)


if __name__ == "__main__":
    main()

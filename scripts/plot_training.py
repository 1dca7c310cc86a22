"""Training curve of an agent folder written by `prosthenv train`: episode return and length vs env
steps (Monitor logs in DIR/monitor/) and, when the run evaluated periodically (`--eval-freq`), the
benchmark's fall rate and knee/ankle RMSE on seeds 1000+ (DIR/evaluations.json) → DIR/training_curve.png.

    python scripts/plot_training.py DIR
"""

from __future__ import annotations

import argparse
import glob
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(folder: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(env steps, return, length) per episode. Each env's log is in time order (a resumed run appends
    to it, its clock restarting), so the x value is that env's cumulative steps × the number of envs."""
    files = sorted(glob.glob(os.path.join(folder, "monitor", "*.monitor.csv")))
    rows = []
    for path in files:
        data = np.genfromtxt(path, delimiter=",", skip_header=2, ndmin=2, invalid_raise=False)
        data = data[np.all(np.isfinite(data), axis=1)] if data.size else data  # drop repeated headers
        if data.size:
            rows.append(np.column_stack([np.cumsum(data[:, 1]) * len(files), data[:, 0], data[:, 1]]))
    if not rows:
        raise SystemExit(f"no monitor logs in {folder}/monitor")
    d = np.concatenate(rows)
    d = d[np.argsort(d[:, 0], kind="stable")]
    return d[:, 0], d[:, 1], d[:, 2]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder")
    args = ap.parse_args()
    steps, ret, length = load(args.folder)
    with open(os.path.join(args.folder, "config.json")) as f:
        cfg = json.load(f)
    evals = []
    if os.path.exists(os.path.join(args.folder, "evaluations.json")):
        with open(os.path.join(args.folder, "evaluations.json")) as f:
            evals = json.load(f)
    rows = 4 if evals else 2
    fig, ax = plt.subplots(rows, 1, figsize=(7, 2.3 * rows + 0.4), sharex=True)
    ax[0].plot(steps, ret, ".-")
    ax[0].set_ylabel("episode return")
    ax[1].plot(steps, length * 0.005, ".-")  # control period 5 ms (default control_hz 200)
    ax[1].set_ylabel("episode length [s]")
    if evals:
        t = [e["timesteps"] for e in evals]
        ax[2].plot(t, [e["fall_rate"] for e in evals], "o-")
        ax[2].set_ylabel(f"fall rate\n({evals[0]['episodes']}×{evals[0]['strides']} strides)")
        ax[2].set_ylim(-0.05, 1.05)
        for joint in ("knee", "ankle"):
            ax[3].plot(t, [e[f"rmse_{joint}"] for e in evals], "o-", label=joint)
        ax[3].set_ylabel("RMSE [rad]")
        ax[3].legend()
    ax[-1].set_xlabel("environment steps")
    title = f"{cfg['algo'].upper()} {'residual on ' + cfg['residual'] if cfg.get('residual') else ''} {cfg['env_kwargs']}"
    ax[0].set_title(title)
    fig.tight_layout()
    out = os.path.join(args.folder, "training_curve.png")
    fig.savefig(out, dpi=100)
    plt.close(fig)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()

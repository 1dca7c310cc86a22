"""Training curve of an agent folder written by `prosthenv train`: episode return and length vs env
steps, from the Monitor logs in DIR/monitor/ → DIR/training_curve.png.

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
    rows = []
    for path in sorted(glob.glob(os.path.join(folder, "monitor", "*.monitor.csv"))):
        data = np.genfromtxt(path, delimiter=",", skip_header=2, ndmin=2)
        if data.size:
            rows.append(data)
    if not rows:
        raise SystemExit(f"no monitor logs in {folder}/monitor")
    d = np.concatenate(rows)
    d = d[np.argsort(d[:, 2])]  # by wall time across envs
    return np.cumsum(d[:, 1]), d[:, 0], d[:, 1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder")
    args = ap.parse_args()
    steps, ret, length = load(args.folder)
    with open(os.path.join(args.folder, "config.json")) as f:
        cfg = json.load(f)
    fig, ax = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    ax[0].plot(steps, ret, ".-")
    ax[0].set_ylabel("episode return")
    ax[1].plot(steps, length * 0.005, ".-")  # control period 5 ms (default control_hz 200)
    ax[1].set_ylabel("episode length [s]")
    ax[1].set_xlabel("environment steps")
    title = f"{cfg['algo'].upper()} {'residual on ' + cfg['residual'] if cfg.get('residual') else ''} {cfg['env_kwargs']}"
    ax[0].set_title(title)
    fig.tight_layout()
    out = os.path.join(args.folder, "training_curve.png")
    fig.savefig(out, dpi=100)
    plt.close(fig)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()

"""Leaderboard plots (matplotlib PNGs) and the static ``leaderboard.html`` that embeds them.

Built from the run files of a suite only (no simulation), by :func:`write_report`, which
:func:`prosthenv.leaderboard.write_tables` calls after every leaderboard run:

* ``plots/<condition>_tracking.png`` — knee and ankle angle over the gait cycle, mean ± sd over all
  strides, against the reference (format of the thesis's Fig. 9.4), one row per policy;
* ``plots/<condition>_phase.png`` — phase portraits (angle vs. angular velocity, mean over strides);
* ``plots/<stem>_rmse.png`` — knee / ankle RMSE per policy and condition, with 95 % confidence intervals;
* ``plots/<stem>_fall_rate.png`` — fall rate per policy and condition, with Wilson 95 % intervals
  (``stem``: ``leaderboard``, or the suite's own, e.g. ``leaderboard_terrain``).
"""

from __future__ import annotations

import html
import os
from typing import Any

import numpy as np

MAX_TRACKING_ROWS = 16


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def display_name(policy: str) -> str:
    """Short label: ``sb3:results/agents/ppo_x/model.zip`` → ``sb3:ppo_x``."""
    if policy.startswith("sb3:"):
        return "sb3:" + os.path.basename(os.path.dirname(os.path.abspath(policy[4:])))
    return policy


def _arr(values: list) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def _walked(doc: dict) -> bool:
    """A run with enough gait-cycle samples to draw curves (every phase bin visited)."""
    g = doc.get("gait_cycle")
    return bool(g) and min(g["n"]) > 0


def tracking_plot(condition: str, docs: dict[str, dict], path: str) -> None:
    """Thesis Fig. 9.4 format: per policy, knee and ankle mean ± sd over strides vs. the reference."""
    plt = _plt()
    names = [p for p in docs if _walked(docs[p])][:MAX_TRACKING_ROWS]
    if not names:
        return
    fig, axes = plt.subplots(len(names), 2, figsize=(9, 1.9 * len(names) + 0.6), sharex=True, squeeze=False)
    for row, name in enumerate(names):
        g, s = docs[name]["gait_cycle"], docs[name]["summary"]
        x = 100 * np.asarray(g["phase"])
        for col, joint in enumerate(("knee", "ankle")):
            ax = axes[row, col]
            m, sd = np.degrees(_arr(g[f"{joint}_mean"])), np.degrees(_arr(g[f"{joint}_sd"]))
            ax.plot(x, np.degrees(_arr(g[f"{joint}_ref_mean"])), "k--", lw=1.2, label="reference")
            ax.fill_between(x, m - sd, m + sd, color="C0", alpha=0.3, lw=0)
            ax.plot(x, m, color="C0", lw=1.5, label="mean ± sd")
            rmse = s.get(f"rmse_{joint}")
            ax.set_title(f"{display_name(name)} — {joint}" + (f" (RMSE {rmse:.3f} rad)" if rmse is not None else ""), fontsize=9)
            ax.set_ylabel("deg", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("prosthesis gait cycle (%)", fontsize=8)
    axes[0, 0].legend(fontsize=7, loc="upper left")
    fig.suptitle(f"{condition}: tracking over the gait cycle (0 % = prosthesis heel strike)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / fig.get_figheight()))
    fig.savefig(path, dpi=90)
    plt.close(fig)


def phase_plot(condition: str, docs: dict[str, dict], path: str) -> None:
    """Phase portraits (angle vs. velocity) of the mean stride; the reference's at the measured cadence."""
    plt = _plt()
    names = [p for p in docs if _walked(docs[p])][:MAX_TRACKING_ROWS]
    if not names:
        return
    cols = min(4, len(names))
    rows = -(-len(names) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.0 * cols, 2.7 * rows + 0.5), squeeze=False)
    for k, name in enumerate(names):
        ax = axes[k // cols, k % cols]
        g, s = docs[name]["gait_cycle"], docs[name]["summary"]
        stride_time = (s.get("stride_length_m") or 0.0) / max(s.get("speed_mps") or 0.0, 1e-6)
        for joint, color in (("knee", "C0"), ("ankle", "C3")):
            q, w = _arr(g[f"{joint}_mean"]), _arr(g[f"{joint}_vel_mean"])
            ax.plot(np.append(q, q[0]), np.append(w, w[0]), color=color, lw=1.4, label=joint)
            if stride_time > 0:
                r = _arr(g[f"{joint}_ref_mean"])
                dr = np.gradient(np.concatenate([r[-1:], r, r[:1]]), 1.0 / g["bins"])[1:-1] / stride_time
                ax.plot(np.append(r, r[0]), np.append(dr, dr[0]), color=color, ls="--", lw=0.9, alpha=0.7)
        ax.set_title(display_name(name), fontsize=9)
        ax.set_xlabel("angle (rad)", fontsize=8)
        ax.set_ylabel("velocity (rad/s)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for k in range(len(names), rows * cols):
        axes[k // cols, k % cols].axis("off")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"{condition}: phase portraits, mean stride (solid) and reference (dashed)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.4 / fig.get_figheight()))
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _bars(board: dict, path: str, panels: list[tuple[str, str, str]], title: str) -> None:
    plt = _plt()
    conditions = list(board["conditions"])
    policies = sorted({r["policy"] for rows in board["conditions"].values() for r in rows})
    if not policies:
        return
    fig, axes = plt.subplots(len(panels), 1, figsize=(max(8, 0.75 * len(policies) * len(conditions) / 2 + 3),
                                                       3.2 * len(panels) + 1.2), squeeze=False)
    width = 0.8 / max(len(conditions), 1)
    x = np.arange(len(policies))
    for ax, (key, ci_key, label) in zip(axes[:, 0], panels):
        for j, cond in enumerate(conditions):
            by = {r["policy"]: r for r in board["conditions"][cond]}
            vals = np.array([np.nan if by.get(p, {}).get(key) is None else by[p][key] for p in policies])
            lo, hi = [], []
            for p, v in zip(policies, vals):
                ci = by.get(p, {}).get("ci95", {}).get(ci_key) if ci_key else None
                lo.append(v - ci[0] if ci and np.isfinite(v) else 0.0)
                hi.append(ci[1] - v if ci and np.isfinite(v) else 0.0)
            ax.bar(x + (j - (len(conditions) - 1) / 2) * width, vals, width, yerr=[lo, hi], capsize=2,
                   label=cond, color=f"C{j}", error_kw={"lw": 0.8})
        ax.set_xticks(x)
        ax.set_xticklabels([display_name(p) for p in policies], rotation=35, ha="right", fontsize=8)
        ax.set_ylabel(label, fontsize=9)
        ax.grid(axis="y", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def write_report(board: dict, docs: dict[str, dict[str, dict]], out: str, stem: str = "leaderboard") -> str:
    """Write the PNGs and ``<stem>.html``; ``docs[condition][policy]`` are the run documents."""
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)
    images: list[tuple[str, str]] = []
    _bars(board, os.path.join(plots, f"{stem}_rmse.png"),
          [("rmse_knee", "knee_all", "knee RMSE (rad)"), ("rmse_ankle", "ankle_all", "ankle RMSE (rad)")],
          "Tracking RMSE (all phases) with 95 % CI over seeds")
    _bars(board, os.path.join(plots, f"{stem}_fall_rate.png"), [("fall_rate", "fall_rate", "fall rate")],
          "Fall rate per condition with Wilson 95 % interval")
    images += [("RMSE per condition", f"plots/{stem}_rmse.png"), ("Fall rate per condition", f"plots/{stem}_fall_rate.png")]
    for cond, by_policy in docs.items():
        ranked = {r["policy"]: by_policy[r["policy"]] for r in board["conditions"].get(cond, []) if r["policy"] in by_policy}
        tracking_plot(cond, ranked, os.path.join(plots, f"{cond}_tracking.png"))
        phase_plot(cond, ranked, os.path.join(plots, f"{cond}_phase.png"))
        images += [(f"{cond}: tracking over the gait cycle", f"plots/{cond}_tracking.png"),
                   (f"{cond}: phase portraits", f"plots/{cond}_phase.png")]
    images = [(t, p) for t, p in images if os.path.exists(os.path.join(out, p))]
    path = os.path.join(out, f"{stem}.html")
    with open(path, "w") as f:
        f.write(html_page(board, images))
    return path


def _fmt(v: Any, n: int = 3) -> str:
    return "–" if v is None else f"{v:.{n}f}"


def _ci(r: dict, key: str, n: int = 3) -> str:
    ci = r.get("ci95", {}).get(key)
    return "" if not ci else f'<span class="ci">[{ci[0]:.{n}f}, {ci[1]:.{n}f}]</span>'


COLUMNS = ("#", "policy", "fall rate [95 % CI]", "strides", "RMSE knee [CI]", "RMSE ankle [CI]",
           "knee stance / swing", "ankle stance / swing", "mean cycle knee / ankle", "speed (target) m/s", "CoT", "torque RMS knee / ankle N·m",
           "CLF relax. active", "solve p50 / p99 µs")


def html_page(board: dict, images: list[tuple[str, str]]) -> str:
    """Static page: one ranked table per condition, then the plots. No scripts, no external assets."""
    e = html.escape
    from prosthenv.leaderboard import ranking_words, regenerate_command  # (leaderboard imports this module)

    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             f"<title>prosthenv leaderboard — {e(board['suite'])} v{board['version']}</title>",
             "<style>body{font-family:sans-serif;margin:2em;max-width:1400px;color:#222}"
             "table{border-collapse:collapse;margin-bottom:2em;font-size:13px}"
             "th,td{border:1px solid #ccc;padding:3px 7px;text-align:right}th{background:#f0f0f0}"
             "td.p{text-align:left;font-family:monospace}.ci{color:#777;font-size:11px;margin-left:4px}"
             "img{max-width:100%;border:1px solid #ddd;margin-bottom:1.5em}tr.fell td{color:#a33}</style>",
             "</head><body>",
             f"<h1>prosthenv leaderboard — suite <code>{e(board['suite'])}</code> v{board['version']}</h1>",
             f"<p>{e(board['description'])}. Ranked by fall rate, then {e(ranking_words(board))} RMSE (all phases, rad). "
             "Intervals: 95 % over seeds (Student-t; Wilson for the fall rate). CoT: prosthesis positive "
             "work / (body weight × distance). Mean cycle: RMSE of the mean gait cycle over all strides (the "
             "thesis's Table 9.1 definition). Metric definitions: <code>prosthenv/metrics.py</code>. "
             f"Regenerate: <code>{e(regenerate_command(board))}</code>.</p>"]
    for cond, rows in board["conditions"].items():
        parts.append(f'<h2 id="{e(cond)}">{e(cond)}</h2><table><tr>' + "".join(f"<th>{c}</th>" for c in COLUMNS) + "</tr>")
        for k, r in enumerate(rows, 1):
            cells = [str(k), f'<span title="{e(r["policy"])}">{e(display_name(r["policy"]))}</span>', f"{r['fall_rate']:.2f}{_ci(r, 'fall_rate', 2)}", f"{r['strides_mean']:.1f}",
                     f"{_fmt(r['rmse_knee'])}{_ci(r, 'knee_all')}", f"{_fmt(r['rmse_ankle'])}{_ci(r, 'ankle_all')}",
                     f"{_fmt(r['rmse_knee_stance'])} / {_fmt(r['rmse_knee_swing'])}",
                     f"{_fmt(r['rmse_ankle_stance'])} / {_fmt(r['rmse_ankle_swing'])}",
                     f"{_fmt(r.get('rmse_mean_cycle_knee'), 4)} / {_fmt(r.get('rmse_mean_cycle_ankle'), 4)}",
                     f"{_fmt(r['speed_mps'], 2)} ({r['target_speed_mps']:.2f})", _fmt(r.get("cost_of_transport")),
                     f"{_fmt(r.get('torque_rms_knee'), 1)} / {_fmt(r.get('torque_rms_ankle'), 1)}",
                     _fmt(r.get("clf_relaxation_active"), 2),
                     f"{_fmt(r.get('solve_time_us_p50'), 0)} / {_fmt(r.get('solve_time_us_p99'), 0)}"]
            cls = ' class="fell"' if r["fall_rate"] > 0 else ""
            parts.append(f"<tr{cls}>" + "".join(f'<td class="p">{c}</td>' if j == 1 else f"<td>{c}</td>"
                                                for j, c in enumerate(cells)) + "</tr>")
        parts.append("</table>")
    for title, src in images:
        parts.append(f'<h3>{e(title)}</h3><img src="{e(src)}" alt="{e(title)}">')
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"

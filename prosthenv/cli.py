"""``prosthenv`` command line: ``evaluate``, ``leaderboard``, ``train``, ``render``, ``list`` (``prosthenv --help``)."""

from __future__ import annotations

import argparse
import json
import sys

import gymnasium as gym


def _cmd_list(args: argparse.Namespace) -> int:
    import prosthenv
    from prosthenv.baselines import list_policies

    print("environments:", ", ".join(prosthenv.ENV_IDS))
    print("policies:    ", ", ".join(list_policies()))
    print("              plus trained agents, sb3:DIR/model.zip, and your own controllers, py:FILE.py:NAME "
          "(examples/my_controller.py)")
    from prosthenv.leaderboard import SUITES

    print("suites:      ", ", ".join(f"{k} (v{v['version']}: {v['description']})" for k, v in SUITES.items()))
    return 0


def _env_kwargs(text: str) -> dict | None:
    """Parse ``--env-kwargs``; on error print what was wrong and what is allowed, return None."""
    try:
        kwargs = json.loads(text) if text else {}
        if not isinstance(kwargs, dict):
            raise ValueError("must be a JSON object")
    except (json.JSONDecodeError, ValueError) as exc:
        print(f"error: --env-kwargs must be a JSON object, e.g. '{{\"subject\": \"S2\"}}' ({exc})", file=sys.stderr)
        return None
    return kwargs


def _cmd_leaderboard(args: argparse.Namespace) -> int:
    from prosthenv.leaderboard import main_cli

    policies = [p for p in args.policies.split(",") if p] or None
    return main_cli(args.suite, policies, args.out, args.workers, args.rerun_stale, args.dry_run)


def _cmd_compare(args: argparse.Namespace) -> int:
    from prosthenv.compare import compare, markdown

    try:
        result = compare(args.suite, args.a, args.b, args.out or None)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(markdown(args.suite, args.a, args.b, result), end="")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"suite": args.suite, "a": args.a, "b": args.b, "conditions": result}, f, indent=1)
    return 0


def _cmd_train(args: argparse.Namespace) -> int:
    import os
    import time

    from prosthenv.agents import ALGOS, EVAL_SEED, train
    from prosthenv.evaluate import evaluate, write_json

    if args.algo not in ALGOS:
        print(f"error: unknown algorithm {args.algo!r}; allowed: {', '.join(ALGOS)}", file=sys.stderr)
        return 2
    kwargs = _env_kwargs(args.env_kwargs)
    if kwargs is None:
        return 2
    t0 = time.perf_counter()
    try:
        path = train(args.algo, args.env, kwargs, args.timesteps, args.seed, args.out, args.residual,
                     args.residual_scale, args.n_envs, args.vec, progress=sys.stderr.isatty() and not args.no_progress,
                     eval_freq=args.eval_freq, eval_episodes=args.eval_episodes, eval_strides=args.eval_strides,
                     resume=args.resume)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"trained in {time.perf_counter() - t0:.0f} s, saved {path}")
    doc = evaluate(f"sb3:{path}", args.env, kwargs, args.eval_episodes, args.eval_strides, seed=EVAL_SEED)
    write_json(doc, os.path.join(args.out, "evaluation.json"))
    s = doc["summary"]
    print(f"evaluation of the final agent (seeds {EVAL_SEED}+, {args.eval_strides} strides): fall_rate={s['fall_rate']:.2f} strides_mean={s['strides_mean']:.1f} "
          f"rmse_knee={s['rmse_knee']} rmse_ankle={s['rmse_ankle']}")
    return 0


def _policy_env_kwargs(args: argparse.Namespace) -> dict | None:
    """Check ``--policy``, ``--env``, ``--env-kwargs``; print what was wrong and what is allowed."""
    import prosthenv
    from prosthenv.baselines import policy_error

    problem = policy_error(args.policy)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return None
    if args.env not in gym.registry or not args.env.startswith("prosthenv/"):
        print(f"error: unknown env id {args.env!r}; allowed: {', '.join(prosthenv.ENV_IDS)}", file=sys.stderr)
        return None
    return _env_kwargs(args.env_kwargs)


def _cmd_render(args: argparse.Namespace) -> int:
    from prosthenv.render import record

    kwargs = _with_disturbance(args, _policy_env_kwargs(args))
    if kwargs is None:
        return 2
    if not args.out.endswith((".mp4", ".gif")):
        print(f"error: --out must end in .mp4 or .gif, got {args.out!r}", file=sys.stderr)
        return 2
    try:
        r = record(args.policy, args.out, args.env, kwargs, args.seed, args.strides, args.fps, args.width, args.height)
    except (TypeError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {r['out']}: {r['frames']} frames at {r['fps']} fps, {r['strides']} strides"
          f"{' (fell)' if r['fell'] else ''}, {r['duration_s']:.1f} s simulated")
    return 0


def _with_disturbance(args: argparse.Namespace, kwargs: dict | None) -> dict | None:
    """Merge ``--disturbance JSON`` into the env kwargs (validated; errors say what is allowed)."""
    if kwargs is None or not getattr(args, "disturbance", ""):
        return kwargs
    from prosthenv.disturbance import DISTURBANCE_DEFAULTS, parse_disturbance

    try:
        d = json.loads(args.disturbance)
        parse_disturbance(d)
    except (json.JSONDecodeError, ValueError) as exc:
        print(f"error: --disturbance must be a JSON object with keys from {sorted(DISTURBANCE_DEFAULTS)}, "
              f"e.g. '{{\"push_x_n\": 40}}' ({exc})", file=sys.stderr)
        return None
    return {**kwargs, "disturbance": d}


def _cmd_mdt(args: argparse.Namespace, kwargs: dict) -> int:
    from prosthenv.disturbance import KINDS, mdt
    from prosthenv.evaluate import write_json

    kinds = sorted(KINDS) if args.mdt == "all" else [args.mdt]
    if any(k not in KINDS for k in kinds):
        print(f"error: --mdt must be one of {sorted(KINDS)} or all, got {args.mdt!r}", file=sys.stderr)
        return 2
    report = lambda msg: print("  " + msg, file=sys.stderr, flush=True)  # noqa: E731
    docs = [mdt(args.policy, k, args.env, kwargs, args.strides, args.episodes, args.seed, progress=report) for k in kinds]
    for d in docs:
        unit = "m" if d["kind"] == "obstacle" else "N"
        print(f"{args.policy} MDT {d['kind']}: {'≥ ' if d['capped'] else ''}{d['mdt']:g} {unit} ({len(d['trials'])} trials, "
              f"{d['strides']} strides, seeds {d['seeds']})")
    if args.out:
        write_json({"policy": args.policy, "mdt": docs}, args.out)
        print(f"wrote {args.out}")
    return 0


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from prosthenv.evaluate import evaluate, write_json

    kwargs = _with_disturbance(args, _policy_env_kwargs(args))
    if kwargs is None:
        return 2
    if args.episodes < 1 or args.strides < 1:
        print("error: --episodes and --strides must be >= 1", file=sys.stderr)
        return 2
    if args.mdt:
        try:
            return _cmd_mdt(args, kwargs)
        except (TypeError, ValueError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
    try:
        doc = evaluate(args.policy, args.env, kwargs, args.episodes, args.strides, args.seed, progress=True)
    except (TypeError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    s = doc["summary"]
    fmt = lambda v: "n/a" if v is None else f"{v:.4f}"  # noqa: E731
    print(f"{args.policy} on {args.env} {kwargs}: fall_rate={s['fall_rate']:.2f} strides_mean={s['strides_mean']:.1f} "
          f"rmse_knee={fmt(s['rmse_knee'])} rad rmse_ankle={fmt(s['rmse_ankle'])} rad "
          f"speed={fmt(s['speed_mps'])} m/s (target {doc['target_speed_mps']:.3f})")
    if args.out:
        write_json(doc, args.out)
        print(f"wrote {args.out}")
    return 0


def _policy_env_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--policy", required=True, help="registered policy name (see `prosthenv list`), sb3:PATH/model.zip, or your own controller: py:FILE.py:FACTORY")
    p.add_argument("--env", default="prosthenv/TransfemoralWalk-v0", help="environment id")
    p.add_argument("--env-kwargs", default="", help="JSON object of gymnasium.make kwargs")


def main(argv: list[str] | None = None) -> int:
    import signal

    # Ctrl-C / SIGINT always interrupts (also when started from a script or in the background, where
    # the shell starts processes with SIGINT ignored); the leaderboard keeps its finished runs.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    parser = argparse.ArgumentParser(prog="prosthenv", description="Prosthesis-control benchmark.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("evaluate", help="run seeded episodes of a policy and write one JSON document")
    _policy_env_args(p)
    p.add_argument("--episodes", type=int, default=5)
    p.add_argument("--strides", type=int, default=100, help="max strides per episode")
    p.add_argument("--seed", type=int, default=0, help="episode i is seeded seed + i")
    p.add_argument("--out", default="", help="output JSON file")
    p.add_argument("--disturbance", default="", help="JSON object: pushes / obstacle of the Azimi et al. 2019 "
                                                     "protocol, e.g. '{\"push_x_n\": 40}' (prosthenv.disturbance)")
    p.add_argument("--mdt", default="", help="instead of one evaluation, search the maximum disturbance "
                                             "tolerated without a fall: push_x, push_z, obstacle or all")
    p.set_defaults(func=_cmd_evaluate)
    p = sub.add_parser("leaderboard", help="run a benchmark suite over policies (parallel, resumable) and "
                                           "write OUT/leaderboard.md/.json and one JSON per run")
    p.add_argument("--suite", default="quick", help="suite name (see `prosthenv list`)")
    p.add_argument("--policies", default="", help="comma-separated policy names (default: all registered)")
    p.add_argument("--out", default="", help="output folder (default: results/, or results/quick/ for the quick "
                                             "suite, which would otherwise overwrite the full suite's tables)")
    p.add_argument("--workers", type=int, default=2, help="parallel processes")
    p.add_argument("--rerun-stale", action="store_true",
                   help="also re-run runs made by other code (another code fingerprint, or none recorded)")
    p.add_argument("--dry-run", action="store_true",
                   help="list the runs that would run and why (missing, suite version, agent files, or the "
                        "code that changed: modules, the policy, the versions), run nothing")
    p.set_defaults(func=_cmd_leaderboard)
    p = sub.add_parser("compare", help="paired comparison of two policies on a suite's run files (same seeds): "
                                       "mean difference of the RMSE and speed with 95 %% intervals, and the falls")
    p.add_argument("a", help="policy A (as named in the leaderboard)")
    p.add_argument("b", help="policy B")
    p.add_argument("--suite", default="full", help="suite whose run files to read (see `prosthenv list`)")
    p.add_argument("--out", default="", help="the leaderboard folder (default: the suite's)")
    p.add_argument("--json", default="", help="also write the comparison to this JSON file")
    p.set_defaults(func=_cmd_compare)
    p = sub.add_parser("train", help="train an SB3 agent (hyper-parameters: agents/hyperparams/<algo>.yml), "
                                     "save DIR/model.zip and evaluate it")
    p.add_argument("--algo", required=True, help="ppo, sac or td3")
    p.add_argument("--env", default="prosthenv/TransfemoralWalk-v0")
    p.add_argument("--env-kwargs", default="", help="JSON object of gymnasium.make kwargs")
    p.add_argument("--timesteps", type=int, default=None, help="override the YAML n_timesteps")
    p.add_argument("--n-envs", type=int, default=None, help="override the YAML n_envs")
    p.add_argument("--vec", default="dummy", choices=("dummy", "subproc"), help="vectorised env class")
    p.add_argument("--residual", default=None,
                   help="train a residual on top of this baseline (e.g. pd); 'none': torques from scratch; "
                        "default: the YAML's env_wrapper")
    p.add_argument("--residual-scale", type=float, default=None,
                   help="residual torque range, fraction of τ_max (default: the YAML's)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--eval-freq", type=int, default=0,
                   help="evaluate with the benchmark metrics every N env steps (seeds 1000+), keep best_model.zip")
    p.add_argument("--eval-episodes", type=int, default=5, help="episodes per evaluation (periodic and final)")
    p.add_argument("--eval-strides", type=int, default=20, help="strides per evaluation episode")
    p.add_argument("--resume", action="store_true", help="continue from the newest checkpoint in --out")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_train)
    p = sub.add_parser("render", help="record an offscreen video of one seeded episode (MP4 or GIF)")
    _policy_env_args(p)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--strides", type=int, default=5, help="max strides")
    p.add_argument("--fps", type=int, default=50)
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--out", default="walk.mp4", help="output .mp4 or .gif")
    p.add_argument("--disturbance", default="", help="JSON object of disturbance settings (see evaluate)")
    p.set_defaults(func=_cmd_render)
    p = sub.add_parser("list", help="list environments, policies and suites")
    p.set_defaults(func=_cmd_list)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())

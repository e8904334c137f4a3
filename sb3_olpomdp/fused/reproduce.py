"""``sb3-olpomdp reproduce``: the paper's Sec. 4 experiment on the fused engine (Figs. 6-9).

For every (alpha, beta) pair: R independent OLPOMDP runs of E episodes (500 steps each) on the chosen
start protocol, the 4-3-4 softmax network of Sec. 3.3 (``--net-arch`` to change it); per-episode returns
averaged in bins of 50 episodes; mean and spread over runs.  Written under ``--out``:

* ``settings/a<alpha>_b<beta>.npz`` -- per-run binned returns (R, E/50), final weights, the arguments;
  a setting already there (same episodes, protocol, seed, bin, net, at least as many runs) is skipped;
  a setting still being trained is checkpointed every minute to ``settings/a<alpha>_b<beta>.partial.npz``,
  so an interrupted reproduction resumes where it stopped, with the same numbers as an uninterrupted one;
* ``curves.csv`` -- alpha, beta, runs, episode (last of the bin), mean, std, sem, q25, q75 over runs;
* ``summary.csv`` / ``summary.md`` -- converged return (mean of the last 1000 episodes: mean, std over
  runs), episodes until the binned mean curve first reaches -150 and -120;
* ``tb/a<alpha>_b<beta>/`` -- TensorBoard scalars ``reproduce/mean_return``, ``reproduce/std_return``
  at step = episode;
* ``fig_alpha_<alpha>.png`` (Figs. 6-8) and ``fig9_trajectory.png`` (the best setting's best run rolled
  out on ``uris_auv``'s chase protocol).

Beyond the paper, the variants of ``sb3_olpomdp.OLPOMDP`` run on the engine too: ``--baseline average``
(OLGARB, Weaver & Tao 2001; ``--baseline-rate`` for an exponential average), ``--trace-reset``,
``--step-rule adam|rmsprop`` (``--step-rule-kwargs '{"beta1": 0.9}'``) and ``--init default`` (PyTorch's
``nn.Linear`` init instead of SB3's orthogonal one; ``--init uniform --init-scale S``: every weight uniform in
[-S, S], libpg's) and ``--obs-scale 0.05 0.318 0.333 0.333`` (fixed factors of the four inputs,
``OLPOMDPPolicy``'s ``obs_scale``).  What the paper leaves open about the task is an option too: ``--actions
combined`` (every action applies a surge and a yaw force, the env's other action set), ``--coefficients
'{"gamma_x": 6.0}'`` (model coefficients of eq. 10-11, as ``uris_auv`` env kwargs) and ``--eval-protocol fixed``
(train on ``--protocol``, e.g. ``random``, and plot fixed-corner episodes: every ``--eval-every`` training
episodes the current policy plays ``--bin`` evaluation episodes, no learning, whose mean is one point of the
curves).  A setting's ``meta`` records the options that differ
from the paper's algorithm (so settings of the paper's algorithm read as they always did), and one
``--out`` directory holds one variant: another variant needs its own directory.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import shlex
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.options import OLPOMDPOptions

PAPER_ALPHAS = (1e-6, 1e-5, 1e-4)
PAPER_BETAS = (0.999, 0.99, 0.97)
THRESHOLDS = (-150.0, -120.0)
CONVERGED_EPISODES = 1000


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse errors -> one line, exit 2
        raise UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="sb3-olpomdp reproduce", description=__doc__.split("\n\n")[0])
    p.add_argument("--alpha", type=float, nargs="+", default=list(PAPER_ALPHAS), help="step sizes (Table 1 line 8)")
    p.add_argument("--beta", type=float, nargs="+", default=list(PAPER_BETAS), help="trace discounts (line 7)")
    p.add_argument("--runs", type=int, default=100, help="independent runs per setting (paper: 100)")
    p.add_argument("--episodes", type=int, default=100_000, help="episodes per run (paper: 100,000)")
    p.add_argument("--protocol", choices=["fixed", "random", "chase"], default="fixed", help="start protocol")
    p.add_argument(
        "--eval-protocol",
        choices=["fixed", "random", "chase"],
        default=None,
        help="plot evaluation episodes of this protocol instead of the training episodes (see --eval-every)",
    )
    p.add_argument(
        "--eval-every",
        type=int,
        default=1000,
        help="with --eval-protocol: training episodes between evaluations of --bin episodes (one curve point)",
    )
    p.add_argument(
        "--actions",
        choices=["single", "combined"],
        default="single",
        help="the env's action set: single (one force per action) or combined (surge and yaw force together)",
    )
    p.add_argument(
        "--coefficients",
        type=str,
        default=None,
        metavar="JSON",
        help='model coefficients of eq. (10)-(11) as JSON, e.g. \'{"gamma_x": 6.0, "gamma_psi": 5.2}\'',
    )
    p.add_argument("--seed", type=int, default=0, help="master seed (run r uses SeedSequence(seed).spawn(R)[r])")
    p.add_argument("--out", type=Path, default=Path("reproduce"), help="output directory")
    p.add_argument("--bin", type=int, default=50, help="episodes per bin (paper: 50)")
    p.add_argument("--net-arch", type=int, nargs="+", default=[3], help="hidden layer sizes (paper: 3)")
    p.add_argument(
        "--baseline",
        choices=["none", "average"],
        default="none",
        help="reward baseline: none (Table 1) or average (OLGARB, Weaver & Tao 2001)",
    )
    p.add_argument(
        "--baseline-rate",
        type=float,
        default=None,
        help="with --baseline average: exponential rate in (0, 1] (default: the running mean)",
    )
    p.add_argument("--trace-reset", action="store_true", help="zero the trace at episode ends (paper: never)")
    p.add_argument(
        "--step-rule",
        choices=["sgd", "adam", "rmsprop"],
        default="sgd",
        help="step of Table 1 line 8: sgd (the paper), adam (Kingma & Ba 2015) or rmsprop",
    )
    p.add_argument(
        "--step-rule-kwargs",
        type=str,
        default=None,
        metavar="JSON",
        help='step rule options as JSON, e.g. \'{"beta1": 0.9, "beta2": 0.999, "eps": 1e-8}\'',
    )
    p.add_argument(
        "--init",
        choices=["ortho", "default", "uniform"],
        default="ortho",
        help="initial weights: ortho (SB3's, ortho_init=True), default (PyTorch's nn.Linear) or uniform (libpg's)",
    )
    p.add_argument("--init-scale", type=float, default=None, metavar="S", help="with --init uniform: U(-S, S)")
    p.add_argument(
        "--obs-scale",
        type=float,
        nargs=4,
        default=None,
        metavar="S",
        help="fixed factors of the inputs d, e, d_dot, e_dot, e.g. 0.05 0.318 0.333 0.333 (paper: none)",
    )
    p.add_argument("--chunk", type=int, default=500, help="episodes per kernel call (progress granularity)")
    p.add_argument("--threads", type=int, default=None, help="numba threads (default: all cores)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    return p


def setting_name(alpha: float, beta: float) -> str:
    """File stem of one (alpha, beta) setting."""
    return f"a{alpha:g}_b{beta:g}"


#: The flags of :class:`~sb3_olpomdp.options.OLPOMDPOptions`' fields, for its error messages.
_FLAGS = {
    "learning_rate": "--alpha", "beta": "--beta", "baseline_rate": "--baseline-rate", "step_rule_kwargs":
    "--step-rule-kwargs", "init_scale": "--init-scale", "obs_scale": "--obs-scale", "net_arch": "--net-arch",
}  # fmt: skip


def _check(args: argparse.Namespace) -> None:
    """``UsageError`` (one line, exit 2) naming the flag of the first bad argument."""
    if args.runs < 1:
        raise UsageError(f"--runs {args.runs} is not allowed: it must be >= 1")
    if args.bin < 1 or args.episodes < args.bin or args.episodes % args.bin:
        raise UsageError(f"--episodes {args.episodes} must be a positive multiple of --bin {args.bin}")
    if args.chunk < 1:
        raise UsageError(f"--chunk {args.chunk} is not allowed: it must be >= 1")
    if args.baseline_rate is not None and args.baseline != "average":
        raise UsageError(f"--baseline-rate {args.baseline_rate:g} needs --baseline average")
    if args.eval_protocol is not None and (args.eval_every < 1 or args.episodes % args.eval_every):
        raise UsageError(f"--episodes {args.episodes} must be a positive multiple of --eval-every {args.eval_every}")
    try:
        from uris_auv.target_following import make_coefficients

        for alpha, beta in itertools.product(args.alpha, args.beta):
            options_for(args, alpha, beta)
        make_coefficients(_json_object(args.coefficients, "--coefficients"))
    except (ValueError, TypeError) as err:  # the messages name the option and the allowed values
        message = str(err)
        for name, flag in _FLAGS.items():
            message = message.replace(f"{name}=", f"{flag} ")
        raise UsageError(message) from None


def options_for(args: argparse.Namespace, alpha: float, beta: float) -> OLPOMDPOptions:
    """The learning rule of the setting ``(alpha, beta)`` (``ValueError`` naming the option if one is bad)."""
    return OLPOMDPOptions(
        learning_rate=alpha,
        beta=beta,
        baseline=None if args.baseline == "none" else args.baseline,
        baseline_rate=args.baseline_rate,
        trace_reset=bool(args.trace_reset),
        step_rule=args.step_rule,
        step_rule_kwargs=_json_object(args.step_rule_kwargs, "--step-rule-kwargs"),
        init=args.init,
        init_scale=args.init_scale,
        obs_scale=args.obs_scale,
        net_arch=args.net_arch,
    )


def _json_object(text: str | None, flag: str) -> dict | None:
    """A JSON object given on the command line (None if not given); ``UsageError`` naming ``flag`` otherwise."""
    if text is None:
        return None
    try:
        value = json.loads(text)
    except json.JSONDecodeError as err:
        raise UsageError(f"{flag} {text!r} is not JSON: {err}") from None
    if not isinstance(value, dict):
        raise UsageError(f"{flag} {text!r} must be a JSON object")
    return value


#: Options of the variants as ``meta`` keys, with the value of the paper's algorithm.
VARIANT_DEFAULTS = {
    "baseline": None,
    "baseline_rate": None,
    "trace_reset": False,
    "step_rule": "sgd",
    "step_rule_kwargs": None,
    "init": "ortho",
    "obs_scale": None,
    "init_scale": None,
    "actions": "single",
    "coefficients": None,
    "eval_protocol": None,
    "eval_every": None,
}


def engine_variant(args: argparse.Namespace) -> dict:
    """The options of :class:`FusedOLPOMDP` besides alpha, beta and net_arch that the arguments ask for (the
    engine's keys of VARIANT_DEFAULTS); ``step_rule_kwargs`` keeps only the values that differ from the step rule's
    defaults (None if none does)."""
    options = options_for(args, args.alpha[0], args.beta[0])
    return {
        "baseline": options.baseline,
        "baseline_rate": options.baseline_rate,
        "trace_reset": options.trace_reset,
        "step_rule": options.step_rule,
        "step_rule_kwargs": options.changed_rule_kwargs,
        "init": options.init,
        "obs_scale": None if options.obs_scale is None else list(options.obs_scale),
        "init_scale": options.init_scale,
        "actions": args.actions,
        "coefficients": _json_object(args.coefficients, "--coefficients") or None,
    }


def curve_options(args: argparse.Namespace) -> dict:
    """What the curves show: training episodes, or ``--bin`` episodes of ``--eval-protocol`` every ``--eval-every``."""
    if args.eval_protocol is None:
        return {"eval_protocol": None, "eval_every": None}
    return {"eval_protocol": args.eval_protocol, "eval_every": int(args.eval_every)}


def variant_meta(meta_or_args: dict | argparse.Namespace) -> dict:
    """The variant options that differ from the paper's algorithm: what a setting's ``meta`` records."""
    if isinstance(meta_or_args, argparse.Namespace):
        found = engine_variant(meta_or_args) | curve_options(meta_or_args)
    else:
        found = meta_or_args
    return {k: found[k] for k, default in VARIANT_DEFAULTS.items() if k in found and found[k] != default}


def _meta(args: argparse.Namespace, alpha: float, beta: float) -> dict:
    """The setting's identity; the variant keys only when they differ from the default (old settings stay valid)."""
    return {
        "alpha": alpha,
        "beta": beta,
        "runs": args.runs,
        "episodes": args.episodes,
        "protocol": args.protocol,
        "seed": args.seed,
        "bin": args.bin,
        "net_arch": list(args.net_arch),
    } | variant_meta(args)


def _load(path: Path) -> tuple[dict, np.ndarray, np.ndarray] | None:
    if not path.exists():
        return None
    with np.load(path) as data:
        return json.loads(str(data["meta"])), data["binned"], data["theta"]


def _compatible(found: dict, wanted: dict) -> bool:
    keys = ("alpha", "beta", "episodes", "protocol", "seed", "bin", "net_arch")
    same = all(found.get(k) == wanted[k] for k in keys) and variant_meta(found) == variant_meta(wanted)
    return same and found.get("runs", 0) >= wanted["runs"]


def partial_path(out: Path, alpha: float, beta: float) -> Path:
    """Checkpoint of a setting still being trained (removed when the setting is saved)."""
    return out / "settings" / f"{setting_name(alpha, beta)}.partial.npz"


def run_setting(
    args: argparse.Namespace,
    alpha: float,
    beta: float,
    bar=None,
    checkpoint: Path | None = None,
    checkpoint_seconds: float = 60.0,
    max_chunks: int | None = None,
) -> tuple[np.ndarray, np.ndarray, float] | None:
    """Train ``args.runs`` learners for ``args.episodes`` episodes; return binned returns, weights, seconds.

    With ``checkpoint``, the engine's whole state and the bins so far are written there (atomically) at
    most every ``checkpoint_seconds`` and after the last chunk, and a compatible checkpoint found there is
    resumed: an interrupted setting continues from its last checkpoint and ends with the same numbers as an
    uninterrupted one.  ``max_chunks`` stops after that many chunks and returns None (for tests).
    """
    from sb3_olpomdp.fused.engine import FusedOLPOMDP

    engine = FusedOLPOMDP.from_options(
        options_for(args, alpha, beta),
        n_runs=args.runs,
        protocol=args.protocol,
        seed=args.seed,
        actions=args.actions,
        coefficients=engine_variant(args)["coefficients"],
    )
    meta = _meta(args, alpha, beta)
    curve = curve_options(args)
    n_bins = args.episodes // (curve["eval_every"] or args.bin)
    binned = np.zeros((args.runs, n_bins), dtype=np.float32)
    chunk = curve["eval_every"] or max(args.bin, (args.chunk // args.bin) * args.bin)
    done, seconds_before = 0, 0.0
    if checkpoint is not None and checkpoint.exists():
        with np.load(checkpoint) as data:
            if json.loads(str(data["meta"])) == meta:
                engine.load_state_dict({k[len("engine_") :]: data[k] for k in data.files if k.startswith("engine_")})
                binned[:] = data["binned"]
                done = int(data["done"])
                seconds_before = float(data["seconds"])
                print(f"[reproduce] {setting_name(alpha, beta)}: resumed at episode {done:,}", flush=True)
                if bar is not None:
                    bar.update(done)
    start = time.perf_counter()
    last_save, chunks = start, 0
    while done < args.episodes:
        n = min(chunk, args.episodes - done)
        returns = engine.learn_episodes(n, chunk_episodes=n)
        if curve["eval_protocol"] is None:
            b0 = done // args.bin
            binned[:, b0 : b0 + n // args.bin] = returns.reshape(args.runs, -1, args.bin).mean(axis=2)
        else:  # one point: --bin episodes of the current policy on the evaluation protocol, no learning
            binned[:, done // chunk] = evaluation_bin(engine, args, done // chunk)
        done += n
        chunks += 1
        if bar is not None:
            bar.update(n)
        now = time.perf_counter()
        stop = max_chunks is not None and chunks >= max_chunks and done < args.episodes
        if checkpoint is not None and (now - last_save >= checkpoint_seconds or done >= args.episodes or stop):
            engine_state = {f"engine_{k}": v for k, v in engine.state_dict().items()}
            seconds = seconds_before + now - start
            _write_npz(checkpoint, False, meta=json.dumps(meta), binned=binned, done=done, seconds=seconds,
                       **engine_state)  # fmt: skip
            last_save = now
        if stop:
            return None
    return binned, engine.theta, seconds_before + time.perf_counter() - start


def evaluation_bin(engine, args: argparse.Namespace, k: int) -> np.ndarray:
    """(R,) mean return of ``--bin`` fresh ``--eval-protocol`` episodes of each run's current (stochastic)
    policy, the ``k``-th evaluation (its own seed ``1000 + k`` for ``--seed 0``, so every point has new starts)."""
    from sb3_olpomdp.fused.engine import evaluate

    returns = evaluate(
        engine.theta, args.bin, engine.net_arch, args.eval_protocol, seed=args.seed * 1_000_003 + 1_000 + k,
        coefficients=engine.coefficients, episode_steps=engine.episode_steps, obs_scale=args.obs_scale,
        actions=engine.actions,
    )  # fmt: skip
    return returns.mean(axis=1)


def _write_npz(path: Path, compressed: bool, **arrays) -> None:
    """``np.savez`` (or ``savez_compressed``) to ``path`` atomically: the file is whole or absent."""
    tmp = path.with_name(path.name + ".tmp.npz")
    (np.savez_compressed if compressed else np.savez)(tmp, **arrays)
    os.replace(tmp, path)


def _save(path: Path, meta: dict, binned: np.ndarray, theta: np.ndarray) -> None:
    _write_npz(path, True, meta=json.dumps(meta), binned=binned, theta=theta)


def first_reach(episodes: np.ndarray, curve: np.ndarray, threshold: float) -> float:
    """Episode (bin end) at which ``curve`` first reaches ``threshold``; NaN if never."""
    hit = np.flatnonzero(curve >= threshold)
    return float(episodes[hit[0]]) if hit.size else float("nan")


def aggregate(out: Path, settings: Sequence[tuple[dict, np.ndarray, np.ndarray]], figures: bool = True) -> None:
    """Write curves.csv, summary.csv/.md, TensorBoard scalars and the figures from saved settings."""
    import pandas as pd

    curves, rows = [], []
    for meta, binned, _ in settings:
        b = meta.get("eval_every") or meta["bin"]  # training episodes per curve point
        episodes = (np.arange(binned.shape[1]) + 1) * b
        mean = binned.mean(axis=0)
        std = binned.std(axis=0, ddof=1) if binned.shape[0] > 1 else np.zeros_like(mean)
        q25, q75 = np.percentile(binned, [25, 75], axis=0)
        curves.append(
            pd.DataFrame(
                {"alpha": meta["alpha"], "beta": meta["beta"], "runs": binned.shape[0], "episode": episodes,
                 "mean": mean, "std": std, "sem": std / np.sqrt(binned.shape[0]), "q25": q25, "q75": q75}
            )
        )  # fmt: skip
        last = binned[:, -max(1, CONVERGED_EPISODES // b) :].mean(axis=1)
        rows.append(
            dict(
                alpha=meta["alpha"],
                beta=meta["beta"],
                runs=binned.shape[0],
                episodes=meta["episodes"],
                converged_mean=float(last.mean()),
                converged_std=float(last.std(ddof=1)) if last.size > 1 else 0.0,
                converged_best=float(last.max()),
                converged_worst=float(last.min()),
                **{f"episodes_to_{int(-t)}": first_reach(episodes, mean, t) for t in THRESHOLDS},
                seconds=meta.get("seconds", float("nan")),
                command=meta.get("command", ""),
            )
        )
    if not rows:
        return
    curves_df = pd.concat(curves, ignore_index=True)
    curves_df.to_csv(out / "curves.csv", index=False, float_format="%.4f")
    summary = pd.DataFrame(rows).sort_values(["alpha", "beta"], ascending=[True, False])
    summary.to_csv(out / "summary.csv", index=False)
    (out / "summary.md").write_text(summary_markdown(summary))
    _tensorboard(out, curves_df)
    if figures:
        from sb3_olpomdp.fused.figures import plot_learning_curves, plot_trajectory

        plot_learning_curves(curves_df, out)
        best = max(range(len(rows)), key=lambda i: rows[i]["converged_mean"])
        meta, binned, theta = settings[best]
        run = int(
            np.argmax(binned[:, -max(1, CONVERGED_EPISODES // meta.get("eval_every", meta["bin"])) :].mean(axis=1))
        )
        returns = plot_trajectory(
            theta[run], meta["net_arch"], out / "fig9_trajectory.png", n_jumps=6, seed=0,
            obs_scale=meta.get("obs_scale"),
            env_kwargs={"actions": meta.get("actions", "single"), "coefficients": meta.get("coefficients")},
            title=f"Fig. 9: run {run} of alpha={meta['alpha']:g}, beta={meta['beta']:g}; target jumps every 50 s",
        )  # fmt: skip
        (out / "fig9_trajectory.json").write_text(
            json.dumps({"alpha": meta["alpha"], "beta": meta["beta"], "run": run, "returns": returns}, indent=1)
        )


def summary_markdown(summary) -> str:
    """The Markdown table of converged performance and episodes to -150 / -120."""

    def fmt_ep(v: float) -> str:
        return "never" if not np.isfinite(v) else f"{int(v):,}"

    lines = [
        (
            "| alpha | beta | runs | converged return (last 1000 ep.), mean ± std over runs | best / worst run "
            "| episodes to -150 | episodes to -120 |"
        ),
        "|---|---|---|---|---|---|---|",
    ]
    for r in summary.itertuples():
        lines.append(
            f"| {r.alpha:g} | {r.beta:g} | {r.runs} | {r.converged_mean:.1f} ± {r.converged_std:.1f} "
            f"| {r.converged_best:.1f} / {r.converged_worst:.1f} | {fmt_ep(r.episodes_to_150)} "
            f"| {fmt_ep(r.episodes_to_120)} |"
        )
    return "\n".join(lines) + "\n"


def _tensorboard(out: Path, curves) -> None:
    from torch.utils.tensorboard import SummaryWriter

    for (alpha, beta), g in curves.groupby(["alpha", "beta"]):
        log_dir = out / "tb" / setting_name(alpha, beta)
        if log_dir.exists():
            for f in log_dir.glob("events.out.tfevents.*"):
                f.unlink()  # rewritten from the saved setting, never duplicated
        with SummaryWriter(str(log_dir)) as writer:
            for row in g.itertuples():
                writer.add_scalar("reproduce/mean_return", row.mean, global_step=int(row.episode))
                writer.add_scalar("reproduce/std_return", row.std, global_step=int(row.episode))


def _check_one_variant(out: Path, wanted: dict) -> None:
    """Refuse an ``--out`` whose settings (finished or partial) are of another variant: they would be mixed."""
    for path in sorted((out / "settings").glob("*.npz")) if (out / "settings").is_dir() else []:
        if ".tmp" in path.name:
            continue
        with np.load(path) as data:
            found = variant_meta(json.loads(str(data["meta"])))
        if found != wanted:
            raise UsageError(
                f"--out {out} holds {path.name} of another variant ({found or 'the paper algorithm'}, asked for "
                f"{wanted or 'the paper algorithm'}); use a separate --out for each variant"
            )


def reproduce_main(argv: list[str]) -> int:
    """Entry point of ``sb3-olpomdp reproduce`` (see the module docstring)."""
    args = build_parser().parse_args(argv)
    _check(args)
    if args.threads is not None:
        import numba

        if not 1 <= args.threads <= numba.config.NUMBA_NUM_THREADS:
            raise UsageError(f"--threads {args.threads}: allowed 1..{numba.config.NUMBA_NUM_THREADS}")
        numba.set_num_threads(args.threads)
    out: Path = args.out
    _check_one_variant(out, variant_meta(args))
    (out / "settings").mkdir(parents=True, exist_ok=True)
    command = "sb3-olpomdp reproduce " + " ".join(shlex.quote(a) for a in argv)
    pairs = [(a, b) for a in args.alpha for b in args.beta]
    todo = []
    for alpha, beta in pairs:
        found = _load(out / "settings" / f"{setting_name(alpha, beta)}.npz")
        if found is not None and _compatible(found[0], _meta(args, alpha, beta)):
            print(f"[reproduce] {setting_name(alpha, beta)}: already done ({found[0]['runs']} runs), skipped")
        else:
            todo.append((alpha, beta))
    bar = None
    if todo and not args.no_progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(todo) * args.episodes, unit="ep", desc="reproduce", file=sys.stderr)
    for alpha, beta in todo:
        if bar is not None:
            bar.set_postfix_str(f"alpha={alpha:g} beta={beta:g} runs={args.runs}")
        partial = partial_path(out, alpha, beta)
        binned, theta, seconds = run_setting(args, alpha, beta, bar, checkpoint=partial)
        meta = _meta(args, alpha, beta) | {
            "seconds": round(seconds, 1),
            "env_steps": args.runs * args.episodes * 500,
            "command": command,
        }
        _save(out / "settings" / f"{setting_name(alpha, beta)}.npz", meta, binned, theta)
        partial.unlink(missing_ok=True)
        print(
            f"[reproduce] {setting_name(alpha, beta)}: {args.runs} runs x {args.episodes} episodes in {seconds:.0f} s "
            f"({meta['env_steps'] / seconds / 1e6:.2f}M env-steps/s); last-bin mean {binned[:, -1].mean():.1f}",
            flush=True,
        )
    if bar is not None:
        bar.close()
    # aggregate everything in the directory (settings of earlier invocations too)
    settings = [
        s
        for p in sorted((out / "settings").glob("*.npz"))
        if ".partial" not in p.name and ".tmp" not in p.name and (s := _load(p)) is not None
    ]
    aggregate(out, settings, figures=not args.no_figures)
    print(f"[reproduce] wrote {out}/curves.csv, summary.md, tb/, figures")
    return 0

"""``sb3-olpomdp reproduce``: the paper's Sec. 4 experiment on the fused engine (Figs. 6-9).

For every (alpha, beta) pair: R independent OLPOMDP runs of E episodes (500 steps each) on the chosen
start protocol, the 4-3-4 softmax network of Sec. 3.3 (``--net-arch`` to change it); per-episode returns
averaged in bins of 50 episodes; mean and spread over runs.  Written under ``--out``:

* ``settings/a<alpha>_b<beta>.npz`` -- per-run binned returns (R, E/50), final weights, the arguments;
  a setting already there (same episodes, protocol, seed, bin, net, at least as many runs) is skipped;
* ``runs/a<alpha>_b<beta>/seed-<seed>/`` -- the setting as a task of ``compare``'s runner (the arguments are
  a ``multirun`` spec, the grid alpha x beta: :func:`sb3_olpomdp.harness.run.reproduce.reproduce_spec`; or
  ``--spec FILE``): ``task.json``, ``result.json``, ``run.log``, ``cell.npz`` and, while it is trained, the
  checkpoint ``cell.partial.npz`` (every minute and when interrupted), so an interrupted reproduction resumes
  where it stopped, with the same numbers as an uninterrupted one; ``--jobs`` / ``--backend ray`` run several
  settings at once;
* ``curves.csv`` -- alpha, beta (as given), runs, episode (last of the bin), mean, std, sem, q25, q75 over runs;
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
from pathlib import Path

import numpy as np

from sb3_olpomdp.errors import UsageError, UsageParser
from sb3_olpomdp.harness.spec.seeds import check_seed
from sb3_olpomdp.options import OLPOMDPOptions

PAPER_ALPHAS = (1e-6, 1e-5, 1e-4)
PAPER_BETAS = (0.999, 0.99, 0.97)
#: the env id of each start protocol (the spec's ``env``)
PROTOCOL_ENVS = {
    "fixed": "URIS/TargetFollowingFixed-v0",
    "random": "URIS/TargetFollowing-v0",
    "chase": "URIS/TargetFollowingChase-v0",
}
RUNS_DIR = "runs"


def build_parser() -> argparse.ArgumentParser:
    from uris_auv.dynamics import ACTION_SETS

    from sb3_olpomdp.options import INITS, STEP_RULE_KWARGS

    protocols = ["fixed", "random", "chase"]
    p = UsageParser(prog="sb3-olpomdp reproduce", description=__doc__.split("\n\n")[0])
    add = p.add_argument
    # fmt: off
    add("--alpha", type=float, nargs="+", default=list(PAPER_ALPHAS), help="step sizes (Table 1 line 8)")
    add("--beta", type=float, nargs="+", default=list(PAPER_BETAS), help="trace discounts (line 7)")
    add("--runs", type=int, default=100, help="independent runs per setting (paper: 100)")
    add("--episodes", type=int, default=100_000, help="episodes per run (paper: 100,000)")
    add("--protocol", choices=protocols, default="fixed", help="start protocol")
    add("--eval-protocol", choices=protocols, default=None,
        help="plot evaluation episodes of this protocol instead of the training episodes (see --eval-every)")
    add("--eval-every", type=int, default=1000,
        help="with --eval-protocol: training episodes between evaluations of --bin episodes (one curve point)")
    add("--actions", choices=list(ACTION_SETS), default="single",
        help="the env's action set: single (one force per action) or combined (surge and yaw force together)")
    add("--coefficients", type=str, default=None, metavar="JSON",
        help='model coefficients of eq. (10)-(11) as JSON, e.g. \'{"gamma_x": 6.0, "gamma_psi": 5.2}\'')
    add("--seed", type=int, default=0, help="master seed (run r uses SeedSequence(seed).spawn(R)[r])")
    add("--out", type=Path, default=Path("reproduce"), help="output directory")
    add("--bin", type=int, default=50, help="episodes per bin (paper: 50)")
    # OLPOMDP's options beyond alpha and beta (sb3_olpomdp.options.OLPOMDPOptions checks them all)
    add("--net-arch", type=int, nargs="+", default=[3], help="hidden layer sizes (paper: 3)")
    add("--baseline", choices=["none", "average"], default="none",
        help="reward baseline: none (Table 1) or average (OLGARB, Weaver & Tao 2001)")
    add("--baseline-rate", type=float, default=None,
        help="with --baseline average: exponential rate in (0, 1] (default: the running mean)")
    add("--trace-reset", action="store_true", help="zero the trace at episode ends (paper: never)")
    add("--step-rule", choices=list(STEP_RULE_KWARGS), default="sgd",
        help="step of Table 1 line 8: sgd (the paper), adam (Kingma & Ba 2015) or rmsprop")
    add("--step-rule-kwargs", type=str, default=None, metavar="JSON",
        help='step rule options as JSON, e.g. \'{"beta1": 0.9, "beta2": 0.999, "eps": 1e-8}\'')
    add("--init", choices=list(INITS), default="ortho",
        help="initial weights: ortho (SB3's, ortho_init=True), default (PyTorch's nn.Linear) or uniform (libpg's)")
    add("--init-scale", type=float, default=None, metavar="S", help="with --init uniform: U(-S, S)")
    add("--obs-scale", type=float, nargs=4, default=None, metavar="S",
        help="fixed factors of the inputs d, e, d_dot, e_dot, e.g. 0.05 0.318 0.333 0.333 (paper: none)")
    # fmt: on
    return _add_run_options(p)


def _add_run_options(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The options of how (not what) the settings run: engine call size, threads, outputs, spec, backend.

    :param p: the parser
    """
    p.add_argument("--chunk", type=int, default=500, help="episodes per kernel call (progress granularity)")
    p.add_argument("--threads", type=int, default=None, help="numba threads (default: all cores)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument(
        "--spec",
        type=Path,
        default=None,
        help="run the cells of this multirun spec (e.g. comparisons/paper.yml) instead of the experiment flags",
    )
    p.add_argument("--jobs", type=int, default=1, help="cells at once (local) / CPUs of a local Ray (ray)")
    p.add_argument("--backend", choices=["local", "ray"], default="local", help="local process pool, or Ray tasks")
    p.add_argument("--ray-address", default=None, help="address of a running Ray cluster (default: a local Ray)")
    return p


def setting_name(alpha: float, beta: float) -> str:
    """File stem of one (alpha, beta) setting."""
    return f"a{alpha:g}_b{beta:g}"


#: The flags of :class:`~sb3_olpomdp.options.OLPOMDPOptions`' fields, for its error messages.
_FLAGS = {
    "learning_rate": "--alpha",
    "beta": "--beta",
    "baseline_rate": "--baseline-rate",
    "step_rule_kwargs": "--step-rule-kwargs",
    "init_scale": "--init-scale",
    "obs_scale": "--obs-scale",
    "net_arch": "--net-arch",
}


def check_arguments(args: argparse.Namespace) -> None:
    """``UsageError`` (one line, exit 2) naming the flag of the first bad argument."""
    if args.runs < 1:
        raise UsageError(f"--runs {args.runs} is not allowed: it must be >= 1")
    check_seed("--seed", args.seed)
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


def options_variant(options: OLPOMDPOptions, actions: str, coefficients: dict | None) -> dict:
    """The variant keys of a setting's ``meta`` (the engine's keys of VARIANT_DEFAULTS): the learning rule's
    options besides alpha, beta and net_arch, with ``step_rule_kwargs`` only the values that differ from the step
    rule's defaults (None if none does), and the env's action set and coefficient overrides."""
    found = {
        key: getattr(options, key)
        for key in ("baseline", "baseline_rate", "trace_reset", "step_rule", "init", "init_scale")
    }
    found["step_rule_kwargs"] = options.changed_rule_kwargs
    found["obs_scale"] = None if options.obs_scale is None else list(options.obs_scale)
    return found | {"actions": actions, "coefficients": coefficients}


def engine_variant(args: argparse.Namespace) -> dict:
    """:func:`options_variant` of the arguments."""
    coefficients = _json_object(args.coefficients, "--coefficients") or None
    return options_variant(options_for(args, args.alpha[0], args.beta[0]), args.actions, coefficients)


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


def setting_meta(args: argparse.Namespace, alpha: float, beta: float) -> dict:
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


def partial_path(out: Path, alpha: float, beta: float, seed: int = 0) -> Path:
    """Checkpoint of a setting still being trained (in its run folder; removed when the setting is saved)."""
    from sb3_olpomdp.harness.run.multirun import PARTIAL_FILE
    from sb3_olpomdp.harness.run.runner import run_dir_for

    return run_dir_for(out / RUNS_DIR, setting_name(alpha, beta), seed) / PARTIAL_FILE


def run_setting(
    args: argparse.Namespace,
    alpha: float,
    beta: float,
    bar=None,  # noqa: ANN001 - a tqdm bar
    checkpoint: Path | None = None,
    checkpoint_seconds: float = 60.0,
    max_chunks: int | None = None,
) -> tuple[np.ndarray, np.ndarray, float] | None:
    """Train ``args.runs`` learners of one setting in-process (the spec's cell, see
    :func:`sb3_olpomdp.harness.run.multirun.run_cell`); return binned returns, weights, seconds (None after
    ``max_chunks`` engine calls, for tests).

    :param args: the parsed arguments
    :param alpha: the setting's step size
    :param beta: its trace discount
    :param bar: a progress bar (``update(episodes)``)
    :param checkpoint: where to checkpoint and resume (a checkpoint of other settings is not resumed)
    :param checkpoint_seconds: at most this often
    :param max_chunks: stop after that many engine calls
    """
    from sb3_olpomdp.harness.run.multirun import run_cell
    from sb3_olpomdp.harness.run.reproduce import reproduce_tasks

    one = argparse.Namespace(**{**vars(args), "alpha": [alpha], "beta": [beta], "spec": None})
    (task,) = reproduce_tasks(one, Path(args.out))
    progress = bar.update if bar is not None else None
    return run_cell(task, checkpoint, checkpoint_seconds, max_chunks, progress)


def reproduce_main(argv: list[str]) -> int:
    """Entry point of ``sb3-olpomdp reproduce`` (see the module docstring): the settings as the cells of a
    spec, run by ``compare``'s runner (:func:`sb3_olpomdp.harness.run.reproduce.run_reproduce`)."""
    from sb3_olpomdp.harness.run.reproduce import run_reproduce

    return run_reproduce(build_parser().parse_args(argv), argv)

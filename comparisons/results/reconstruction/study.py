"""The reconstruction study of issue 11: which unstated detail lets the paper's unmodified OLPOMDP learn URIS?

The algorithm is always Table 1 as printed (no baseline, plain SGD, trace never reset, the 4-3-4 tanh/soft-max
network, beta = 0.999, reward/radius/reset period/sample time as the paper states).  What varies is only what
the text leaves open: the action set, the initial weights, the input scaling, the training protocol behind the
curves, and the model coefficients (Table 2 is lost).

Grid and measures are fixed here, before any result was looked at:

* ``probe``: no learning, 64 initial policies x 100 fixed-protocol episodes, for every coefficient set x
  actions x init x obs_scale: the fraction of episodes / policies that ever reach the target; and per
  coefficient set its physical quantities (top speeds, surge time constant, how far random actions wander).
* ``G1`` (main grid): actions {single, combined} x init {ortho, default, uniform s in {0.5, 1, 2, 4}} x
  obs_scale {none, the variant's [1/20, 1/pi, 1/3, 1/3]} x protocol {fixed, random->fixed} x alpha {1e-6, 1e-5,
  1e-4}; 32 runs x 20,000 episodes per cell, seed 0.
* ``G2`` (coefficients): gamma x {0.5, 2, 4} (thrust gain only: faster *and* quicker) and gamma with the
  damping x {0.5, 2, 4} (the same top speeds, time constants / k) x actions x init {uniform 1, uniform 4} x
  obs_scale none x fixed protocol x alpha {1e-5, 1e-4}; 32 x 20,000.
* ``extend``: every cell of G1/G2 that "moves" (a run's bin reaches -150, or the median final bin >= -450, or
  the mean of the last 1,000 episodes is >= 25 above the first 1,000's) is continued to 100,000 episodes.

Exploratory, chosen after G1 and G2 had been seen (reported as such): ``explore``, G1's near misses (single
actions, uniform 2 and 4, scaled inputs, alpha 1e-6) with gamma x 2 and x 4 on both protocols; ``explore-G1`` and
``explore-explore``, the cells of G1 / ``explore`` with any run improving to -400, continued to 100,000 episodes.

Per run and cell: the 50-episode bins of the training returns; with random->fixed, every 1,000 training
episodes 50 fixed-corner episodes of the current (stochastic) policy, no learning, as one bin; whether the
initial policy reaches the target in its first 50 episodes; and per 1,000 episodes the mean over 256
reference observations of the policy's largest action probability (collapse: >= 0.99).

Usage (resumable: finished cells are skipped, a running cell is checkpointed every chunk)::

    python comparisons/results/reconstruction/study.py run [--phase probe G1 extend-G1 G2 extend-G2]
    python comparisons/results/reconstruction/study.py run --phase explore explore-G1 explore-explore
    python comparisons/results/reconstruction/study.py analyse
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from uris_auv import dynamics
from uris_auv.dynamics import URISCoefficients

from sb3_olpomdp.fused.engine import FusedOLPOMDP, evaluate, init_weights, net_layout
from sb3_olpomdp.harness.run.atomic import write_npz_atomic

HERE = Path(__file__).resolve().parent
CELLS = HERE / "cells"
RUNS, EPISODES, LONG_EPISODES, BIN, CHUNK, EVAL_EPISODES = 32, 20_000, 100_000, 50, 1_000, 50
BETA, NET_ARCH, SEED = 0.999, [3], 0
VARIANT_OBS_SCALE = [1 / 20, 1 / math.pi, 1 / 3, 1 / 3]
INITS = [("ortho", None), ("default", None), ("uniform", 0.5), ("uniform", 1.0), ("uniform", 2.0), ("uniform", 4.0)]
ALPHAS = [1e-6, 1e-5, 1e-4]
COLLAPSE_PROB, IMPROVE_RETURN = 0.99, -400.0


def coefficient_sets() -> dict[str, dict[str, float]]:
    """The coefficient overrides of the study: ``default`` plus gamma x k and (gamma and damping) x k."""
    base = URISCoefficients()
    sets: dict[str, dict[str, float]] = {"default": {}}
    for k in (0.5, 2.0, 4.0):
        sets[f"gamma_x{k:g}"] = {"gamma_x": base.gamma_x * k, "gamma_psi": base.gamma_psi * k}
        damped = ("alpha_x", "beta_x", "gamma_x", "alpha_psi", "beta_psi", "gamma_psi")
        sets[f"all_x{k:g}"] = {name: getattr(base, name) * k for name in damped}
    return sets


def cell_name(c: dict) -> str:
    init = c["init"] if c["init_scale"] is None else f"uniform{c['init_scale']:g}"
    return (
        f"{c['coefs']}__{c['actions']}__{init}__{'scaled' if c['obs_scale'] else 'raw'}"
        f"__{c['protocol'].replace('->', '-to-')}"
        f"__a{c['alpha']:g}"
    )


def _cell(coefs, actions, init, obs_scale, protocol, alpha):
    return dict(
        coefs=coefs,
        actions=actions,
        init=init[0],
        init_scale=init[1],
        obs_scale=obs_scale,
        protocol=protocol,
        alpha=alpha,
    )


def grid_g1() -> list[dict]:
    axes = (["single", "combined"], INITS, [False, True], ["fixed", "random->fixed"], ALPHAS)
    return [_cell("default", *combo) for combo in itertools.product(*axes)]


def grid_g2() -> list[dict]:
    coefs = [k for k in coefficient_sets() if k != "default"]
    axes = (coefs, ["single", "combined"], [("uniform", 1.0), ("uniform", 4.0)], [False], ["fixed"], [1e-5, 1e-4])
    return [_cell(*combo) for combo in itertools.product(*axes)]


def grid_explore() -> list[dict]:
    """Exploratory (chosen after G1 and G2 were seen): G1's near misses (single actions, uniform 2 and 4, scaled
    inputs, alpha 1e-6) with faster dynamics, gamma x 2 and x 4, on both protocols."""
    coefs, inits, protocols = ["gamma_x2", "gamma_x4"], [("uniform", 2.0), ("uniform", 4.0)], ["fixed", "random->fixed"]
    axes = (coefs, ["single"], inits, [True], protocols, [1e-6])
    return [_cell(*combo) for combo in itertools.product(*axes)]


def improves(path: Path) -> bool:
    """Exploratory extension rule (chosen after G1 was seen): at least one run's curve reaches -400."""
    with np.load(path) as d:
        return bool((curve_of(json.loads(str(d["meta"])), d) >= IMPROVE_RETURN).any())


def reproduce_command(c: dict, episodes: int) -> str:
    """The ``sb3-olpomdp reproduce`` command that runs the cell (its curves; this script adds the diagnostics)."""
    train, _, evaluated = c["protocol"].partition("->")
    parts = ["sb3-olpomdp reproduce", f"--alpha {c['alpha']:g} --beta {BETA:g} --runs {RUNS} --episodes {episodes}"]
    parts.append(f"--protocol {train}" + (f" --eval-protocol {evaluated}" if evaluated else ""))
    parts.append(f"--actions {c['actions']} --init {c['init']}")
    if c["init_scale"] is not None:
        parts.append(f"--init-scale {c['init_scale']:g}")
    if c["obs_scale"]:
        parts.append("--obs-scale " + " ".join(repr(s) for s in VARIANT_OBS_SCALE))  # exact: the same float32
    overrides = coefficient_sets()[c["coefs"]]
    if overrides:
        parts.append(f"--coefficients '{json.dumps(overrides)}'")
    return " ".join(parts) + f" --out runs/reconstruction/{cell_name(c)}"


# ----------------------------------------------------------------------------------------------- diagnostics
def reference_observations(n: int = 256, seed: int = 12345) -> np.ndarray:
    """(n, 4) observations of states spread over the task: positions and targets in the arena, any heading,
    surge speeds within +-3, yaw rates within +-1.5 (the collapse measure's inputs)."""
    rng = np.random.default_rng(seed)
    x, y, tx, ty = (rng.uniform(-20, 20, n) for _ in range(4))
    psi, vx, vpsi = rng.uniform(-np.pi, np.pi, n), rng.uniform(-3, 3, n), rng.uniform(-1.5, 1.5, n)
    return np.stack(dynamics.observe_array(x, y, psi, vx, vpsi, tx, ty), axis=1).astype(np.float32)


def max_action_probability(theta: np.ndarray, obs: np.ndarray, obs_scale) -> np.ndarray:
    """(R,) mean over ``obs`` of each run's largest soft-max probability (eq. 3) under weights ``theta`` (R, K)."""
    net = net_layout(NET_ARCH)
    h = np.broadcast_to(obs * np.asarray(obs_scale or [1.0] * 4, dtype=np.float32), (theta.shape[0], *obs.shape))
    last = len(net.layout) - 1
    for k, (w_off, b_off, n_in, n_out) in enumerate(net.layout):
        w = theta[:, w_off:b_off].reshape(-1, n_out, n_in)
        o = np.einsum("roi,rni->rno", w, h) + theta[:, None, b_off : b_off + n_out]
        h = np.tanh(o) if k < last else o
    p = np.exp(h - h.max(axis=2, keepdims=True))
    p /= p.sum(axis=2, keepdims=True)
    return p.max(axis=2).mean(axis=1)


def wander(coefs: URISCoefficients, actions: str, n: int = 256, seed: int = 7) -> dict[str, float]:
    """Physical quantities of a coefficient set: top speeds, the surge time constant (63% of top speed from rest
    under unit thrust), and the RMS displacement after 50 s of uniformly random actions."""
    rng = np.random.default_rng(seed)
    tau = np.array(dynamics.action_thrusts(actions))
    state = [np.zeros(n) for _ in range(5)]
    dt = np.full(n, dynamics.SAMPLE_TIME)
    c = tuple(np.full(n, v) for v in coefs.as_tuple())
    for _ in range(dynamics.EPISODE_STEPS):
        a = rng.integers(0, len(tau), n)
        state = dynamics.rk4_step_array(*state, tau[a, 0], tau[a, 1], dt, *c)
    v_top, w_top = coefs.top_speeds()
    s = (0.0, 0.0, 0.0, 0.0, 0.0)
    t63 = float("nan")
    for i in range(2000):
        s = dynamics.rk4_step(*s, 1.0, 0.0, dynamics.SAMPLE_TIME, *coefs.as_tuple())
        if s[3] >= 0.632 * v_top:
            t63 = (i + 1) * dynamics.SAMPLE_TIME
            break
    return {
        "top_speed": v_top,
        "top_yaw_rate": w_top,
        "surge_time_constant_s": t63,
        "random_wander_rms": float(np.sqrt(np.mean(state[0] ** 2 + state[1] ** 2))),
    }


# ----------------------------------------------------------------------------------------------- running
def _engine(c: dict) -> FusedOLPOMDP:
    return FusedOLPOMDP(
        n_runs=RUNS,
        learning_rate=c["alpha"],
        beta=BETA,
        net_arch=NET_ARCH,
        protocol=c["protocol"].split("->")[0],
        seed=SEED,
        coefficients=URISCoefficients(**coefficient_sets()[c["coefs"]]),
        actions=c["actions"],
        init=c["init"],
        init_scale=c["init_scale"],
        obs_scale=VARIANT_OBS_SCALE if c["obs_scale"] else None,
    )


def run_cell(c: dict, episodes: int, start_from: Path | None = None) -> Path:
    """Train one cell to ``episodes`` (continuing ``start_from``, a shorter finished cell, if given)."""
    suffix = "" if episodes == EPISODES else f".e{episodes // 1000}k"
    path = CELLS / f"{cell_name(c)}{suffix}.npz"
    if path.exists():
        return path
    partial = path.with_name(path.name.replace(".npz", ".partial.npz"))
    engine, ref = _engine(c), reference_observations()
    obs_scale = VARIANT_OBS_SCALE if c["obs_scale"] else None
    evaluated = "->" in c["protocol"]
    coefs = URISCoefficients(**coefficient_sets()[c["coefs"]])
    train = np.zeros((RUNS, episodes // BIN), np.float32)
    evals = np.zeros((RUNS, episodes // CHUNK), np.float32)
    maxprob = np.zeros((RUNS, episodes // CHUNK + 1), np.float32)
    maxprob[:, 0] = max_action_probability(engine.theta, ref, obs_scale)
    first_hit, done, seconds = np.zeros(RUNS, bool), 0, 0.0
    source = partial if partial.exists() else start_from
    if source is not None:
        with np.load(source) as d:
            engine.load_state_dict({k[6:]: d[k] for k in d.files if k.startswith("state_")})
            done = int(d["done"])
            train[:, : done // BIN], evals[:, : done // CHUNK] = (
                d["train"][:, : done // BIN],
                d["evals"][:, : done // CHUNK],
            )
            maxprob[:, : done // CHUNK + 1] = d["maxprob"][:, : done // CHUNK + 1]
            first_hit, seconds = d["first_hit"], float(d["seconds"])
    while done < episodes:
        t0 = time.perf_counter()
        returns = engine.learn_episodes(CHUNK, chunk_episodes=CHUNK)
        k = done // CHUNK
        if done == 0:
            first_hit = (returns[:, :BIN] > -500).any(axis=1)
        train[:, done // BIN : (done + CHUNK) // BIN] = returns.reshape(RUNS, -1, BIN).mean(axis=2)
        if evaluated:
            ev = evaluate(
                engine.theta,
                EVAL_EPISODES,
                NET_ARCH,
                "fixed",
                seed=1_000 + k,
                coefficients=coefs,
                obs_scale=obs_scale,
                actions=c["actions"],
            )
            evals[:, k] = ev.mean(axis=1)
        maxprob[:, k + 1] = max_action_probability(engine.theta, ref, obs_scale)
        done += CHUNK
        seconds += time.perf_counter() - t0
        state = {f"state_{n}": v for n, v in engine.state_dict().items()}
        arrays = dict(train=train, evals=evals, maxprob=maxprob, first_hit=first_hit, done=done, seconds=seconds)
        meta = json.dumps(c | {"episodes": episodes})
        write_npz_atomic(
            partial if done < episodes else path, done >= episodes, meta=meta, theta=engine.theta, **arrays, **state
        )
    partial.unlink(missing_ok=True)
    return path


def moves(path: Path) -> bool:
    """The extension rule (fixed before the results): a run's bin reaches -150, the median final bin is >= -450,
    or the mean of the last 1,000 episodes is >= 25 above that of the first 1,000."""
    with np.load(path) as d:
        curve = curve_of(json.loads(str(d["meta"])), d)
    n = max(1, CHUNK // BIN) if curve.shape[1] > 100 else 1
    return bool(
        (curve >= -150).any() or np.median(curve[:, -1]) >= -450 or curve[:, -n:].mean() >= curve[:, :n].mean() + 25
    )


def curve_of(meta: dict, d) -> np.ndarray:
    """The plotted curve of a cell, (R, points): training bins (fixed) or the fixed-corner evaluations."""
    return d["evals"] if "->" in meta["protocol"] else d["train"]


def run_probe() -> Path:
    path = CELLS.parent / "probe.csv"
    if path.exists():
        return path
    import pandas as pd

    rows, net = [], net_layout(NET_ARCH)
    for (name, over), actions, init, scaled in itertools.product(
        coefficient_sets().items(), ["single", "combined"], INITS, [False, True]
    ):
        seqs = np.random.SeedSequence(SEED).spawn(64)
        theta = np.stack([init_weights(net, np.random.default_rng(s), *init) for s in seqs])
        coefs = URISCoefficients(**over)
        ret = evaluate(
            theta,
            100,
            NET_ARCH,
            "fixed",
            seed=SEED,
            coefficients=coefs,
            actions=actions,
            obs_scale=VARIANT_OBS_SCALE if scaled else None,
        )
        init_name = init[0] if init[1] is None else f"uniform{init[1]:g}"
        rows.append(
            dict(
                coefs=name,
                actions=actions,
                init=init_name,
                obs_scale="scaled" if scaled else "raw",
                frac_episodes_hit=float((ret > -500).mean()),
                frac_policies_hit=float((ret > -500).any(1).mean()),
                mean_return=float(ret.mean()),
                **wander(coefs, actions),
            )
        )
        print(f"[probe] {rows[-1]}", flush=True)
    pd.DataFrame(rows).to_csv(path, index=False, float_format="%.4g")
    return path


def run_phase(phase: str) -> None:
    """``G1``, ``G2``, ``explore``: train the grid's cells; ``extend-G1`` / ``extend-G2``: continue the cells that
    move (:func:`moves`) to 100,000 episodes; ``explore-G1``: the G1 cells with an improving run (:func:`improves`)."""
    grid = phase.removeprefix("extend-").removeprefix("explore-")
    cells = {"G1": grid_g1, "G2": grid_g2, "explore": grid_explore}[grid]()
    rule = improves if phase.startswith("explore-") else moves
    for i, c in enumerate(cells):
        base = CELLS / f"{cell_name(c)}.npz"
        if phase != grid:
            if not base.exists() or not rule(base):
                continue
            path = run_cell(c, LONG_EPISODES, start_from=base)
        else:
            path = run_cell(c, EPISODES)
        with np.load(path) as d:
            curve = curve_of(c, d)
            print(
                f"[{phase} {i + 1}/{len(cells)}] {path.name}: {float(d['seconds']):.0f} s, first-hit "
                f"{d['first_hit'].mean():.2f}, final median {np.median(curve[:, -1]):.1f}, "
                f"best bin {curve.max():.1f}",
                flush=True,
            )


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("command", choices=["run", "analyse"])
    p.add_argument(
        "--phase",
        nargs="+",
        default=["probe", "G1", "extend-G1", "G2", "extend-G2"],
        help="phases in order; the exploratory ones (chosen after G1/G2 were seen): explore, explore-G1",
    )
    args = p.parse_args(argv)
    CELLS.mkdir(parents=True, exist_ok=True)
    if args.command == "analyse":
        from analyse import analyse  # noqa: PLC0415 (beside this file)

        analyse()
        return 0
    for phase in args.phase:
        run_probe() if phase == "probe" else run_phase(phase)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

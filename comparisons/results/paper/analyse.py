"""Diagnose the final policies of the reproduction: how deterministic are they, and where do they drive?

    python comparisons/results/paper/analyse.py [comparisons/results/paper]

For every setting in ``settings/``: the mean over runs of the largest action probability of the final
policy along its own rollouts (1.0 = a deterministic policy), the fraction of runs whose policy picks
one single action in more than 99% of the steps, and the final weights' return on 20 fresh fixed
episodes (stochastic policy, no learning) -- written to ``diagnosis.md``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
from uris_auv.target_following import URISTargetFollowingEnv

from sb3_olpomdp.fused.engine import action_probabilities, evaluate


def diagnose(theta: np.ndarray, net_arch: list[int], seed: int = 0) -> tuple[float, float]:
    """(mean max-probability along a 500-step fixed rollout, share of the most frequent action)."""
    env = URISTargetFollowingEnv(protocol="fixed")
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    pmax, counts = [], np.zeros(4)
    for _ in range(500):
        p = action_probabilities(theta, net_arch, obs)
        a = int(min((np.cumsum(p) <= rng.random()).sum(), 3))
        pmax.append(p.max())
        counts[a] += 1
        obs, *_ = env.step(a)
    return float(np.mean(pmax)), float(counts.max() / counts.sum())


def main(out: Path) -> None:
    lines = [
        (
            "| alpha | beta | runs | mean max action prob. | runs with one action > 99% of steps "
            "| final weights, 20 fresh episodes: mean return |"
        ),
        "|---|---|---|---|---|---|",
    ]
    for path in sorted((out / "settings").glob("*.npz")):
        with np.load(path) as data:
            meta, theta = json.loads(str(data["meta"])), data["theta"]
        stats = np.array([diagnose(th, meta["net_arch"], seed=k) for k, th in enumerate(theta)])
        ev = evaluate(theta, 20, meta["net_arch"], "fixed", seed=123).mean()
        lines.append(
            f"| {meta['alpha']:g} | {meta['beta']:g} | {len(theta)} | {stats[:, 0].mean():.3f} "
            f"| {(stats[:, 1] > 0.99).mean():.0%} | {ev:.1f} |"
        )
    (out / "diagnosis.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent)

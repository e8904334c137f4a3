"""Tests of the aliased-state tasks (``aliased_tasks``): their exact optima, the envs against them, the API.

The optima are checked three ways: the closed forms of ``aliased_tasks.optimum`` against a symbolic solve
(sympy) of the Markov chain written here from the envs' documented rules, against a float linear solve and
a finite-horizon DP of that chain (which respects the time limit), and the envs themselves against those
values by Monte Carlo, with a tolerance of 5 exact standard errors.
"""

from __future__ import annotations

import itertools
import math
import re
import warnings

import aliased_tasks
import gymnasium as gym
import numpy as np
import pytest
import sympy as sp
from aliased_tasks import AliasedGridworldEnv, ShortCorridorEnv, memoryless_return
from aliased_tasks.optimum import (
    gridworld_optimum,
    gridworld_return,
    short_corridor_optimum,
    short_corridor_return,
)

SQRT2 = math.sqrt(2.0)
N, E, S, W = range(4)


# --------------------------------------------------------------------- the chains, written from the docstrings
#: A chain: for each non-terminal state, its outcomes (probability, next state or None if terminal, reward).
Chain = list[list[tuple[float, int | None, float]]]


def corridor_chain(p: float) -> Chain:
    """The corridor under P(right) = p, over states 0, 1, 2 (Example 13.1)."""
    return [
        [(1 - p, 0, -1.0), (p, 1, -1.0)],  # state 0: left bumps (stays), right -> 1
        [(p, 0, -1.0), (1 - p, 2, -1.0)],  # state 1 (switched): right -> 0, left -> 2
        [(1 - p, 1, -1.0), (p, None, -1.0)],  # state 2: left -> 1, right -> goal
    ]


def grid_move(cell: int, action: int) -> tuple[int | None, float]:
    """The gridworld's rule: the next top-row cell (None for the gold or a skull) and the reward of the step."""
    if action == S and cell in (0, 4):
        return None, -10.0  # a skull
    if action == S and cell == 2:
        return None, -1.0  # the gold
    if action == E:
        return min(cell + 1, 4), -1.0
    if action == W:
        return max(cell - 1, 0), -1.0
    return cell, -1.0  # north, or south in a grey cell: a wall


def grid_chain(table) -> Chain:
    """The gridworld under a policy table (rows: cell 0, the grey cells, cell 2, cell 4; a column per action)."""
    row_of_cell = (0, 1, 2, 1, 3)
    return [[(table[row_of_cell[c]][a], *grid_move(c, a)) for a in range(4)] for c in range(5)]


def matrices(chain: Chain) -> tuple[np.ndarray, np.ndarray]:
    """``(Q, r)``: the transient-to-transient transition matrix and the expected reward of a step."""
    Q, r = np.zeros((len(chain), len(chain))), np.zeros(len(chain))
    for s, outcomes in enumerate(chain):
        for prob, nxt, reward in outcomes:
            if nxt is not None:
                Q[s, nxt] += prob
            r[s] += prob * reward
    return Q, r


def finite_horizon(chain: Chain, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """First and second moments of the return from each state, episodes cut after ``horizon`` steps (a DP:
    G = R + G', so E[G] = E[R + E G'] and E[G^2] = E[R^2 + 2 R E G' + E G'^2])."""
    m1, m2 = np.zeros(len(chain)), np.zeros(len(chain))
    for _ in range(horizon):
        new1, new2 = np.zeros(len(chain)), np.zeros(len(chain))
        for s, outcomes in enumerate(chain):
            for prob, nxt, reward in outcomes:
                g1, g2 = (0.0, 0.0) if nxt is None else (m1[nxt], m2[nxt])
                new1[s] += prob * (reward + g1)
                new2[s] += prob * (reward**2 + 2 * reward * g1 + g2)
        m1, m2 = new1, new2
    return m1, m2


CORRIDOR_START = np.array([1.0, 0.0, 0.0])
GRID_START = np.full(5, 0.2)


# ------------------------------------------------------------------------------------- the short corridor
def test_corridor_closed_form_is_the_chain_solved_symbolically() -> None:
    p = sp.symbols("p", positive=True)
    v0, v1, v2 = sp.symbols("v0 v1 v2")
    solution = sp.solve(
        [
            sp.Eq(v0, -1 + p * v1 + (1 - p) * v0),
            sp.Eq(v1, -1 + p * v0 + (1 - p) * v2),
            sp.Eq(v2, -1 + (1 - p) * v1),
        ],
        [v0, v1, v2],
    )
    J = sp.simplify(solution[v0])
    assert sp.simplify(J - (2 * p - 4) / (p * (1 - p))) == 0
    critical = [c for c in sp.solve(sp.diff(J, p), p) if c.is_real and 0 < c < 1]
    assert critical == [2 - sp.sqrt(2)]
    assert sp.simplify(J.subs(p, critical[0]) + 6 + 4 * sp.sqrt(2)) == 0
    assert sp.diff(J, p, 2).subs(p, critical[0]).evalf() < 0
    # J -> -inf at both ends of (0, 1), so the only critical point is the maximum over all p
    assert sp.limit(J, p, 0, "+") == -sp.oo and sp.limit(J, p, 1, "-") == -sp.oo


def test_corridor_optimum_and_closed_form_against_linear_solves() -> None:
    p_star, j_star = short_corridor_optimum()
    assert p_star == pytest.approx(2 - SQRT2, abs=1e-15)
    assert j_star == pytest.approx(-(6 + 4 * SQRT2), abs=1e-14)
    assert short_corridor_return(p_star) == pytest.approx(j_star, abs=1e-12)
    for p in np.linspace(0.01, 0.99, 99):
        Q, r = matrices(corridor_chain(p))
        exact = CORRIDOR_START @ np.linalg.solve(np.eye(3) - Q, r)
        assert short_corridor_return(p) == pytest.approx(exact, rel=1e-12)
        assert memoryless_return("short_corridor", [1 - p, p]) == pytest.approx(exact, rel=1e-12)
        assert exact <= j_star + 1e-12  # no p beats p*
    # p* is where the closed form's derivative vanishes: a central difference changes sign across it
    h = 1e-6
    slope = [
        (short_corridor_return(q + h) - short_corridor_return(q - h)) / (2 * h) for q in (p_star - 1e-4, p_star + 1e-4)
    ]
    assert slope[0] > 0 > slope[1]
    assert short_corridor_return(0.0) == short_corridor_return(1.0) == -math.inf


def test_corridor_time_limit_changes_the_optimum_by_less_than_a_bound() -> None:
    p_star, j_star = short_corridor_optimum()
    Q, _ = matrices(corridor_chain(p_star))
    start = CORRIDOR_START
    steps = np.linalg.solve(np.eye(3) - Q, np.ones(3))  # expected steps to the goal from each state
    # The DP respects the limit: the truncated return exceeds the infinite-horizon one by exactly
    # E[(tau - T)^+] = start Q^T steps.
    for horizon in (0, 1, 2, 3, 10, 30):
        m1, _ = finite_horizon(corridor_chain(p_star), horizon)
        tail = start @ np.linalg.matrix_power(Q, horizon) @ steps
        assert start @ m1 == pytest.approx(j_star + tail, abs=1e-12)
        package = memoryless_return("short_corridor", [1 - p_star, p_star], horizon)
        assert package == pytest.approx(start @ m1, abs=1e-12)
    limit = gym.spec("Aliased/ShortCorridor-v0").max_episode_steps
    assert limit == 500
    bound = np.abs(np.linalg.matrix_power(Q, limit)).sum(axis=1).max() * steps.max()  # ||Q^T||_inf ||steps||_inf
    assert bound < 1e-20
    finite = memoryless_return("short_corridor", [1 - p_star, p_star], limit)
    assert abs(finite - j_star) <= bound + 500 * 12 * np.finfo(float).eps  # + the rounding of 500 DP steps


@pytest.mark.parametrize("action", [0, 1])
def test_corridor_deterministic_policies_are_truncated(action: int) -> None:
    env = gym.make("Aliased/ShortCorridor-v0")
    env.reset(seed=0)
    total, steps, terminated, truncated = 0.0, 0, False, False
    while not (terminated or truncated):
        _, reward, terminated, truncated, info = env.step(action)
        total, steps = total + reward, steps + 1
        assert info["state"] in ((0,) if action == 0 else (0, 1))
    assert (steps, total, terminated, truncated) == (500, -500.0, False, True)
    policy = np.eye(2)[action]
    assert memoryless_return("short_corridor", policy, 500) == -500.0
    assert memoryless_return("short_corridor", policy) == -math.inf


def test_corridor_dynamics() -> None:
    env = ShortCorridorEnv()
    obs, info = env.reset()
    assert info["state"] == 0 and obs.tolist() == [1.0]
    path = [(0, 0), (1, 1), (1, 0), (1, 1), (0, 2), (0, 1), (0, 2), (1, 3)]  # (action, state after)
    for i, (action, state) in enumerate(path):
        obs, reward, terminated, truncated, info = env.step(action)
        assert (info["state"], reward, terminated, truncated) == (state, -1.0, i == len(path) - 1, False)
        assert obs.dtype == np.float32 and obs.tolist() == [1.0]
    with pytest.raises(gym.error.ResetNeeded):
        env.step(0)


# ---------------------------------------------------------------------------------------- the gridworld
def optimum_table(p: float) -> np.ndarray:
    """East in cell 0, east with probability p (else west) in the grey cells, south in cell 2, west in cell 4."""
    return np.array([np.eye(4)[E], [0, p, 0, 1 - p], np.eye(4)[S], np.eye(4)[W]])


def test_gridworld_dynamics_and_observations() -> None:
    env = AliasedGridworldEnv()
    env.reset(seed=0)
    walls = {0: (1, 0, 0, 1), 1: (1, 0, 1, 0), 2: (1, 0, 0, 0), 3: (1, 0, 1, 0), 4: (1, 1, 0, 0)}
    ends = {(0, S): (5, -10.0), (2, S): (6, -1.0), (4, S): (7, -10.0)}
    for cell, action in itertools.product(range(5), range(4)):
        env.unwrapped.state = cell
        obs, reward, terminated, truncated, info = env.step(action)
        nxt, expected_reward = grid_move(cell, action)
        if isinstance(nxt, int):
            assert (info["state"], reward, terminated) == (nxt, expected_reward, False)
            assert obs.tolist() == list(walls[nxt])
        else:
            assert (info["state"], reward, terminated) == (*ends[(cell, action)], True)
            assert obs.tolist() == [0.0, 1.0, 1.0, 1.0]
        assert not truncated
    starts = [AliasedGridworldEnv().reset(seed=seed)[1]["state"] for seed in range(200)]
    assert set(starts) == set(range(5))


def test_gridworld_closed_form_is_the_chain_solved_symbolically() -> None:
    p = sp.symbols("p", positive=True)
    v = sp.symbols("v0:5")
    eqs = [
        sp.Eq(v[0], -1 + v[1]),  # east
        sp.Eq(v[1], -1 + p * v[2] + (1 - p) * v[0]),
        sp.Eq(v[2], -1),  # south: gold
        sp.Eq(v[3], -1 + p * v[4] + (1 - p) * v[2]),
        sp.Eq(v[4], -1 + v[3]),  # west
    ]
    solution = sp.solve(eqs, v)
    J = sp.simplify(sum(solution[x] for x in v) / 5)
    assert sp.simplify(J - (-(3 + 4 / (p * (1 - p))) / 5)) == 0
    critical = [c for c in sp.solve(sp.diff(J, p), p) if 0 < c < 1]
    assert critical == [sp.Rational(1, 2)] and J.subs(p, critical[0]) == sp.Rational(-19, 5)
    assert gridworld_optimum() == (0.5, -3.8)
    for q in np.linspace(0.01, 0.99, 99):
        Q, r = matrices(grid_chain(optimum_table(q)))
        exact = GRID_START @ np.linalg.solve(np.eye(5) - Q, r)
        assert gridworld_return(q) == pytest.approx(exact, rel=1e-12)
        assert memoryless_return("gridworld", optimum_table(q)) == pytest.approx(exact, rel=1e-12)
    assert gridworld_return(0.0) == gridworld_return(1.0) == -math.inf


def test_gridworld_every_deterministic_policy_does_strictly_worse() -> None:
    limit = gym.spec("Aliased/Gridworld-v0").max_episode_steps
    values = {}
    for actions in itertools.product(range(4), repeat=4):  # one action per distinct observation: 4^4 policies
        values[actions] = GRID_START @ finite_horizon(grid_chain(np.eye(4)[list(actions)]), limit)[0]
        package = memoryless_return("gridworld", np.eye(4)[list(actions)], limit)
        assert package == pytest.approx(values[actions], abs=1e-9)
    best = max(values.values())
    assert best == pytest.approx(-27 / 5, abs=1e-12) and best < gridworld_optimum()[1] - 1.5
    assert {a for a, value in values.items() if value > best - 1e-9} == {(E, E, S, S), (S, W, S, W)}


def test_gridworld_no_memoryless_policy_beats_the_optimum() -> None:
    """The three steps of the docstring's proof, each checked."""
    p_star, j_star = gridworld_optimum()
    # 1. Moves into a wall: renormalising them away never loses (strictly gains, every cell being a start).
    rng = np.random.default_rng(0)
    bumps = [[N, W], [N, S], [N], [N, E]]  # per observation row: cell 0, grey, cell 2, cell 4
    for _ in range(200):
        table = rng.dirichlet(np.ones(4), size=4)
        clean = table.copy()
        for row, walls in enumerate(bumps):
            clean[row, walls] = 0.0
        clean /= clean.sum(axis=1, keepdims=True)
        assert memoryless_return("gridworld", table) < memoryless_return("gridworld", clean)
    # 2 and 3. Without bumps, with grey (p, 1 - p) and a deterministic choice in cells 0, 2 and 4 (an MDP
    # given the grey policy): the supremum over p of every such choice, solved exactly.
    p = sp.symbols("p", positive=True)
    supremum = {}
    for a0, a2, a4 in itertools.product((E, S), (E, S, W), (W, S)):

        def table(q, a0=a0, a2=a2, a4=a4):
            return [
                [int(a == a0) for a in range(4)],
                [0, q, 0, 1 - q],
                [int(a == a2) for a in range(4)],
                [int(a == a4) for a in range(4)],
            ]

        if memoryless_return("gridworld", np.array(table(0.5), dtype=float)) == -math.inf:
            supremum[a0, a2, a4] = -sp.oo  # some start never ends (cell 2 not going south)
            continue
        v = sp.symbols("v0:5")
        eqs = [
            sp.Eq(
                v[c],
                sum(prob * (sp.Rational(reward) + (0 if nxt is None else v[nxt])) for prob, nxt, reward in outcomes),
            )
            for c, outcomes in enumerate(grid_chain(table(p)))
        ]
        J = sp.simplify(sum(sp.solve(eqs, v)[x] for x in v) / 5)
        candidates = [sp.limit(J, p, 0, "+"), sp.limit(J, p, 1, "-")]
        candidates += [J.subs(p, c) for c in sp.solve(sp.diff(J, p), p) if c.is_real and 0 < c < 1]
        supremum[a0, a2, a4] = max(candidates, key=float)
    assert supremum[E, S, W] == sp.Rational(-19, 5)
    assert supremum[E, S, S] == supremum[S, S, W] == sp.Rational(-26, 5)
    assert supremum[S, S, S] == sp.Rational(-34, 5)
    assert all(value < sp.Rational(-19, 5) for key, value in supremum.items() if key != (E, S, W))
    # And a falsification in the full 12-dimensional space: random and nearby policies all score below J*.
    best = optimum_table(p_star)
    for scale in (1e-3, 1e-1, 1.0):
        for _ in range(200):
            table = np.abs(best + scale * rng.standard_normal(best.shape))
            table /= table.sum(axis=1, keepdims=True)
            assert memoryless_return("gridworld", table) < j_star
    assert memoryless_return("gridworld", best) == pytest.approx(j_star, abs=1e-14)


def test_gridworld_time_limit_changes_the_optimum_by_less_than_a_bound() -> None:
    p_star, j_star = gridworld_optimum()
    limit = gym.spec("Aliased/Gridworld-v0").max_episode_steps
    assert limit == 100
    Q, _ = matrices(grid_chain(optimum_table(p_star)))
    steps = np.linalg.solve(np.eye(5) - Q, np.ones(5))
    bound = np.abs(np.linalg.matrix_power(Q, limit)).sum(axis=1).max() * steps.max()
    assert bound < 1e-14
    finite = memoryless_return("gridworld", optimum_table(p_star), limit)
    assert abs(finite - j_star) <= bound + 100 * 5 * np.finfo(float).eps


# ------------------------------------------------------------------------------------------- Monte Carlo
def run_episodes(env_id: str, table: np.ndarray, episodes: int, seed: int) -> np.ndarray:
    """Returns of ``episodes`` episodes of a memoryless policy (a row of action probabilities per observation)."""
    env = gym.make(env_id)
    rng = np.random.default_rng(seed)
    # the policy row of each observation: the corridor's only one; the gridworld's cell 0, grey, cell 2, cell 4
    rows = {(1.0,): 0, (1, 0, 0, 1): 0, (1, 0, 1, 0): 1, (1, 0, 0, 0): 2, (1, 1, 0, 0): 3}
    cumulative = np.cumsum(table, axis=1)
    returns = np.zeros(episodes)
    for i in range(episodes):
        obs, _ = env.reset(seed=seed if i == 0 else None)
        done = False
        while not done:
            action = int(np.searchsorted(cumulative[rows[tuple(obs.tolist())]], rng.random(), side="right"))
            obs, reward, terminated, truncated, _ = env.step(min(action, table.shape[1] - 1))
            returns[i] += reward
            done = terminated or truncated
    env.close()
    return returns


@pytest.mark.parametrize("p", [0.3, 2 - SQRT2, 0.8])
def test_corridor_env_matches_the_expected_return(p: float) -> None:
    m1, m2 = (CORRIDOR_START @ m for m in finite_horizon(corridor_chain(p), 500))
    assert m1 == pytest.approx(short_corridor_return(p), abs=1e-9)
    episodes = 2000
    returns = run_episodes("Aliased/ShortCorridor-v0", np.array([[1 - p, p]]), episodes, seed=1)
    assert abs(returns.mean() - m1) < 5 * math.sqrt((m2 - m1**2) / episodes)


@pytest.mark.parametrize("table", ["optimum", "p=0.3", "uniform"])
def test_gridworld_env_matches_the_expected_return(table: str) -> None:
    policy = {"optimum": optimum_table(0.5), "p=0.3": optimum_table(0.3), "uniform": np.full((4, 4), 0.25)}[table]
    mean, second = (GRID_START @ m for m in finite_horizon(grid_chain(policy), 100))
    assert mean == pytest.approx(memoryless_return("gridworld", policy, 100), abs=1e-9)
    episodes = 3000
    returns = run_episodes("Aliased/Gridworld-v0", policy, episodes, seed=2)
    assert abs(returns.mean() - mean) < 5 * math.sqrt((second - mean**2) / episodes)


# ------------------------------------------------------------------------------------------------- API
@pytest.mark.parametrize("env_id", aliased_tasks.ENV_IDS)
def test_gymnasium_and_sb3_env_checkers(env_id: str) -> None:
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id)
        check_env(env.unwrapped)
        sb3_check_env(env.unwrapped, warn=True)
    env.close()


def test_registered_ids() -> None:
    assert aliased_tasks.ENV_IDS == ("Aliased/ShortCorridor-v0", "Aliased/Gridworld-v0")
    assert isinstance(gym.make("Aliased/ShortCorridor-v0").unwrapped, ShortCorridorEnv)
    assert isinstance(gym.make("Aliased/Gridworld-v0").unwrapped, AliasedGridworldEnv)
    assert gym.make("Aliased/Gridworld-v0", max_episode_steps=7).spec.max_episode_steps == 7


@pytest.mark.parametrize("env_id", aliased_tasks.ENV_IDS)
def test_same_seed_same_episode(env_id: str) -> None:
    def rollout(seed: int) -> list:
        env = gym.make(env_id)
        env.action_space.seed(seed)
        out = [env.reset(seed=seed)[1]["state"]]
        for _ in range(300):
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            out.append((info["state"], reward))
            if terminated or truncated:
                out.append(env.reset()[1]["state"])
        return out

    assert rollout(3) == rollout(3)
    assert rollout(3) != rollout(4)


@pytest.mark.parametrize("env_id", aliased_tasks.ENV_IDS)
def test_ansi_render_and_bad_arguments(env_id: str) -> None:
    env = gym.make(env_id, render_mode="ansi")
    env.reset(seed=0)
    assert "A" in env.render()
    with warnings.catch_warnings(), pytest.raises(ValueError, match="render_mode 'human'.*'ansi'"):
        warnings.simplefilter("ignore")  # gymnasium's own warning of an unknown render mode comes first
        gym.make(env_id, render_mode="human")
    for bad in (int(env.action_space.n), -1, 0.5, [0, 1]):
        with pytest.raises(ValueError, match=f"action must be .*got {re.escape(repr(bad))}"):
            env.unwrapped.step(bad)
    env.unwrapped.step(np.int64(0))
    env.unwrapped.step(np.array(0))
    with pytest.raises(gym.error.ResetNeeded):
        env.unwrapped.__class__().step(0)


def test_memoryless_return_refuses_bad_policies() -> None:
    with pytest.raises(ValueError, match="Unknown task 'maze'"):
        memoryless_return("maze", [0.5, 0.5])
    with pytest.raises(ValueError, match="summing to 1"):
        memoryless_return("short_corridor", [0.5, 0.6])
    with pytest.raises(ValueError, match="4 row"):
        memoryless_return("gridworld", np.full((3, 4), 0.25))
    with pytest.raises(ValueError, match="horizon"):
        memoryless_return("gridworld", np.full((4, 4), 0.25), horizon=-1)


@pytest.mark.parametrize("env_id", aliased_tasks.ENV_IDS)
def test_sb3_algorithms_take_the_spaces(env_id: str) -> None:
    """PPO, DQN and OLPOMDP's MlpPolicy run on the envs as they are (no wrapper, no warning)."""
    from stable_baselines3 import DQN, PPO

    from sb3_olpomdp import OLPOMDP

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for cls, kwargs in ((PPO, {"n_steps": 64, "batch_size": 32}), (DQN, {}), (OLPOMDP, {})):
            cls("MlpPolicy", gym.make(env_id), seed=0, **kwargs).learn(128)

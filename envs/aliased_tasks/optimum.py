"""The exact optima of the aliased-state tasks, and the exact expected return of any memoryless policy.

A memoryless (reactive) policy maps the observation to a distribution over actions; in these tasks it turns
the env into a Markov chain over the true states, whose expected return is computed here exactly: by a
finite-horizon dynamic programme that respects the registered time limit, or by a linear solve of the
absorbing chain (infinite horizon). The optima are in closed form (see each env's docstring for the proof).
"""

from __future__ import annotations

import math

import numpy as np

from . import gridworld, short_corridor

#: The tasks :func:`memoryless_return` knows, with the number of distinct observations and of actions.
TASKS: dict[str, tuple[int, int]] = {"short_corridor": (1, 2), "gridworld": (4, 4)}
#: The observation index of each top-row cell of the gridworld (the two grey cells share index 1), the row of
#: a policy table: cell 0 -> 0, grey -> 1, cell 2 -> 2, cell 4 -> 3.
GRIDWORLD_OBSERVATION_OF_CELL: tuple[int, ...] = (0, 1, 2, 1, 3)


def short_corridor_return(p: float) -> float:
    """Expected return (infinite horizon) of going right with probability ``p`` in the short corridor,
    J(p) = (2p - 4) / (p (1 - p)) (Sutton & Barto, Example 13.1); ``-inf`` for p in {0, 1}.

    :param p: the probability of action 1 (right), in [0, 1]
    """
    if p <= 0.0 or p >= 1.0:
        return -math.inf
    return (2.0 * p - 4.0) / (p * (1.0 - p))


def short_corridor_optimum() -> tuple[float, float]:
    """``(p*, J*)``: the best memoryless policy of the short corridor goes right with probability
    p* = 2 - sqrt(2) (the root of dJ/dp = 0, i.e. p^2 - 4p + 2 = 0, in (0, 1)); its expected return is
    J* = -(6 + 4 sqrt(2)) ~ -11.657 (infinite horizon; the 500-step limit changes it by less than 1e-20)."""
    return 2.0 - math.sqrt(2.0), -(6.0 + 4.0 * math.sqrt(2.0))


def gridworld_return(p: float) -> float:
    """Expected return (infinite horizon) of the aliased gridworld's policy that goes east in cell 0, south in
    cell 2, west in cell 4, and east with probability ``p`` (else west) in the grey cells:
    J(p) = -(3 + 4 / (p (1 - p))) / 5; ``-inf`` for p in {0, 1} (one side never reaches the end).

    :param p: the probability of east in the grey cells, in [0, 1]
    """
    if p <= 0.0 or p >= 1.0:
        return -math.inf
    return -(3.0 + 4.0 / (p * (1.0 - p))) / 5.0


def gridworld_optimum() -> tuple[float, float]:
    """``(p*, J*)``: the best memoryless policy of the aliased gridworld goes east with probability p* = 1/2 in
    the grey cells (and east in cell 0, south in cell 2, west in cell 4); J* = -19/5 = -3.8 (infinite
    horizon; the 100-step limit changes it by less than 1e-14)."""
    return 0.5, -19.0 / 5.0


def check_policy(task: str, policy: np.ndarray) -> np.ndarray:
    """The policy table of ``task`` as a float64 array ``(n_observations, n_actions)`` whose rows are
    probability distributions, or ``ValueError`` naming what is wrong.

    :param task: a key of :data:`TASKS`
    :param policy: action probabilities, one row per distinct observation (see :data:`GRIDWORLD_OBSERVATION_OF_CELL`)
    """
    if task not in TASKS:
        raise ValueError(f"Unknown task {task!r}; allowed are {list(TASKS)}")
    table = np.asarray(policy, dtype=np.float64)
    shape = TASKS[task]
    if table.shape == shape[1:] and shape[0] == 1:
        table = table[None]
    if table.shape != shape or not np.all(table >= 0.0) or not np.allclose(table.sum(axis=1), 1.0, atol=1e-12):
        raise ValueError(
            f"policy for {task!r} must be {shape[0]} row(s) of {shape[1]} action probabilities summing to 1, "
            f"got {policy!r}"
        )
    return table


def markov_chain(task: str, policy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The Markov chain a memoryless policy makes of ``task``, built from the env's own transition function.

    :param task: a key of :data:`TASKS`
    :param policy: see :func:`check_policy`
    :return: ``(P, r, start, terminal)``: transition matrix over all states (terminal rows zero), expected
        reward of a step from each state, start distribution and the terminal states' mask
    """
    table = check_policy(task, policy)
    if task == "short_corridor":
        n, goal = short_corridor.N_STATES, short_corridor.GOAL
        P, r = np.zeros((n, n)), np.zeros(n)
        for s in range(goal):
            for a, prob in enumerate(table[0]):
                P[s, short_corridor.corridor_step(s, a)] += prob
                r[s] += prob * short_corridor.STEP_REWARD
        start = np.eye(n)[0]
        terminal = np.arange(n) == goal
        return P, r, start, terminal
    n = gridworld.N_STATES
    P, r = np.zeros((n, n)), np.zeros(n)
    for s in range(gridworld.N_TOP):
        for a, prob in enumerate(table[GRIDWORLD_OBSERVATION_OF_CELL[s]]):
            nxt, reward = gridworld.gridworld_step(s, a)
            P[s, nxt] += prob
            r[s] += prob * reward
    start = np.where(np.arange(n) < gridworld.N_TOP, 1.0 / gridworld.N_TOP, 0.0)
    terminal = np.isin(np.arange(n), sorted(gridworld.TERMINAL))
    return P, r, start, terminal


def memoryless_return(task: str, policy: np.ndarray, horizon: int | None = None) -> float:
    """The exact expected (undiscounted) return of a memoryless policy.

    :param task: ``"short_corridor"`` or ``"gridworld"``
    :param policy: action probabilities, one row per distinct observation (the corridor has one; see
        :data:`GRIDWORLD_OBSERVATION_OF_CELL` for the gridworld's)
    :param horizon: the time limit (episodes truncated after ``horizon`` steps): a finite-horizon dynamic
        programme ``V_k = r + P V_{k-1}``, ``V_0 = 0``; ``None`` for the infinite horizon (a linear solve of the
        absorbing chain; ``-inf`` if an episode can go on forever)
    """
    P, r, start, terminal = markov_chain(task, policy)
    if horizon is not None:
        if isinstance(horizon, bool) or int(horizon) != horizon or horizon < 0:
            raise ValueError(f"horizon must be a non-negative integer or None, got {horizon!r}")
        value = np.zeros(len(r))
        for _ in range(int(horizon)):
            value = r + P @ value
        return float(start @ value)
    # Every step costs at least 1, so the return is -inf unless every state the chain can reach from the
    # start can reach a terminal state; on those states I - Q is then invertible.
    live = _reachable(P, start > 0) & ~terminal
    if not np.all(_reachable(P.T, terminal)[live]):
        return -math.inf
    Q = P[np.ix_(live, live)]
    value = np.linalg.solve(np.eye(len(Q)) - Q, r[live])
    return float(start[live] @ value)


def _reachable(P: np.ndarray, sources: np.ndarray) -> np.ndarray:
    """The states reachable from ``sources`` in zero or more steps of the chain ``P`` (pass ``P.T`` for the
    states from which ``sources`` can be reached)."""
    reached = sources.copy()
    for _ in range(len(P)):
        reached = reached | (reached.astype(float) @ P > 0)
    return reached

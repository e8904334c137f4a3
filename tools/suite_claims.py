"""The study's verdicts on the paper's three claims, by the rules its README fixed before any result
(comparisons/results/suite/README.md, "The measures"), read off the suite's report and its C2 benchmark.

    python tools/suite_claims.py comparisons/results/suite [--cost comparisons/results/suite/cost.csv]

Writes ``OUT/claims.md`` and prints it. It reads only what ``sb3-olpomdp report OUT`` wrote (``report/*.csv`` and
each task's ``<task>/report/convergence.csv``), the stored spec (``spec.yml``) and the benchmark's CSV
(``benchmarks/suite_cost.py --out``); it computes no statistic of its own, it only applies the rules:

* **C1** (DPS, and the other stochastic policies, do better than the greedy value methods under partial
  observability) holds for an algorithm X if the 95% intervals of P(X > Y) on the partially observable group lie
  above 0.5 for every value method Y; it is a claim about partial observability if the same does not hold on the
  fully observable group (or holds by less: a smaller P(X > Y) there for every Y).
* **C2** (OLPOMDP costs less per step) holds for an OLPOMDP entry if its learner time per env step is below every
  value method's on every task both ran.
* **C3** (OLPOMDP converges slowly) is judged per task and value method: OLPOMDP is *slower* if fewer of its seeds
  reach the threshold, or as many (at least one) do and its median env steps to the threshold is larger; *faster*
  the other way round; a task where neither reaches the threshold says nothing.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import pandas as pd

from sb3_olpomdp.harness.spec.yaml_limits import read_yaml_file

VALUE_ALGOS = ("dqn", "qrdqn")  # greedy value methods
MEMORY_ALGOS = ("ppo_lstm",)  # the reference with memory: not an X of C1
PARTIAL, FULL = "partially observable", "fully observable"
RULES = (__doc__ or "").split("\n\n", 3)[3].rstrip()  # the rules, as the docstring states them


def labels_by_algo(spec: dict[str, Any]) -> tuple[list[str], list[str], list[str]]:
    """The suite's (OLPOMDP entries, value methods, other memoryless learners) by their labels."""
    algos = {a["label"]: a.get("algo", a["label"]) for a in spec.get("algos") or []}
    olpomdp = [label for label, algo in algos.items() if algo == "olpomdp"]
    value = [label for label, algo in algos.items() if algo in VALUE_ALGOS]
    others = [label for label, algo in algos.items() if label not in olpomdp + value and algo not in MEMORY_ALGOS]
    return olpomdp, value, others


def _interval(p: float, low: float, high: float) -> str:
    return f"{p:.2f} [{low:.2f}, {high:.2f}]"


def c1(poi: pd.DataFrame, xs: list[str], value: list[str]) -> list[str]:
    """C1's table: P(X > Y) on each group, and its verdict per X."""
    table = poi.set_index(["group", "algo_x", "algo_y"])
    rows, verdicts = [], []
    for x in xs:
        above = {}
        for group in (PARTIAL, FULL):
            pairs = [(x, y) for y in value if (group, x, y) in table.index]
            above[group] = bool(pairs) and all(table.loc[(group, *p), "ci_low"] > 0.5 for p in pairs)
        for y in value:
            cells = []
            for group in (PARTIAL, FULL):
                r = table.loc[(group, x, y)] if (group, x, y) in table.index else None
                cells.append("-" if r is None else _interval(r["p_x_better"], r["ci_low"], r["ci_high"]))
            rows.append({"X": x, "Y": y, f"P(X > Y), {PARTIAL}": cells[0], f"P(X > Y), {FULL}": cells[1]})
        less = all(
            (FULL, x, y) in table.index
            and table.loc[(FULL, x, y), "p_x_better"] < table.loc[(PARTIAL, x, y), "p_x_better"]
            for y in value
            if (PARTIAL, x, y) in table.index
        )
        if not above[PARTIAL]:
            verdicts.append(f"- **{x}**: C1 does not hold (an interval of P({x} > Y) does not lie above 0.5).")
        elif not above[FULL] or less:
            verdicts.append(f"- **{x}**: C1 holds, and as a claim about partial observability.")
        else:
            verdicts.append(f"- **{x}**: C1's inequality holds, but as much on the fully observable tasks.")
    return [pd.DataFrame(rows).to_markdown(index=False), "", *verdicts]


def memory_line(agg: pd.DataFrame) -> list[str]:
    """RecurrentPPO's normalised IQM on the partially observable group beside the best memoryless one."""
    part = agg[agg["group"] == PARTIAL].set_index("algo")
    if part.empty:
        return []
    lines = []
    memoryless = part.drop([a for a in MEMORY_ALGOS if a in part.index])
    best = memoryless["iqm"].idxmax()
    for a in MEMORY_ALGOS:
        if a in part.index:
            r = part.loc[a]
            lines.append(f"- {a} (memory): IQM {_interval(r['iqm'], r['iqm_ci_low'], r['iqm_ci_high'])}")
    r = part.loc[best]
    lines.append(f"- best memoryless, {best}: IQM {_interval(r['iqm'], r['iqm_ci_low'], r['iqm_ci_high'])}")
    return ["Normalised IQM on the partially observable group:", "", *lines]


def c2(cost: pd.DataFrame, olpomdp: list[str], value: list[str]) -> list[str]:
    """C2's table: learner µs per env step of every OLPOMDP entry and value method per task, and the verdicts."""
    wide = cost.pivot(index="task", columns="algo", values="learner us/step")
    shown = [a for a in olpomdp + value if a in wide.columns]
    lines = [wide[shown].to_markdown(floatfmt=",.1f"), ""]
    for x in olpomdp:
        if x not in wide.columns:
            continue
        losses = [
            f"{y} on {task}"
            for task, row in wide.iterrows()
            for y in value
            if y in wide.columns and pd.notna(row[y]) and pd.notna(row[x]) and not row[x] < row[y]
        ]
        verdict = "holds" if not losses else f"does not hold (not cheaper than {', '.join(losses)})"
        lines.append(f"- **{x}**: C2 {verdict}.")
    return lines


def c3_verdict(o: pd.Series, v: pd.Series) -> str:
    """Slower / faster / the same / nothing, by the seeds that reach the threshold and then the median steps."""
    if o["n_converged"] == 0 and v["n_converged"] == 0:
        return "nothing (neither reaches it)"
    if o["fraction_converged"] != v["fraction_converged"]:
        return "slower" if o["fraction_converged"] < v["fraction_converged"] else "faster"
    if o["steps_median"] == v["steps_median"]:
        return "the same"
    return "slower" if o["steps_median"] > v["steps_median"] else "faster"


def _reached(r: pd.Series) -> str:
    text = f"{int(r['n_converged'])}/{int(r['n_seeds'])}"
    if r["n_converged"] > 0:
        text += f", {r['steps_median']:,.0f} steps [{r['steps_median_ci_low']:,.0f}, {r['steps_median_ci_high']:,.0f}]"
    return text


def c3(out: Path, tasks: list[str], olpomdp: list[str], value: list[str]) -> list[str]:
    """C3's table per task and the count of its verdicts per OLPOMDP entry."""
    rows, counts = [], {x: {} for x in olpomdp}
    for task in tasks:
        path = out / task / "report" / "convergence.csv"
        if not path.is_file():
            continue
        conv = pd.read_csv(path).set_index("algo")
        for x in (a for a in olpomdp if a in conv.index):
            for y in (a for a in value if a in conv.index):
                verdict = c3_verdict(conv.loc[x], conv.loc[y])
                counts[x][verdict] = counts[x].get(verdict, 0) + 1
                rows.append(
                    {
                        "task": task,
                        "OLPOMDP": x,
                        "reached": _reached(conv.loc[x]),
                        "value method": y,
                        "its reached": _reached(conv.loc[y]),
                        "OLPOMDP is": verdict,
                    }
                )
    if not rows:
        return ["No task's convergence table yet."]
    lines = [pd.DataFrame(rows).to_markdown(index=False), ""]
    for x, c in counts.items():
        lines.append(f"- **{x}** against the value methods: " + ", ".join(f"{v} on {n}" for v, n in sorted(c.items())))
    return lines


def claims(out: Path, cost_path: Path | None) -> str:
    """``claims.md``'s text."""
    spec = read_yaml_file(out / "spec.yml", "stored spec")
    olpomdp, value, others = labels_by_algo(spec)
    report = out / "report"
    lines = ["# The paper's claims, by the rules fixed before the results", "", RULES, ""]
    lines += ["## C1: partial observability", ""]
    lines += c1(pd.read_csv(report / "probability_of_improvement.csv"), olpomdp + others, value) + [""]
    lines += memory_line(pd.read_csv(report / "aggregates.csv")) + [""]
    lines += ["## C2: cost per step (learner µs per env step)", ""]
    if cost_path is not None and cost_path.is_file():
        lines += c2(pd.read_csv(cost_path), olpomdp, value)
    else:
        lines.append("Not measured yet (`python benchmarks/suite_cost.py --out OUT/cost.csv`).")
    lines += ["", "## C3: convergence (seeds that reach the threshold; median env steps to it, with its CI)", ""]
    lines += c3(out, list(spec.get("tasks") or {}), olpomdp, value)
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path, help="the suite's --out folder, after 'sb3-olpomdp report OUT'")
    parser.add_argument("--cost", type=Path, default=None, help="suite_cost.py's CSV (default: OUT/cost.csv)")
    args = parser.parse_args(argv)
    if not (args.out / "report" / "probability_of_improvement.csv").is_file():
        print(f"suite_claims: no report under {args.out}: run 'sb3-olpomdp report {args.out}' first", file=sys.stderr)
        return 2
    text = claims(args.out, args.cost or args.out / "cost.csv")
    (args.out / "claims.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

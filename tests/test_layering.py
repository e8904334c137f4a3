"""Imports run one way: uris_auv knows nothing of SB3; the algorithm knows nothing of URIS or the harness."""

import subprocess
import sys


def imported_after(statement: str) -> set[str]:
    code = f"import sys; {statement}; print('\\n'.join(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    return set(out.split())


def test_env_package_imports_no_sb3_or_torch():
    modules = imported_after("import uris_auv, uris_auv.controllers")
    assert not {m for m in modules if m.split(".")[0] in ("stable_baselines3", "torch", "sb3_olpomdp")}


def test_aliased_tasks_import_no_sb3_torch_or_uris():
    modules = imported_after("import aliased_tasks.optimum, gymnasium; gymnasium.make('Aliased/Gridworld-v0')")
    assert not {m for m in modules if m.split(".")[0] in ("stable_baselines3", "torch", "sb3_olpomdp", "uris_auv")}


def test_algorithm_imports_no_uris_and_no_harness():
    modules = imported_after("import sb3_olpomdp; from sb3_olpomdp import OLPOMDP")
    assert "uris_auv" not in modules and "aliased_tasks" not in modules
    assert not {m for m in modules if m.startswith(("sb3_olpomdp.harness", "sb3_olpomdp.fused", "rl_zoo3", "ray"))}


def test_fused_engine_imports_no_torch_or_sb3():
    """The numba engine needs neither: ``sb3_olpomdp`` imports them only when OLPOMDP or a policy is used."""
    modules = imported_after(
        "from sb3_olpomdp.fused import FusedOLPOMDP, evaluate; from sb3_olpomdp import OLPOMDPOptions"
    )
    assert not {m for m in modules if m.split(".")[0] in ("stable_baselines3", "torch")}
    assert "sb3_olpomdp.olpomdp" not in modules

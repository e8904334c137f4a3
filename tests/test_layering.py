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


def test_algorithm_imports_no_uris_and_no_harness():
    modules = imported_after("import sb3_olpomdp; from sb3_olpomdp import OLPOMDP")
    assert "uris_auv" not in modules
    assert not {m for m in modules if m.startswith(("sb3_olpomdp.harness", "sb3_olpomdp.fused", "rl_zoo3", "ray"))}


def test_fused_engine_imports_no_torch_or_sb3():
    """The numba engine needs neither: ``sb3_olpomdp`` imports them only when OLPOMDP or a policy is used."""
    modules = imported_after(
        "from sb3_olpomdp.fused import FusedOLPOMDP, evaluate; from sb3_olpomdp import OLPOMDPOptions"
    )
    assert not {m for m in modules if m.split(".")[0] in ("stable_baselines3", "torch")}
    assert "sb3_olpomdp.olpomdp" not in modules


def test_the_algorithm_learns_without_numba_on_the_numpy_closed_form():
    """numba is a dependency, but where it cannot be imported (a platform without its wheels) OLPOMDP runs the
    NumPy closed form: ``import numba`` made to fail in a fresh interpreter."""
    code = (
        "import sys; sys.modules['numba'] = None\n"
        "from sb3_olpomdp import OLPOMDP\n"
        "model = OLPOMDP('MlpPolicy', 'CartPole-v1', seed=0).learn(64)\n"
        "print(type(model._score).__name__, model.num_timesteps, 'numba' in sys.modules and sys.modules['numba'])"
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout.split()
    assert out == ["ClosedFormScore", "64", "None"]

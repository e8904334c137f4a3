"""Imports run one way: the env packages know nothing of SB3; the algorithm nothing of URIS, the fused engine or the
harness; the fused engine nothing of the harness; the harness and the CLI know them all."""

import ast
import subprocess
import sys
from pathlib import Path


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


# ------------------------------------------------------------------- every import statement, in functions too
ROOT = Path(__file__).resolve().parents[1]
#: package -> the packages it must not import (at module level or inside a function)
FORBIDDEN = {
    "uris_auv": ("stable_baselines3", "torch", "sb3_olpomdp", "sb3_contrib", "rl_zoo3"),
    "aliased_tasks": ("stable_baselines3", "torch", "sb3_olpomdp", "sb3_contrib", "rl_zoo3"),
    "sb3_olpomdp.fused": ("sb3_olpomdp.harness", "sb3_olpomdp.cli", "stable_baselines3", "torch"),
    "sb3_olpomdp.algorithm": ("uris_auv", "sb3_olpomdp.harness", "sb3_olpomdp.fused", "sb3_olpomdp.cli", "rl_zoo3"),
}


def _package_of(path: Path) -> str:
    """The layer a source file belongs to: the env packages, the fused engine, the harness, or the algorithm."""
    rel = path.relative_to(ROOT)
    if rel.parts[0] == "envs":
        return rel.parts[1]
    if rel.parts[:2] == ("sb3_olpomdp", "fused"):
        return "sb3_olpomdp.fused"
    if rel.parts[:2] == ("sb3_olpomdp", "harness") or rel.name == "cli.py":
        return "sb3_olpomdp.harness"
    return "sb3_olpomdp.algorithm"


def _module_of(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = rel.parts[1:] if rel.parts[0] == "envs" else rel.parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> list[tuple[int, str, list[str]]]:
    """Every import in ``path`` as (line, absolute module, imported names), relative imports resolved."""
    tree = ast.parse(path.read_text(), str(path))
    here = _module_of(path).split(".")
    package = here if path.name == "__init__.py" else here[:-1]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name, []) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            module = ".".join(base + ([node.module] if node.module else []))
            found.append((node.lineno, module, [alias.name for alias in node.names]))
    return found


def _sources() -> list[Path]:
    return sorted((ROOT / "sb3_olpomdp").rglob("*.py")) + sorted((ROOT / "envs").rglob("*.py"))


def test_no_import_runs_against_the_layering():
    """Env packages <- nothing of SB3; the algorithm <- nothing of URIS, the engine or the harness; the fused
    engine <- nothing of the harness (or of torch and SB3); checked on every import statement, inside functions
    and ``TYPE_CHECKING`` blocks too."""
    wrong = []
    for path in _sources():
        layer = _package_of(path)
        for line, module, _ in _imports(path):
            for banned in FORBIDDEN.get(layer, ()):
                if module == banned or module.startswith(banned + "."):
                    wrong.append(f"{path.relative_to(ROOT)}:{line} imports {module} ({layer} <- {banned})")
    assert not wrong, "\n".join(wrong)


def test_no_private_name_is_imported_from_another_package():
    """A leading underscore means "of this package only": no module imports one from another package."""
    wrong = []
    for path in _sources():
        package = _module_of(path).rsplit(".", 1)[0] if path.name != "__init__.py" else _module_of(path)
        for line, module, names in _imports(path):
            source_package = module.rsplit(".", 1)[0]
            private = [n for n in names if n.startswith("_") and not n.startswith("__")]
            if private and module.startswith(("sb3_olpomdp", "uris_auv")) and source_package != package:
                wrong.append(f"{path.relative_to(ROOT)}:{line} imports {private} from {module}")
            if module.split(".")[-1].startswith("_") and module.startswith("sb3_olpomdp") and source_package != package:
                wrong.append(f"{path.relative_to(ROOT)}:{line} imports the private module {module}")
    assert not wrong, "\n".join(wrong)


def test_the_layering_check_sees_imports_inside_functions(tmp_path, monkeypatch):
    """The check is not vacuous: an import of the harness inside a function of the engine is found."""
    fake = ROOT / "sb3_olpomdp" / "fused" / "engine.py"
    tree = _imports(fake)
    assert tree, "the engine's imports were not read"
    source = "def f():\n    from sb3_olpomdp.harness.run import runner\n"
    probe = tmp_path / "probe.py"
    probe.write_text(source)
    monkeypatch.setattr(Path, "relative_to", lambda self, other: Path("sb3_olpomdp/fused/probe.py"))
    ((line, module, names),) = _imports(probe)
    assert (line, module, names) == (2, "sb3_olpomdp.harness.run", ["runner"])
    assert _package_of(probe) == "sb3_olpomdp.fused"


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

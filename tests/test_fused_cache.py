"""numba's cache of the engine's kernels is stale when any file they are compiled from changes
(``sb3_olpomdp.fused.cache``), not only the kernel's own file: real numba caches in fresh interpreters."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytest.importorskip("numba")

from sb3_olpomdp.fused import cache  # noqa: E402

INLINED = """
import numba

@numba.njit(inline="always")
def value():
    return {value}
"""
KERNEL = """
import numba
from inlined import value

@numba.njit(cache=True)
def kernel():
    return value()
"""
DRIVER = """
import sys
sys.path.insert(0, {tree!r})
if {register}:
    from sb3_olpomdp.fused.cache import register_tree
    register_tree([{tree!r} + "/inlined.py", {tree!r} + "/kernel.py"])
import kernel
print(kernel.kernel())
"""


def _tree(tmp_path: Path, value: float) -> None:
    (tmp_path / "inlined.py").write_text(textwrap.dedent(INLINED.format(value=value)))
    (tmp_path / "kernel.py").write_text(textwrap.dedent(KERNEL))


def _run(tmp_path: Path, register: bool) -> float:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / ("cache-tree" if register else "cache-plain")))
    code = textwrap.dedent(DRIVER.format(tree=str(tmp_path), register=register))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.split()[-1])


def test_an_edit_of_an_inlined_module_alone_recompiles_a_kernel_of_a_registered_tree(tmp_path):
    _tree(tmp_path, 1.0)
    assert _run(tmp_path, register=False) == 1.0 and _run(tmp_path, register=True) == 1.0  # both cached now
    _tree(tmp_path, 2.0)
    stamp = os.stat(tmp_path / "inlined.py")
    os.utime(tmp_path / "inlined.py", ns=(stamp.st_atime_ns, stamp.st_mtime_ns + 10**9))  # a later edit
    assert _run(tmp_path, register=False) == 1.0  # numba alone: the kernel's own file did not change
    assert _run(tmp_path, register=True) == 2.0  # the registered tree: recompiled with the edit
    assert _run(tmp_path, register=True) == 2.0  # and cached again


def test_the_engine_kernels_are_stamped_with_every_file_they_are_compiled_from():
    from sb3_olpomdp.fused import policy, step, task

    sources = {Path(p).name for p in cache.engine_sources()}
    assert {"policy.py", "step.py", "task.py", "lanemath.py", "update.py", "dynamics.py"} <= sources
    for kernel in (step.advance, task.rk4_step, policy.forward):
        locator = kernel._cache._impl.locator
        assert isinstance(locator, cache.SourceTreeLocator)
        own, tree = locator.get_source_stamp()
        assert {Path(f).name for f, _, _ in tree} == sources


def test_tree_stamp_follows_modification_time_and_size(tmp_path):
    f = tmp_path / "a.py"
    f.write_text("x = 1\n")
    before = cache.tree_stamp([str(f), str(tmp_path / "missing.py")])
    assert before[1] == (str(tmp_path / "missing.py"), 0.0, -1)
    f.write_text("x = 10\n")
    assert cache.tree_stamp([str(f)]) != before[:1]

"""Load a script of ``benchmarks/`` as a module, for the tests of the benchmarks.

The scripts are not a package: they import each other by file name (``from peers import ...``), so their folder
goes on ``sys.path``. ``register`` also enters the module in ``sys.modules`` under its name, for the scripts whose
dataclasses or process-pool workers look their module up by name.
"""

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def load_benchmark(name: str, register: bool = False) -> ModuleType:
    """The module of ``benchmarks/<name>.py``, freshly executed."""
    if str(BENCHMARKS) not in sys.path:
        sys.path.insert(0, str(BENCHMARKS))
    spec = importlib.util.spec_from_file_location(name, BENCHMARKS / f"{name}.py")
    assert spec is not None and spec.loader is not None, f"no benchmark script {name}.py in {BENCHMARKS}"
    module = importlib.util.module_from_spec(spec)
    if register:
        sys.modules[name] = module
    spec.loader.exec_module(module)
    return module

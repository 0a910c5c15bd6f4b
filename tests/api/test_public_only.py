"""The public-API tests and the tutorial use nothing but ``costbt_dsl``'s root: no private module."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import costbt_dsl

HERE = Path(__file__).resolve().parent
DOCS = HERE.parents[1] / "docs"
PUBLIC_TESTS = ("test_public_nodes.py", "test_public_factory.py")


def costbt_imports(source: str) -> list[str]:
    """Every module of costbt_dsl imported by ``source`` (``costbt_dsl`` itself included)."""
    found: list[str] = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "costbt_dsl":
            found.append(node.module)
        elif isinstance(node, ast.Import):
            found += [a.name for a in node.names if a.name.split(".")[0] == "costbt_dsl"]
    return found


def test_the_public_api_tests_import_only_the_package_root() -> None:
    for name in PUBLIC_TESTS:
        modules = costbt_imports((HERE / name).read_text(encoding="utf-8"))
        assert modules and set(modules) == {"costbt_dsl"}, (name, modules)


def test_the_tutorial_imports_only_the_package_root() -> None:
    text = (DOCS / "python-api.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    modules = [m for block in blocks for m in costbt_imports(block)]
    assert modules and set(modules) == {"costbt_dsl"}, modules


def test_every_public_name_is_exported_and_typed() -> None:
    for name in costbt_dsl.__all__:
        assert getattr(costbt_dsl, name) is not None, name
    assert (Path(costbt_dsl.__file__).parent / "py.typed").is_file()


def test_importing_the_package_imports_nothing_heavy() -> None:
    import subprocess
    import sys

    code = "import sys, costbt_dsl; print(sorted(m for m in sys.modules if m.startswith('costbt_dsl')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "['costbt_dsl']"

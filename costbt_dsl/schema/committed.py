"""The generic schemas committed under ``schemas/`` (shipped as ``costbt_dsl.schemas``), and how to rewrite them.

They are generated from the built-in catalogue only; ``tests/schema/test_committed.py`` fails when a
committed file differs from what this module generates, and says how to regenerate them::

    .venv/bin/python -m costbt_dsl.schema            # rewrites schemas/*.json and schemas/*.xsd
"""

from __future__ import annotations

import os
from collections.abc import Callable

from costbt_dsl.schema.json_schema import json_schema, render_json_schema
from costbt_dsl.schema.xsd import BTCPP_XSD_FILE, btcpp_xsd, render_xsd
from costbt_dsl.schema.xsd_costbt import COSTBT_XSD_FILE, costbt_xsd

__all__ = ["JSON_SCHEMA_FILE", "REGENERATE", "generic_schemas", "write_generic_schemas"]

#: The generic JSON Schema's file name (its ``$id`` ends with it too).
JSON_SCHEMA_FILE = "costbt-document.schema.json"
#: The command that rewrites the committed schemas, run from the project's root.
REGENERATE = ".venv/bin/python -m costbt_dsl.schema schemas"

_GENERATORS: dict[str, Callable[[], str]] = {
    JSON_SCHEMA_FILE: lambda: render_json_schema(json_schema()),
    BTCPP_XSD_FILE: lambda: render_xsd(btcpp_xsd()),
    COSTBT_XSD_FILE: lambda: render_xsd(costbt_xsd()),
}


def generic_schemas() -> dict[str, str]:
    """File name → text of every generic schema, as committed."""
    return {name: generate() for name, generate in sorted(_GENERATORS.items())}


def write_generic_schemas(directory: str) -> list[str]:
    """Write every generic schema into ``directory`` (created if needed); the paths written, sorted."""
    os.makedirs(directory, exist_ok=True)
    written: list[str] = []
    for name, text in generic_schemas().items():
        path = os.path.join(directory, name)
        with open(path, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        written.append(path)
    return written

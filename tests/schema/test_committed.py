"""The schemas committed in schemas/ are exactly what the catalogue generates (a drift fails, with the fix)."""

from __future__ import annotations

import importlib.resources
from pathlib import Path

import pytest

from costbt_dsl.schema.__main__ import main
from costbt_dsl.schema.committed import JSON_SCHEMA_FILE, REGENERATE, generic_schemas
from costbt_dsl.schema.json_schema import SCHEMA_URL
from costbt_dsl.schema.xsd import BTCPP_XSD_FILE
from costbt_dsl.schema.xsd_costbt import COSTBT_XSD_FILE

SCHEMAS = Path(__file__).resolve().parents[2] / "schemas"


@pytest.mark.parametrize("name", sorted(generic_schemas()))
def test_committed_schema_matches_the_catalogue(name: str) -> None:
    committed = SCHEMAS / name
    assert committed.is_file(), f"{committed} is missing; generate it: {REGENERATE}"
    expected = generic_schemas()[name].encode("utf-8")
    assert committed.read_bytes() == expected, f"schemas/{name} drifted from the node catalogue; run: {REGENERATE}"


def test_the_committed_set_and_names() -> None:
    assert set(generic_schemas()) == {JSON_SCHEMA_FILE, BTCPP_XSD_FILE, COSTBT_XSD_FILE}
    assert SCHEMA_URL.endswith("/" + JSON_SCHEMA_FILE)
    shipped = importlib.resources.files("costbt_dsl.schemas")
    assert all(shipped.joinpath(name).is_file() for name in generic_schemas())


def test_the_regeneration_command_writes_the_committed_bytes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    target = tmp_path / "out"
    assert main([str(target)]) == 0
    assert sorted(capsys.readouterr().out.split()) == sorted(str(target / n) for n in generic_schemas())
    for name, text in generic_schemas().items():
        assert (target / name).read_bytes() == text.encode("utf-8")
    assert main(["a", "b"]) == 2 and main(["--help"]) == 2
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main([str(blocker)]) == 3
    assert "cannot write" in capsys.readouterr().err

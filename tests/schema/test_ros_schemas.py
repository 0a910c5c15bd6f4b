"""The generated schemas describe declared ROS leaves: the example validates, bad values are refused."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import jsonschema
import pytest
import yaml
from lxml import etree

from costbt_dsl.schema.json_schema import json_schema
from costbt_dsl.schema.xsd import btcpp_xsd, render_xsd
from costbt_dsl.schema.xsd_costbt import COSTBT_XSD_FILE, costbt_xsd

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ros2" / "declared_leaves"


@pytest.fixture(scope="module")
def xsd(tmp_path_factory: pytest.TempPathFactory) -> etree.XMLSchema:
    folder = tmp_path_factory.mktemp("xsd")
    (folder / COSTBT_XSD_FILE).write_text(render_xsd(costbt_xsd()), encoding="utf-8")
    (folder / "btcpp.xsd").write_text(render_xsd(btcpp_xsd()), encoding="utf-8")
    return etree.XMLSchema(etree.parse(str(folder / "btcpp.xsd")))


def test_the_example_is_valid_xsd(xsd: etree.XMLSchema) -> None:
    assert xsd.validate(etree.parse(str(EXAMPLE.with_suffix(".xml")))), xsd.error_log


@pytest.mark.parametrize(
    ("old", "new", "what"),
    [
        ('result_timeout="120"', 'result_timeout="-1"', "minInclusive"),
        ('result_timeout="120"', 'result_timout="120"', "result_timout"),
        ('qos="sensor_data"', 'qos="sensor"', "sensor"),
        ('distro="jazzy"', 'distro="iron"', "iron"),
        ('type="std_srvs/srv/Trigger"', 'type="std_srvs/msg/Trigger"', "pattern"),
        ('field="pose.pose.position.x"', 'field="pose..x"', "pattern"),
        ('<costbt:Output port="message"', '<costbt:Feedback port="message"', "Feedback"),
        (
            '<costbt:Input port="frame" field="pose.header.frame_id" default="map"/>',
            '<costbt:Output port="f" field="a" default="m"/>',
            "default",
        ),
    ],
)
def test_the_xsd_refuses_bad_declarations(xsd: etree.XMLSchema, old: str, new: str, what: str) -> None:
    text = EXAMPLE.with_suffix(".xml").read_text(encoding="utf-8")
    assert old in text
    assert not xsd.validate(etree.fromstring(text.replace(old, new, 1).encode()))
    assert what in str(xsd.error_log)


def _example() -> dict[str, Any]:
    data: dict[str, Any] = yaml.safe_load(EXAMPLE.with_suffix(".yaml").read_text(encoding="utf-8"))
    return data


def test_the_example_is_valid_json_schema() -> None:
    jsonschema.validate(_example(), json_schema())


@pytest.mark.parametrize(
    ("leaf", "key", "value"),
    [
        (0, "result_timeout", -1),
        (0, "result_timout", 5),
        (3, "qos", "sensor"),
        (1, "type", "std_srvs/msg/Trigger"),
        (2, "ports", [{"output": "x", "field": "data"}]),
        (0, "ports", [{"input": "x", "output": "y", "field": "a"}]),
        (0, "ports", [{"input": "x", "field": "a..b"}]),
    ],
)
def test_the_json_schema_refuses_bad_declarations(leaf: int, key: str, value: object) -> None:
    data = copy.deepcopy(_example())
    data["ros_nodes"][leaf][key] = value
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, json_schema())


def test_the_json_schema_checks_the_settings() -> None:
    data = copy.deepcopy(_example())
    data["ros_interfaces"]["distro"] = "iron"
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, json_schema())
    data["ros_interfaces"] = {"path": "one_folder"}
    jsonschema.validate(data, json_schema())

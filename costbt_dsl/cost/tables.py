"""The ergonomics tables, as data: WISHA's lifting calculator and the revised NIOSH equation.

The numbers live in two JSON files beside this module, each with its source, so that a user can
check them against the original sheets and replace them:

* ``wisha_tables.json`` — the WISHA lifting calculator of SPEC.md §5 (Washington State L&I). The
  unadjusted weight limits are kept in the chart's **pounds** (65/40/30, 70/50/40, 90/55/40,
  70/50/35) and converted to kg with ``kg_per_lb`` (0.45359237) when loaded, so 65 lb is
  29.4835 kg (SPEC.md's table shows it rounded, 29.48).
* ``niosh_tables.json`` — the revised NIOSH lifting equation (Applications Manual, 1994): the
  constants of the metric and U.S. forms, Table 5 (frequency multiplier) and Table 7 (coupling
  multiplier), and how costbt maps a task's fields onto the equation's variables.

Load the shipped tables with :func:`wisha_tables` / :func:`niosh_tables` (cached), or your own
file with :func:`load_wisha_tables` / :func:`load_niosh_tables`; pass the result to
:class:`~costbt_dsl.cost.model.CostEvaluator`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any

__all__ = [
    "NioshSystem",
    "NioshTables",
    "TableError",
    "WishaTables",
    "load_niosh_tables",
    "load_wisha_tables",
    "niosh_tables",
    "wisha_tables",
]


class TableError(ValueError):
    """A tables file is malformed (missing key, wrong shape, a value out of range)."""


@dataclass(frozen=True, slots=True)
class WishaTables:
    """The WISHA lifting calculator.

    Attributes:
        source: where the numbers come from.
        vertical_zones: zone names, top to bottom (above shoulder … knee to floor).
        horizontal_categories: ``close``, ``moderate``, ``far``.
        close_below: a horizontal distance (m) below this is ``close``.
        far_above: a horizontal distance (m) above this is ``far``; in between (both ends
            included) is ``moderate``.
        unadjusted_limit_kg: u, kg, one row per vertical zone, one column per horizontal category.
        twist_factor: a_i when the trunk twists more than 45° (1 otherwise).
        frequency_rows: row names of the limit-reduction table.
        frequency_upper_bounds: lifts/min; F falls in the first row whose bound is ≥ F, the last
            row (no bound) takes the rest.
        duration_upper_bounds: hours/day, the same rule for the columns.
        limit_reduction: l_i, one row per frequency row, one column per duration column.
        default_landmarks: shoulder, waist, knee heights in metres.
    """

    source: str
    vertical_zones: tuple[str, ...]
    horizontal_categories: tuple[str, ...]
    close_below: float
    far_above: float
    unadjusted_limit_kg: tuple[tuple[float, ...], ...]
    twist_factor: float
    frequency_rows: tuple[str, ...]
    frequency_upper_bounds: tuple[float, ...]
    duration_upper_bounds: tuple[float, ...]
    limit_reduction: tuple[tuple[float, ...], ...]
    default_landmarks: tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class NioshSystem:
    """The constants of one form of the NIOSH equation (``metric``: cm and kg; ``us``: in and lb)."""

    load_constant: float
    h_min: float
    h_max: float
    v_optimum: float
    v_coefficient: float
    v_max: float
    d_min: float
    d_max: float
    d_constant: float
    d_coefficient: float
    v_column_threshold: float


@dataclass(frozen=True, slots=True)
class NioshTables:
    """The revised NIOSH lifting equation's constants and tables.

    Attributes:
        source: where the numbers come from.
        systems: ``metric`` and ``us`` constants.
        asymmetry_coefficient: AM = 1 − coefficient · A (A in degrees).
        asymmetry_max: A above this gives AM = 0.
        frequency_min: F below this (lifts/min) is set to it.
        duration_upper_bounds: hours; ≤ first: short, ≤ second: moderate, above: long.
        frequencies: Table 5's rows (lifts/min), ascending.
        frequency_multiplier: Table 5, one row per frequency, six columns: (short, moderate,
            long) × (V below the threshold, V at or above it).
        coupling_multiplier: Table 7: coupling name → (V below the threshold, at or above it).
        horizontal_category_m: a WISHA horizontal category's representative H in metres.
        twist_angle_deg: A used for a task whose trunk twists more than 45°.
        default_coupling: the coupling used for every task (the task IR has no coupling field).
    """

    source: str
    systems: Mapping[str, NioshSystem]
    asymmetry_coefficient: float
    asymmetry_max: float
    frequency_min: float
    duration_upper_bounds: tuple[float, ...]
    frequencies: tuple[float, ...]
    frequency_multiplier: tuple[tuple[float, ...], ...]
    coupling_multiplier: Mapping[str, tuple[float, float]]
    horizontal_category_m: Mapping[str, float]
    twist_angle_deg: float
    default_coupling: str


def _get(data: dict[str, Any], key: str, where: str) -> Any:
    if not isinstance(data, dict) or key not in data:
        raise TableError(f"{where}: missing key {key!r}")
    return data[key]


def _num(value: Any, where: str, *, low: float = -math.inf, high: float = math.inf) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise TableError(f"{where}: {value!r} is not a finite number")
    if not low <= value <= high:
        raise TableError(f"{where}: {value!r} is outside [{low}, {high}]")
    return float(value)


def _matrix(value: Any, rows: int, cols: int, where: str, *, low: float, high: float) -> tuple[tuple[float, ...], ...]:
    if not isinstance(value, list) or len(value) != rows:
        raise TableError(f"{where}: expected {rows} rows")
    out = []
    for r, row in enumerate(value):
        if not isinstance(row, list) or len(row) != cols:
            raise TableError(f"{where}: row {r + 1} must have {cols} values")
        out.append(tuple(_num(v, f"{where}[{r + 1}]", low=low, high=high) for v in row))
    return tuple(out)


def _ascending(values: Any, where: str) -> tuple[float, ...]:
    if not isinstance(values, list):
        raise TableError(f"{where}: expected a list")
    out = tuple(_num(v, where, low=0.0) for v in values)
    if any(b <= a for a, b in zip(out, out[1:], strict=False)):
        raise TableError(f"{where}: values must be strictly ascending")
    return out


def _strings(value: Any, where: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise TableError(f"{where}: expected a list of strings")
    return tuple(value)


def parse_wisha_tables(data: dict[str, Any], where: str = "wisha tables") -> WishaTables:
    """Check and convert the parsed JSON of a WISHA tables file.

    Args:
        data: the JSON object.
        where: a name for messages.

    Returns:
        The tables, weight limits converted to kg.

    Raises:
        TableError: a key is missing or a value has the wrong shape or range.
    """
    zones = _strings(_get(data, "vertical_zones", where), f"{where}: vertical_zones")
    cats = _strings(_get(data, "horizontal_categories", where), f"{where}: horizontal_categories")
    if len(zones) != 4:
        raise TableError(f"{where}: vertical_zones must name 4 zones (above shoulder … knee to floor)")
    if len(cats) != 3:
        raise TableError(f"{where}: horizontal_categories must name 3 categories")
    bounds = _get(data, "horizontal_bounds_m", where)
    close_below = _num(_get(bounds, "close_below", where), f"{where}: close_below", low=0.0)
    far_above = _num(_get(bounds, "far_above", where), f"{where}: far_above", low=close_below)
    kg_per_lb = _num(_get(data, "kg_per_lb", where), f"{where}: kg_per_lb", low=0.0)
    lb = _matrix(_get(data, "unadjusted_limit_lb", where), 4, 3, f"{where}: unadjusted_limit_lb", low=0.0, high=1e4)
    rows = _strings(_get(data, "frequency_rows", where), f"{where}: frequency_rows")
    f_bounds = _ascending(_get(data, "frequency_upper_bounds_per_min", where), f"{where}: frequency bounds")
    if len(f_bounds) != len(rows) - 1:
        raise TableError(f"{where}: frequency_upper_bounds_per_min needs one bound fewer than frequency_rows")
    d_bounds = _ascending(_get(data, "duration_upper_bounds_h", where), f"{where}: duration bounds")
    cols = _strings(_get(data, "duration_columns", where), f"{where}: duration_columns")
    if len(d_bounds) != len(cols) - 1:
        raise TableError(f"{where}: duration_upper_bounds_h needs one bound fewer than duration_columns")
    reduction = _matrix(
        _get(data, "limit_reduction", where), len(rows), len(cols), f"{where}: limit_reduction", low=0.0, high=1.0
    )
    lm = _get(data, "default_landmarks_m", where)
    landmarks = tuple(_num(_get(lm, k, where), f"{where}: {k}", low=0.0) for k in ("shoulder", "waist", "knee"))
    if not landmarks[0] > landmarks[1] > landmarks[2]:
        raise TableError(f"{where}: default landmarks must satisfy shoulder > waist > knee")
    return WishaTables(
        source=str(data.get("source", "")),
        vertical_zones=zones,
        horizontal_categories=cats,
        close_below=close_below,
        far_above=far_above,
        unadjusted_limit_kg=tuple(tuple(v * kg_per_lb for v in row) for row in lb),
        twist_factor=_num(_get(data, "twist_factor", where), f"{where}: twist_factor", low=0.0, high=1.0),
        frequency_rows=rows,
        frequency_upper_bounds=f_bounds,
        duration_upper_bounds=d_bounds,
        limit_reduction=reduction,
        default_landmarks=(landmarks[0], landmarks[1], landmarks[2]),
    )


def _system(data: Any, where: str) -> NioshSystem:
    def n(key: str, low: float = 0.0) -> float:
        return _num(_get(data, key, where), f"{where}: {key}", low=low)

    return NioshSystem(
        load_constant=n("load_constant"),
        h_min=n("h_min"),
        h_max=n("h_max"),
        v_optimum=n("v_optimum"),
        v_coefficient=n("v_coefficient"),
        v_max=n("v_max"),
        d_min=n("d_min", low=1e-9),
        d_max=n("d_max"),
        d_constant=n("d_constant"),
        d_coefficient=n("d_coefficient"),
        v_column_threshold=n("v_column_threshold"),
    )


def parse_niosh_tables(data: dict[str, Any], where: str = "niosh tables") -> NioshTables:
    """Check and convert the parsed JSON of a NIOSH tables file.

    Args:
        data: the JSON object.
        where: a name for messages.

    Returns:
        The tables.

    Raises:
        TableError: a key is missing or a value has the wrong shape or range.
    """
    systems_data = _get(data, "systems", where)
    systems = {name: _system(_get(systems_data, name, where), f"{where}: {name}") for name in ("metric", "us")}
    freqs = _ascending(_get(data, "frequency_per_min", where), f"{where}: frequency_per_min")
    fm = _matrix(
        _get(data, "frequency_multiplier", where), len(freqs), 6, f"{where}: frequency_multiplier", low=0.0, high=1.0
    )
    d_bounds = _ascending(_get(data, "duration_upper_bounds_h", where), f"{where}: duration bounds")
    if len(d_bounds) != 2:
        raise TableError(f"{where}: duration_upper_bounds_h needs 2 bounds (short/moderate, moderate/long)")
    cm_data = _get(data, "coupling_multiplier", where)
    if not isinstance(cm_data, dict) or not cm_data:
        raise TableError(f"{where}: coupling_multiplier must map coupling names to two values")
    coupling: dict[str, tuple[float, float]] = {}
    for name, pair in cm_data.items():
        if not isinstance(pair, list) or len(pair) != 2:
            raise TableError(f"{where}: coupling {name!r} needs two values (V below, V at or above the threshold)")
        coupling[str(name)] = (
            _num(pair[0], f"{where}: {name}", low=0.0, high=1.0),
            _num(pair[1], f"{where}: {name}", low=0.0, high=1.0),
        )
    mapping = _get(data, "task_mapping", where)
    cats = _get(mapping, "horizontal_category_m", where)
    if not isinstance(cats, dict):
        raise TableError(f"{where}: horizontal_category_m must map category names to metres")
    default_coupling = str(_get(mapping, "default_coupling", where))
    if default_coupling not in coupling:
        raise TableError(f"{where}: default_coupling {default_coupling!r} is not in coupling_multiplier")
    return NioshTables(
        source=str(data.get("source", "")),
        systems=MappingProxyType(systems),
        asymmetry_coefficient=_num(_get(data, "asymmetry_coefficient", where), f"{where}: asymmetry", low=0.0),
        asymmetry_max=_num(_get(data, "asymmetry_max_deg", where), f"{where}: asymmetry_max_deg", low=0.0),
        frequency_min=_num(_get(data, "frequency_min_per_min", where), f"{where}: frequency_min", low=0.0),
        duration_upper_bounds=d_bounds,
        frequencies=freqs,
        frequency_multiplier=fm,
        coupling_multiplier=MappingProxyType(coupling),
        horizontal_category_m=MappingProxyType({str(k): _num(v, f"{where}: {k}", low=0.0) for k, v in cats.items()}),
        twist_angle_deg=_num(_get(mapping, "twist_angle_deg", where), f"{where}: twist_angle_deg", low=0.0),
        default_coupling=default_coupling,
    )


def _read_json(path: str | Path) -> dict[str, Any]:
    from costbt_dsl.frontends.json_depth import JsonLimit, loads_located
    from costbt_dsl.frontends.text_input import read_regular_text

    text, problem = read_regular_text(str(path))
    if text is None:
        raise TableError(f"{path}: cannot read it: {problem}")
    try:
        data = loads_located(text)
    except (json.JSONDecodeError, JsonLimit) as exc:
        raise TableError(f"{path}: not JSON costbt can read: {exc}") from None
    if not isinstance(data, dict):
        raise TableError(f"{path}: expected a JSON object")
    return data


def _read_packaged(name: str) -> dict[str, Any]:
    text = resources.files("costbt_dsl.cost").joinpath(name).read_text(encoding="utf-8")
    data = json.loads(text)
    if not isinstance(data, dict):
        raise TableError(f"{name}: expected a JSON object")
    return data


def load_wisha_tables(path: str | Path) -> WishaTables:
    """Read a WISHA tables file (the format of the shipped ``wisha_tables.json``).

    Raises:
        TableError: the file cannot be read or is malformed.
    """
    return parse_wisha_tables(_read_json(path), str(path))


def load_niosh_tables(path: str | Path) -> NioshTables:
    """Read a NIOSH tables file (the format of the shipped ``niosh_tables.json``).

    Raises:
        TableError: the file cannot be read or is malformed.
    """
    return parse_niosh_tables(_read_json(path), str(path))


@lru_cache(maxsize=1)
def wisha_tables() -> WishaTables:
    """The shipped WISHA tables (``costbt_dsl/cost/wisha_tables.json``)."""
    return parse_wisha_tables(_read_packaged("wisha_tables.json"), "wisha_tables.json")


@lru_cache(maxsize=1)
def niosh_tables() -> NioshTables:
    """The shipped NIOSH tables (``costbt_dsl/cost/niosh_tables.json``)."""
    return parse_niosh_tables(_read_packaged("niosh_tables.json"), "niosh_tables.json")

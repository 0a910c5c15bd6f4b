"""The sweep's grid: ``--grid NAME=V1,V2,…`` or ``--grid NAME=START:STOP:STEP`` per weight, and ``--seeds``.

* ``NAME`` is a weight: ``eta``, ``rho``, ``xi`` or ``upsilon`` (η, ρ, ξ, υ are accepted too).
* ``V1,V2,…`` a list of numbers from 0 to 1e6 (``MAX_WEIGHT``, as in a document); ``START:STOP:STEP``
  the numbers from START to STOP inclusive in steps of STEP > 0 (``0:1:0.25`` → 0, 0.25, 0.5, 0.75,
  1), rounded to 12 decimals so that 0.1 steps give 0.3, not 0.30000000000000004.
* ``--seeds`` a list ``0,1,2`` or an inclusive range ``0:9`` of integers ≥ 0.

The points are the Cartesian product of the axes in the order given, the seeds varying fastest;
point indices follow that order, and every output is sorted by them. Mistakes are located
diagnostics on the option (``--grid:2:5`` is the fifth character of the second ``--grid``).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

from costbt_dsl.cost.check import MAX_WEIGHT
from costbt_dsl.diagnostics import Diagnostic, DiagnosticError, SourceSpan, error
from costbt_dsl.ir.tasks import WEIGHT_NAMES

__all__ = ["MAX_POINTS", "GridAxis", "SweepPoint", "expand", "parse_grid", "parse_seeds"]

#: The most points a sweep may have.
MAX_POINTS = 100_000
#: The largest seed: a 64-bit integer, as a sim scenario's ``seed`` (SIM009).
MAX_SEED = 2**63 - 1
_SYMBOLS = {"η": "eta", "ρ": "rho", "ξ": "xi", "υ": "upsilon"}


@dataclass(frozen=True, slots=True)
class GridAxis:
    """One weight and the values it takes."""

    name: str
    values: tuple[float, ...]


@dataclass(frozen=True, slots=True)
class SweepPoint:
    """One run of the sweep: the weights it overrides (in grid order) and its seed."""

    index: int
    weights: tuple[tuple[str, float], ...]
    seed: int

    def label(self) -> str:
        """``eta=0.5 rho=0.5 seed=0``."""
        return " ".join([*(f"{k}={v:g}" for k, v in self.weights), f"seed={self.seed}"])


def _number(text: str, span: SourceSpan, what: str) -> tuple[float | None, Diagnostic | None]:
    try:
        value = float(text)
    except ValueError:
        return None, error("SWEEP001", f"{what} '{_shown(text)}' is not a number", span)
    if not math.isfinite(value):
        return None, error("SWEEP001", f"{what} '{_shown(text)}' is not a finite number", span)
    return value, None


def _range(parts: list[str], starts: list[int], option: int) -> tuple[tuple[float, ...], list[Diagnostic]]:
    names = ("start", "stop", "step")
    numbers: list[float] = []
    problems: list[Diagnostic] = []
    for name, part, col in zip(names, parts, starts, strict=True):
        value, problem = _number(part.strip(), SourceSpan("--grid", option, col), name)
        if problem is not None:
            problems.append(problem)
        elif value is not None:
            numbers.append(value)
    if problems:
        return (), problems
    start, stop, step = numbers
    if step <= 0:
        return (), [error("SWEEP001", f"step must be > 0, got {step:.3g}", SourceSpan("--grid", option, starts[2]))]
    if start < 0:
        return (), [
            error("SWEEP001", f"weights must be >= 0, got {start:.3g}", SourceSpan("--grid", option, starts[0]))
        ]
    if stop < start:
        return (), [
            error("SWEEP001", f"stop {stop:g} is below start {start:g}", SourceSpan("--grid", option, starts[1]))
        ]
    if stop > MAX_WEIGHT:
        return (), [_too_big(stop, SourceSpan("--grid", option, starts[1]))]
    span = (stop - start) / step  # finite: start, stop ≤ 1e6 and step > 0 (a tiny step gives a huge count)
    if span >= MAX_POINTS:
        return (), [
            error(
                "SWEEP001",
                f"the range has about {span + 1:.3g} values (at most {MAX_POINTS})",
                SourceSpan("--grid", option, starts[0]),
            )
        ]
    count = math.floor(span + 1e-9) + 1
    return tuple(round(start + i * step, 12) for i in range(count)), []


def _shown(text: str, limit: int = 40) -> str:
    """``text`` cut to ``limit`` characters: a message never echoes an unbounded argument."""
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _too_big(value: float, span: SourceSpan) -> Diagnostic:
    """SWEEP001 for a weight above :data:`MAX_WEIGHT` (the number said compactly)."""
    return error("SWEEP001", f"a weight is at most {MAX_WEIGHT:g}, got {value:.3g}", span)


def _pieces(text: str, sep: str, offset: int) -> tuple[list[str], list[int]]:
    """``text`` split at ``sep`` and the 1-based column of each piece's first non-blank character."""
    parts = text.split(sep)
    cols: list[int] = []
    at = offset
    for part in parts:
        cols.append(at + (len(part) - len(part.lstrip())))
        at += len(part) + 1
    return parts, cols


def parse_axis(text: str, option: int) -> tuple[GridAxis | None, list[Diagnostic]]:
    """One ``--grid`` value (the ``option``-th); the axis, or None and why."""
    where = SourceSpan("--grid", option, 1)
    if "=" not in text:
        return None, [error("SWEEP001", f"expected NAME=V1,V2,… or NAME=START:STOP:STEP, got '{_shown(text)}'", where)]
    raw_name, body = text.split("=", 1)
    name = _SYMBOLS.get(raw_name.strip(), raw_name.strip())
    if name not in WEIGHT_NAMES:
        close = [w for w in WEIGHT_NAMES if w.startswith(name[:1])] if name else []
        hint = f"; did you mean '{close[0]}'?" if close else ""
        return None, [
            error("SWEEP002", f"unknown weight '{raw_name.strip()}' (weights: {', '.join(WEIGHT_NAMES)}){hint}", where)
        ]
    body_col = len(raw_name) + 2
    if not body.strip():
        return None, [error("SWEEP001", f"no values for '{name}'", SourceSpan("--grid", option, body_col))]
    if ":" in body:
        parts, cols = _pieces(body, ":", body_col)
        if len(parts) != 3:
            return None, [
                error(
                    "SWEEP001",
                    f"a range is START:STOP:STEP, got '{_shown(body)}'",
                    SourceSpan("--grid", option, body_col),
                )
            ]
        values, problems = _range(parts, cols, option)
    else:
        parts, cols = _pieces(body, ",", body_col)
        got: list[float] = []
        problems = []
        for part, col in zip(parts, cols, strict=True):
            value, problem = _number(part.strip(), SourceSpan("--grid", option, col), "value")
            if problem is not None:
                problems.append(problem)
            elif value is not None:
                got.append(value)
        values = tuple(got)
        if not problems:
            for col, value in zip(cols, values, strict=True):
                if value < 0:
                    problems.append(
                        error("SWEEP001", f"weights must be >= 0, got {value:.3g}", SourceSpan("--grid", option, col))
                    )
                elif value > MAX_WEIGHT:
                    problems.append(_too_big(value, SourceSpan("--grid", option, col)))
        if not problems and len(set(values)) != len(values):
            problems.append(error("SWEEP001", f"'{name}' lists a value twice", SourceSpan("--grid", option, body_col)))
    if not problems and values and values[0] < 0:
        problems.append(error("SWEEP001", "weights must be >= 0", SourceSpan("--grid", option, body_col)))
    if problems:
        return None, problems
    return GridAxis(name, values), []


def parse_grid(options: Sequence[str]) -> tuple[GridAxis, ...]:
    """Every ``--grid`` value, in order.

    Raises:
        DiagnosticError: ``SWEEP001`` (syntax, a value, a weight given twice), ``SWEEP002`` (unknown weight).
    """
    axes: list[GridAxis] = []
    problems: list[Diagnostic] = []
    for i, text in enumerate(options, start=1):
        axis, found = parse_axis(text, i)
        problems += found
        if axis is not None:
            if any(a.name == axis.name for a in axes):
                problems.append(error("SWEEP001", f"weight '{axis.name}' is swept twice", SourceSpan("--grid", i, 1)))
            else:
                axes.append(axis)
    if problems:
        raise DiagnosticError(problems)
    return tuple(axes)


def parse_seeds(text: str) -> tuple[int, ...]:
    """``0,1,2`` or ``0:9`` (inclusive).

    Raises:
        DiagnosticError: ``SWEEP005``, located on ``--seeds``.
    """
    problems: list[Diagnostic] = []
    if ":" in text:
        parts, cols = _pieces(text, ":", 1)
        if len(parts) != 2:
            raise DiagnosticError(
                [error("SWEEP005", f"a seed range is FIRST:LAST, got '{_shown(text)}'", SourceSpan("--seeds", 1, 1))]
            )
    else:
        parts, cols = _pieces(text, ",", 1)
    seeds: list[int] = []
    for part, col in zip(parts, cols, strict=True):
        stripped = part.strip()
        if not (stripped.isascii() and stripped.isdigit()):
            problems.append(
                error("SWEEP005", f"seed '{_shown(stripped)}' is not an integer >= 0", SourceSpan("--seeds", 1, col))
            )
        elif len(stripped.lstrip("0")) > 19 or int(stripped) > MAX_SEED:
            problems.append(
                error("SWEEP005", f"seed '{_shown(stripped)}' is above {MAX_SEED}", SourceSpan("--seeds", 1, col))
            )
        else:
            seeds.append(int(stripped))
    if problems:
        raise DiagnosticError(problems)
    if ":" in text:
        if seeds[1] < seeds[0]:
            raise DiagnosticError(
                [
                    error(
                        "SWEEP005",
                        f"last seed {seeds[1]} is below the first {seeds[0]}",
                        SourceSpan("--seeds", 1, cols[1]),
                    )
                ]
            )
        if seeds[1] - seeds[0] >= MAX_POINTS:
            raise DiagnosticError(
                [error("SWEEP005", f"the seed range has more than {MAX_POINTS} seeds", SourceSpan("--seeds", 1, 1))]
            )
        seeds = list(range(seeds[0], seeds[1] + 1))
    if len(set(seeds)) != len(seeds):
        raise DiagnosticError([error("SWEEP005", "a seed is listed twice", SourceSpan("--seeds", 1, 1))])
    return tuple(seeds)


def expand(axes: Sequence[GridAxis], seeds: Sequence[int]) -> list[SweepPoint]:
    """The points of the grid, in order (seeds fastest).

    Raises:
        DiagnosticError: ``SWEEP001`` when there would be more than :data:`MAX_POINTS` points.
    """
    total = math.prod(len(a.values) for a in axes) * len(seeds)
    if total > MAX_POINTS:
        raise DiagnosticError(
            [error("SWEEP001", f"the grid has {total} points (at most {MAX_POINTS})", SourceSpan("--grid", 1, 1))]
        )
    names = [a.name for a in axes]
    points: list[SweepPoint] = []
    for values in itertools.product(*(a.values for a in axes)):
        for seed in seeds:
            points.append(SweepPoint(len(points), tuple(zip(names, values, strict=True)), seed))
    return points

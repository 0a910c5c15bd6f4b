"""Read and write one large document in each syntax: XML, YAML and the DSL (``.cbt``).

Generates a tree of ``--nodes`` nodes (default 100,000: Sequences of ten children, leaves with a name
and a port, a script attribute now and then, a few comments, the node models), writes it as XML, reads
that, and then, for each syntax, times reading the text to the IR (best of ``--repeat`` runs) and
writing the IR back to text. The DSL is also read with the lark parser alone, the reference grammar,
to show what the fast reader buys. Prints a table; run it as ``python bench/bench_syntax.py``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

from costbt_dsl.diagnostics import Diagnostic, has_errors
from costbt_dsl.frontends import parse_cbt_string, parse_xml_string, parse_yaml_string
from costbt_dsl.frontends._cbt_build import build_document
from costbt_dsl.frontends._cbt_lark import parse_raw
from costbt_dsl.frontends.writers import write_cbt, write_xml, write_yaml
from costbt_dsl.frontends.writers.compare import ir_difference
from costbt_dsl.ir.document import Document, subtree_nodes

#: The issue's budget for reading a 100,000-node DSL or YAML file to the IR, in seconds.
BUDGET_S = 3.0


def generate_xml(nodes: int) -> str:
    """A BT.CPP v4 document with about ``nodes`` nodes in one tree."""
    lines = ['<root BTCPP_format="4" main_tree_to_execute="Big">', '  <BehaviorTree ID="Big">', "    <Sequence>"]
    count = 1
    group = 0
    while count < nodes:
        group += 1
        if group % 50 == 0:
            lines.append(f"      <!-- group {group} -->")
        lines.append(f'      <Sequence name="g{group}">')
        for i in range(min(9, nodes - count - 1)):
            script = ' _skipIf="done == true"' if i == 0 else ""
            lines.append(f'        <MoveTo name="m{i}" goal="{{pose_{i}}}"{script}/>')
        lines.append("      </Sequence>")
        count += 1 + min(9, nodes - count - 1)
    lines += ["    </Sequence>", "  </BehaviorTree>", "  <TreeNodesModel>", '    <Action ID="MoveTo">']
    lines += ['      <input_port name="goal" type="std::string">where to go</input_port>', "    </Action>"]
    lines += ["  </TreeNodesModel>", "</root>", ""]
    return "\n".join(lines)


def best_of(repeat: int, fn: Callable[[], object]) -> tuple[float, object]:
    """The shortest of ``repeat`` timed calls of ``fn``, and its last result."""
    best = float("inf")
    result: object = None
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - start)
    return best, result


def read_ok(outcome: object) -> Document:
    """The document of a front end's ``(document, diagnostics)``, which must have no error."""
    assert isinstance(outcome, tuple)
    doc, diagnostics = outcome
    assert isinstance(doc, Document) and not has_errors(diagnostics), diagnostics[:3]
    return doc


def read_cbt_with_lark(text: str) -> tuple[Document, list[Diagnostic]]:
    """The DSL read by the lark grammar alone (no fast reader)."""
    diagnostics: list[Diagnostic] = []
    doc = build_document(parse_raw(text), text, "big.cbt", ".", diagnostics, lambda p: (None, []))
    return doc, diagnostics


def main() -> int:
    """Run the benchmark and print the table, and at 100,000 nodes how YAML and the DSL read against the budget."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nodes", type=int, default=100_000, help="nodes in the tree (default 100000)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per measurement; the best counts (default 3)")
    parser.add_argument("--no-lark", action="store_true", help="skip the (slow) lark-only reading of the DSL")
    args = parser.parse_args()

    reference = read_ok(parse_xml_string(generate_xml(args.nodes), path="big.xml"))
    assert reference.trees[0].root is not None
    count = len(subtree_nodes(reference.trees[0].root)[0])
    texts = {"xml": write_xml(reference), "yaml": write_yaml(reference), "cbt": write_cbt(reference)}
    readers: dict[str, Callable[[], object]] = {
        "xml": lambda: parse_xml_string(texts["xml"], path="big.xml"),
        "yaml": lambda: parse_yaml_string(texts["yaml"], path="big.xml"),
        "cbt": lambda: parse_cbt_string(texts["cbt"], path="big.xml"),
    }
    writers: dict[str, Callable[[Document], str]] = {"xml": write_xml, "yaml": write_yaml, "cbt": write_cbt}

    print(f"{count:,} nodes, best of {args.repeat}")
    print(f"{'syntax':<12} {'size (MB)':>10} {'read (s)':>10} {'µs/node':>8} {'write (s)':>10}")
    read_times: dict[str, float] = {}
    for syntax in ("xml", "yaml", "cbt"):
        read_s, outcome = best_of(args.repeat, readers[syntax])
        assert ir_difference(reference, read_ok(outcome)) is None, syntax
        write_s, _ = best_of(args.repeat, lambda s=syntax: writers[s](reference))
        size = len(texts[syntax].encode("utf-8")) / 1e6
        print(f"{syntax:<12} {size:>10.1f} {read_s:>10.3f} {read_s / count * 1e6:>8.2f} {write_s:>10.3f}")
        read_times[syntax] = read_s
    if not args.no_lark:
        lark_s, outcome = best_of(1, lambda: read_cbt_with_lark(texts["cbt"]))
        assert ir_difference(reference, read_ok(outcome), ignore={"source_syntax", "path"}) is None
        size = len(texts["cbt"].encode("utf-8")) / 1e6
        print(f"{'cbt (lark)':<12} {size:>10.1f} {lark_s:>10.3f} {lark_s / count * 1e6:>8.2f} {'':>10}")
    if count >= 100_000:
        for syntax, label in (("yaml", "YAML"), ("cbt", "DSL")):
            verdict = "within" if read_times[syntax] <= BUDGET_S else "OVER"
            print(
                f"{label} read: {read_times[syntax]:.3f} s for {count:,} nodes, {verdict} the {BUDGET_S:.0f} s budget"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""What BT.CPP 4.10 and Groot2 see in an XML file, restated independently of costbt's code.

``BTCPP_BUILTINS`` is the list of the 42 node models BT.CPP 4.10.0 registers (its
``<TreeNodesModel>`` with builtin models), typed in from the reference table, not taken from
costbt's catalogue. :func:`undeclared_ids` says which node IDs a file uses that BT.CPP's factory
would not know and the file's own ``<TreeNodesModel>`` does not declare.
"""

from __future__ import annotations

from lxml import etree

BTCPP_BUILTINS: dict[str, str] = {
    **dict.fromkeys(
        ["AlwaysFailure", "AlwaysSuccess", "Script", "SetBlackboard", "Sleep", "UnsetBlackboard", "WasEntryUpdated"],
        "Action",
    ),
    "ScriptCondition": "Condition",
    **dict.fromkeys(
        [
            "AsyncFallback",
            "AsyncSequence",
            "Fallback",
            "IfThenElse",
            "Parallel",
            "ParallelAll",
            "ReactiveFallback",
            "ReactiveSequence",
            "Sequence",
            "SequenceWithMemory",
            "Switch2",
            "Switch3",
            "Switch4",
            "Switch5",
            "Switch6",
            "TryCatch",
            "WhileDoElse",
        ],
        "Control",
    ),
    **dict.fromkeys(
        [
            "Delay",
            "ForceFailure",
            "ForceSuccess",
            "Inverter",
            "KeepRunningUntilFailure",
            "LoopBool",
            "LoopDouble",
            "LoopInt",
            "LoopString",
            "Precondition",
            "Repeat",
            "RetryUntilSuccessful",
            "RunOnce",
            "SkipUnlessUpdated",
            "Timeout",
            "WaitValueUpdate",
        ],
        "Decorator",
    ),
    "SubTree": "SubTree",
}
EXPLICIT = ("Action", "Condition", "Control", "Decorator")


def parse(text: str) -> etree._Element:
    """The root element of an XML text (bytes-safe for a declaration)."""
    return etree.fromstring(text.encode("utf-8"))


def models_of(root: etree._Element) -> dict[str, etree._Element]:
    """The ``<TreeNodesModel>`` entries of a file by ID (asserting there is at most one element and no duplicate)."""
    elements = root.findall("TreeNodesModel")
    assert len(elements) <= 1
    out: dict[str, etree._Element] = {}
    for el in elements[0] if elements else ():
        if isinstance(el.tag, str):
            assert el.get("ID") not in out, f"duplicate model {el.get('ID')}"
            out[el.get("ID")] = el
    return out


def used_ids(root: etree._Element) -> set[str]:
    """Every node type a file's trees use (the tag, or ``ID`` of the explicit form; SubTree calls aside)."""
    out: set[str] = set()
    for tree in root.findall("BehaviorTree"):
        for el in tree.iter():
            if el is tree or not isinstance(el.tag, str):
                continue
            if el.tag == "SubTree":
                out.add("SubTree")
            elif el.tag in EXPLICIT:
                out.add(el.get("ID"))
            else:
                out.add(el.tag)
    return out


def undeclared_ids(text: str) -> set[str]:
    """IDs the file uses that are neither BT.CPP 4.10 built-ins nor declared in its own ``<TreeNodesModel>``."""
    root = parse(text)
    return used_ids(root) - set(BTCPP_BUILTINS) - set(models_of(root))

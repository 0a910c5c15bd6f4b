"""The DSL front end: costbt's ``.cbt`` syntax to the IR, every value located, every problem a diagnostic.

The grammar is ``grammars/cbt.lark`` (LALR(1), read with lark); a faster hand-written reader of the same
language does the work when it can (:mod:`costbt_dsl.frontends._cbt_fast`), and both feed one builder
(:mod:`costbt_dsl.frontends._cbt_build`). Nothing raises: every problem, including an unexpected
internal one, is a :class:`~costbt_dsl.diagnostics.Diagnostic` with a ``CBT0xx`` code (:data:`CODES`).

The syntax reads like BehaviorTree.CPP's XML without the angle brackets: a node is its element name
followed by its attributes exactly as XML has them (``name="value"``, values always quoted, in source
order) and its children in braces; ``Action ID="MoveTo"`` and ``SubTree ID="Deliver"`` are the explicit
forms, and ``SequenceWithMemory <SequenceStar>`` keeps a v3 element name. Tasks, the cost model and the
weight rules are blocks of ``field = value`` lines; a declared ROS leaf is ``ros KIND ID "name" TYPE``
with its options and port mappings in braces (``docs/ros2-leaves.md``). ``// …`` and ``/* … */`` are
comments; they are kept where the IR has a place for them: before the ``root`` header (the comments
before ``<root>`` in XML), before an include, a tree, a node, the models block, a node model, a task,
a ROS leaf or a ROS port mapping, after the last child of a node, and at the end of the file
(``<!-- text -->`` in XML is ``// text`` here). Anywhere else
(inside a task, after a field) they are the DSL's own, as ``#`` comments are YAML's, and are not
kept. ::

    root BTCPP_format="4" main_tree_to_execute="Fetch"
    include "common.xml"          // .xml, .yaml and .cbt files, relative to this one
    // A first tree: fetch an object while the cell is safe.
    tree Fetch {
      ReactiveSequence name="while_safe" {
        IsCellSafe
        Sequence {
          Script code="attempts := 0"
          RetryUntilSuccessful num_attempts="3" {
            Grasp _onFailure="attempts += 1"
          }
          SubTree ID="PickAndPlace" object="{object_pose}"
        }
      }
    }
    models {
      condition IsCellSafe
      action Grasp editable color="red" {     // editable, then the model's other attributes
        in object: std::string = "gear1" "the object to grasp"
        out grasped: bool
        metadata shelf="A"
      }
    }
    task gear1 {
      position = [2.0, 1.0, 1.5]              // metres
      weight = 0.5                            // kg
      duration = 20                           // τ_des, s
      mean_duration = {robot: 24, human: 15}
      horizontal = moderate                   // close / moderate / far, or metres
      twist = false
      lifts_per_minute = 1
      hours_per_day = 2
      agents = [robot, human]
      description = "the small gear"
    }
    cost model { terms = [H, R, E, T]  epsilon = 0.001  ergonomics = wisha  duration_agent = robot }
    weights {
      rule { name = "worker in the cell"  when = "human_present"  eta = 0.51  rho = 0.49  xi = 0.6 }
      default { rho = 1 }
    }
    ros interfaces { path = ["interfaces"]  distro = jazzy }
    ros action NavigateToPose "navigate_to_pose" nav2_msgs/action/NavigateToPose {
      result_timeout = 120                    // options: field = value
      in x = pose.pose.position.x default "0" // in / out / feedback PORT = FIELD
      feedback left = distance_remaining
    }

Every item is optional and top-level items may come in any order. A tree without an ID gets BT.CPP's
``BehaviorTree_N``; a weight not written is 0, as in the XML extension elements; without ``default``
the rule is ρ = 1. Strings take the escapes ``\\"`` ``\\\\`` ``\\n`` ``\\r`` ``\\t`` and ``\\u{hex}``;
a name that is not a bare word (a tree ID with spaces, say) is written quoted.
"""

from __future__ import annotations

from lark.exceptions import UnexpectedInput

from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error
from costbt_dsl.frontends._cbt_build import Abort, build_document, loading
from costbt_dsl.frontends._cbt_errors import syntax_error
from costbt_dsl.frontends._cbt_fast import parse_raw_fast
from costbt_dsl.frontends._cbt_lark import parse_raw
from costbt_dsl.frontends._cbt_raw import Fallback, RawItem
from costbt_dsl.frontends._construct import paused_gc
from costbt_dsl.frontends.sources import remember_source
from costbt_dsl.frontends.text_input import InputCodes, internal_error, parse_file_with, parse_text_with
from costbt_dsl.ir.document import Document

__all__ = ["CODES", "parse_cbt_file", "parse_cbt_string", "read_raw"]

CODES: dict[str, str] = {
    "CBT001": "a syntax error: something unexpected where the grammar wants something else",
    "CBT002": "a bracket is not closed, or closes what it does not open",
    "CBT003": "a string or comment is not closed",
    "CBT004": "an unknown field or attribute",
    "CBT005": "a value has the wrong type, cannot be read, or has a bad escape",
    "CBT006": "something written twice (an attribute, a field, a block)",
    "CBT007": "a required part is missing (an explicit node's ID, a task's position, a rule's when …)",
    "CBT008": "an included file cannot be read, or files include each other in a cycle",
    "CBT009": "the file is not UTF-8 text or is too large",
    "CBT010": "nodes are nested too deeply",
    "CBT011": "an ID is written as an attribute where the syntax has its own place for it",
    "CBT012": "a tree does not have exactly one root node",
    "CBT013": "a quoted node or attribute name that is not an XML name (BT.CPP reads them as XML)",
    "CBT014": "the file is empty (nothing but blanks and comments)",
}

_INPUT_CODES = InputCodes(not_utf8="CBT009", too_large="CBT009")


def read_raw(text: str, fast: bool = True) -> list[RawItem]:
    """The raw parse of ``text``: the fast reader's, or lark's where it gives up (or ``fast`` is False).

    Raises:
        lark.exceptions.UnexpectedInput: ``text`` is not in the language.
    """
    if fast:
        try:
            return parse_raw_fast(text)
        except Fallback:
            pass
    return parse_raw(text)


def _load(path: str) -> tuple[Document | None, list[Diagnostic]]:
    from costbt_dsl.frontends import load_document  # late: the package imports this module

    return load_document(path)


def _parse(text: str, path: str, base_dir: str, real: str | None) -> tuple[Document | None, list[Diagnostic]]:
    diagnostics: list[Diagnostic] = []
    text = text.removeprefix("\ufeff")
    try:
        with paused_gc():
            try:
                items = read_raw(text)
            except UnexpectedInput as exc:
                return None, [syntax_error(exc, text, path)]
            if not items:  # as an empty .xml or .yaml file, an empty .cbt file is no document
                msg = "the file is empty; a document needs at least a 'tree NAME { … }'"
                return None, [error("CBT014", msg, SourceSpan(path, 1, 1))]
            remember_source(path, text, "cbt")
            with loading(real, path):
                document = build_document(items, text, path, base_dir, diagnostics, _load)
            del items  # freed while the collector is paused: its next run need not scan the raw parse
        return document, diagnostics
    except Abort:
        return None, diagnostics
    except RecursionError:
        diagnostics.append(error("CBT010", "the document is nested too deeply to read", SourceSpan(path, 1, 1)))
        return None, diagnostics
    except Exception as exc:  # noqa: BLE001 - a user's file must never crash the reader
        diagnostics.append(internal_error(path, exc))
        return None, diagnostics


def parse_cbt_string(
    text: str | bytes, path: str = "<string>", base_dir: str | None = None
) -> tuple[Document | None, list[Diagnostic]]:
    """Read a costbt DSL document given as text.

    Args:
        text: the document (bytes are read as UTF-8).
        path: the name diagnostics and spans use.
        base_dir: directory for relative include paths; default the current directory.

    Returns:
        The document (None when nothing usable could be read) and every diagnostic found.
    """
    return parse_text_with(_parse, _INPUT_CODES, text, path, base_dir)


def parse_cbt_file(path: str) -> tuple[Document | None, list[Diagnostic]]:
    """Read a costbt DSL file and every file it includes.

    Args:
        path: the file; diagnostics use it as given.

    Returns:
        The document (None when the file could not be read) and every diagnostic found.
    """
    return parse_file_with(_parse, _INPUT_CODES, path)

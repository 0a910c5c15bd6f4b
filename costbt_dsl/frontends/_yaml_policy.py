"""What costbt's YAML readers refuse, for the small YAML files (sim scenarios, dry-run scripts).

The document front end (:mod:`costbt_dsl.frontends.yaml_frontend`) refuses anchors and aliases,
keys written twice, several documents in one file and deep nesting; this module applies the same
policy to the files :class:`~costbt_dsl.frontends.yaml_located.LocatedYamlReader` reads, every
refusal one located diagnostic:

- an alias (``*name``) is refused where it is written (walking shared nodes can take exponential
  time: the "billion laughs");
- values nested more than :data:`MAX_DEPTH` levels deep are refused where the level begins;
- a key written twice in one mapping, and a key that is a list or a mapping, are refused;
- a file holding several documents (``---``) is refused at the second;
- a tag other than YAML's core ones (``!!python/object``, ``!custom``, ``!!timestamp`` …) is refused:
  nothing is ever constructed from a tag;
- a number must be finite (``.nan``, ``.inf`` and ``1e999`` are refused) and an integer must fit in
  64 bits (a 5000-digit integer is refused, not handed to ``int()``).

Implicit types are YAML's core ones only: null, booleans, integers, floats and strings (a date such as
``2024-01-01`` is a string). The composer is PyYAML's pure-Python one, whose recursion the depth
limit bounds; these files are small.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import yaml
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, ScalarNode, SequenceNode

from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error

__all__ = ["ALIAS_MESSAGE", "MAX_DEPTH", "ComposedYaml", "compose_checked", "reader_problem"]

#: How deep lists and mappings may nest (a scenario or script needs a handful of levels).
MAX_DEPTH = 100
#: The message of an alias, as the document front end words it.
ALIAS_MESSAGE = "anchors and aliases (&name, *name) are not supported; write the value out"
#: The smallest and largest integers costbt reads (int64 and uint64, BT.CPP's widest).
INT_RANGE = (-(2**63), 2**64 - 1)

_CORE = "tag:yaml.org,2002:"
_NULL, _BOOL, _INT, _FLOAT, _STR = (_CORE + t for t in ("null", "bool", "int", "float", "str"))
_SEQ, _MAP = _CORE + "seq", _CORE + "map"
_SCALAR_TAGS = frozenset({_NULL, _BOOL, _INT, _FLOAT, _STR})
#: Longer integer texts are out of range whatever they say (``-0x`` and 64 bits of binary fit).
_MAX_INT_TEXT = 80


class _Refused(yaml.MarkedYAMLError):
    """A refusal at a place while composing (an alias, too deep)."""


class _CoreResolver(yaml.resolver.Resolver):
    """YAML's implicit types without timestamps, merge keys (``<<``) and the ``=`` value key."""

    yaml_implicit_resolvers = {
        first: [(tag, rx) for tag, rx in rules if tag in _SCALAR_TAGS]
        for first, rules in yaml.resolver.Resolver.yaml_implicit_resolvers.items()
    }


class _Loader(yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser, yaml.composer.Composer, _CoreResolver):
    """PyYAML's pure-Python composer, refusing aliases and deep nesting where they are written."""

    def __init__(self, text: str) -> None:
        yaml.reader.Reader.__init__(self, text)
        yaml.scanner.Scanner.__init__(self)
        yaml.parser.Parser.__init__(self)
        yaml.composer.Composer.__init__(self)
        _CoreResolver.__init__(self)
        self.depth = 0

    def compose_node(self, parent: yaml.Node | None, index: int) -> yaml.Node | None:  # noqa: D102
        event = self.peek_event()
        mark: yaml.error.Mark = event.start_mark  # type: ignore[assignment]
        if isinstance(event, yaml.AliasEvent):
            raise _Refused(problem=ALIAS_MESSAGE, problem_mark=mark)
        if not isinstance(event, yaml.CollectionStartEvent):
            return super().compose_node(parent, index)
        if self.depth >= MAX_DEPTH:
            raise _Refused(problem=f"values are nested more than {MAX_DEPTH} levels deep", problem_mark=mark)
        self.depth += 1
        try:
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1


@dataclass
class ComposedYaml:
    """A composed document that passed the policy: its root (None: empty) and the value of each scalar."""

    root: yaml.Node | None
    scalars: dict[int, object] = field(default_factory=dict)

    def value(self, node: yaml.Node) -> object:
        """The plain Python value of ``node`` (None, bool, int, float, str, list or dict)."""
        if isinstance(node, ScalarNode):
            if id(node) in self.scalars:
                return self.scalars[id(node)]
            return _scalar(node)[0]
        if isinstance(node, SequenceNode):
            return [self.value(item) for item in node.value]
        return {self.value(k): self.value(v) for k, v in node.value}


def _shown(text: str, width: int = 30) -> str:
    """``text`` on one line, shortened to about ``width`` characters."""
    text = " ".join(text.split())
    return text if len(text) <= width else f"{text[: width - 3]}... ({len(text)} characters)"


def _tag_message(tag: str) -> str:
    shown = "!!" + tag[len(_CORE) :] if tag.startswith(_CORE) else tag
    return f"the tag '{_shown(shown, 60)}' is not supported: costbt reads plain values and constructs no tags"


_CONSTRUCTOR = SafeConstructor()


def _scalar(node: ScalarNode) -> tuple[object, str | None]:
    """The value of a scalar and None, or None and why it is refused."""
    tag, text = node.tag, str(node.value)
    if tag == _STR:
        return text, None
    if tag == _NULL:
        return None, None
    if tag == _BOOL:
        flag = SafeConstructor.bool_values.get(text.lower())
        return (flag, None) if flag is not None else (None, f"'{_shown(text)}' is not true or false")
    if tag == _INT:
        if len(text) > _MAX_INT_TEXT:
            return None, f"the integer {_shown(text)} is out of range (at most 64 bits)"
        try:
            number = _CONSTRUCTOR.construct_yaml_int(node)
        except (ValueError, yaml.YAMLError):
            return None, f"'{_shown(text)}' is not an integer"
        if not INT_RANGE[0] <= number <= INT_RANGE[1]:
            return None, f"the integer {_shown(text)} is out of range (at most 64 bits)"
        return number, None
    if tag == _FLOAT:
        try:
            real = float(_CONSTRUCTOR.construct_yaml_float(node))
        except (ValueError, OverflowError, yaml.YAMLError):
            return None, f"'{_shown(text)}' is not a number"
        if not math.isfinite(real):
            return None, f"the number '{_shown(text)}' is not finite; write a finite number"
        return real, None
    return None, _tag_message(tag)


def _describe(node: yaml.Node) -> str:
    return "a mapping" if isinstance(node, MappingNode) else "a list"


class _Checker:
    """Walks a composed graph (without recursion) and reports what the policy refuses."""

    def __init__(self, path: str, code: str) -> None:
        self.path, self.code = path, code
        self.diags: list[Diagnostic] = []
        self.scalars: dict[int, object] = {}

    def report(self, msg: str, node: yaml.Node) -> None:
        m = node.start_mark
        self.diags.append(error(self.code, msg, SourceSpan(self.path, m.line + 1, m.column + 1)))

    def scalar(self, node: ScalarNode) -> bool:
        value, problem = _scalar(node)
        if problem is not None:
            self.report(problem, node)
            return False
        self.scalars[id(node)] = value
        return True

    def walk(self, root: yaml.Node) -> None:
        stack = [root]
        while stack:
            node = stack.pop()
            if isinstance(node, ScalarNode):
                self.scalar(node)
            elif isinstance(node, SequenceNode):
                if node.tag != _SEQ:
                    self.report(_tag_message(node.tag), node)
                stack.extend(reversed(node.value))
            elif isinstance(node, MappingNode):
                if node.tag != _MAP:
                    self.report(_tag_message(node.tag), node)
                self.keys(node)
                stack.extend(v for _, v in reversed(node.value))

    def keys(self, node: MappingNode) -> None:
        seen: set[tuple[type, object]] = set()
        for key, _ in node.value:
            if not isinstance(key, ScalarNode):
                self.report(f"a key must be a single value (a name or a number), not {_describe(key)}", key)
                continue
            if not self.scalar(key):
                continue
            value = self.scalars[id(key)]
            if (type(value), value) in seen:
                self.report(f"'{_shown(str(key.value))}' is written twice in this mapping; keep one", key)
            seen.add((type(value), value))


def reader_problem(exc: yaml.reader.ReaderError, text: str, byte_offset: bool = False) -> tuple[str, int, int]:
    """PyYAML's refusal of a character, as a message and the 1-based line and column of the character.

    ``byte_offset``: the error comes from libyaml (``CSafeLoader``), whose position counts UTF-8 bytes.
    """
    position = max(exc.position, 0)
    if byte_offset:
        position = len(text.encode("utf-8", "surrogatepass")[:position].decode("utf-8", "ignore"))
    position = min(position, len(text))
    line = text.count("\n", 0, position) + 1
    column = position - (text.rfind("\n", 0, position) + 1) + 1
    return f"character #x{exc.character:04x} is not allowed in YAML ({exc.reason})", line, column


def _compose(text: str, path: str, code: str) -> tuple[yaml.Node | None, list[Diagnostic]]:
    loader: _Loader | None = None
    try:
        loader = _Loader(text)  # the reader checks the characters here
        root = loader.get_node() if loader.check_node() else None
        if loader.check_node():
            m = loader.peek_event().start_mark
            msg = "the file holds several YAML documents (---); keep one"
            return None, [error(code, msg, SourceSpan(path, m.line + 1, m.column + 1))]
        return root, []
    except _Refused as exc:
        m = exc.problem_mark
        assert m is not None
        return None, [error(code, str(exc.problem), SourceSpan(path, m.line + 1, m.column + 1))]
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)
        problem = " ".join(str(exc.problem or exc).split())
        return None, [error(code, f"invalid YAML: {problem}", SourceSpan(path, line, col))]
    except yaml.reader.ReaderError as exc:
        msg, line, col = reader_problem(exc, text)
        return None, [error(code, f"invalid YAML: {msg}", SourceSpan(path, line, col))]
    except yaml.YAMLError as exc:
        return None, [error(code, f"invalid YAML: {' '.join(str(exc).split())}", SourceSpan(path, 1, 1))]
    except RecursionError:  # pragma: no cover - MAX_DEPTH keeps the composer well inside the limit
        return None, [error(code, "the file is nested too deeply to read", SourceSpan(path, 1, 1))]
    finally:
        if loader is not None:
            loader.dispose()


def compose_checked(text: str, path: str, code: str) -> tuple[ComposedYaml | None, list[Diagnostic]]:
    """Compose ``text`` (one YAML document) and check it against the policy.

    Args:
        text: the file's text.
        path: the file's name as diagnostics show it.
        code: the code of every refusal (the format's "cannot be read / is not valid YAML" code).

    Returns:
        The composed document and no diagnostics, or None and one diagnostic per refusal (a
        syntax error, an alias, too deep, several documents: the first only).
    """
    root, diags = _compose(text, path, code)
    if diags:
        return None, diags
    checker = _Checker(path, code)
    if root is not None:
        checker.walk(root)
    if checker.diags:
        return None, sorted(checker.diags, key=lambda d: (d.span.line, d.span.column))
    return ComposedYaml(root, checker.scalars), []

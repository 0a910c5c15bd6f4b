"""The two errors of the scripting language: one for the text, one for running it.

:class:`ScriptSyntaxError` is raised by :func:`costbt_dsl.scripting.parse_script` and
:func:`~costbt_dsl.scripting.compile_script` (BT.CPP reports these when the tree is loaded);
:class:`ScriptRuntimeError` by :meth:`Script.run <costbt_dsl.scripting.evaluator.Script.run>` and
:meth:`~costbt_dsl.scripting.evaluator.Script.test` (BT.CPP throws these when the node ticks).
Both are :class:`ValueError` subclasses with a ``message`` attribute of one line.
"""

from __future__ import annotations


class ScriptSyntaxError(ValueError):
    """A script does not parse.

    Attributes:
        message: what is wrong, e.g. ``missing operand after '+'``.
        offset: 0-based character offset into ``source`` where the problem is (``len(source)``
            when something is missing at the end).
        source: the script text.
        code: the diagnostic code the validator reports it with (``SCR401``).
    """

    code = "SCR401"

    def __init__(self, message: str, offset: int, source: str = "") -> None:
        self.message = message
        self.offset = offset
        self.source = source
        super().__init__(f"{message} (line {self.line}, column {self.column})")

    @property
    def line(self) -> int:
        """1-based line of :attr:`offset` within the script."""
        return self.source.count("\n", 0, self.offset) + 1

    @property
    def column(self) -> int:
        """1-based column of :attr:`offset` within its line."""
        return self.offset - (self.source.rfind("\n", 0, self.offset) + 1) + 1

    def __reduce__(self) -> tuple[type[ScriptSyntaxError], tuple[str, int, str]]:
        return (type(self), (self.message, self.offset, self.source))


class ScriptTooLong(ScriptSyntaxError):
    """A script longer than :data:`~costbt_dsl.scripting.parser.MAX_SCRIPT_LENGTH` characters (``SCR404``).

    Parsing is linear in the script's length, but at about 5 µs a character a script of 300,000
    statements took over a minute to parse before the tree could run; costbt refuses such scripts
    instead (BT.CPP has no limit). The offset is 0: the whole script is the problem.
    """

    code = "SCR404"


class ScriptRuntimeError(ValueError):
    """Running a script failed: an unknown variable, a type error, a forbidden bool cast ….

    Attributes:
        message: what went wrong, in BehaviorTree.CPP's words where they are clear.
        source: the script that failed (filled in by :class:`~costbt_dsl.scripting.evaluator.Script`;
            empty while the error travels up through the expression).
    """

    def __init__(self, message: str, source: str = "") -> None:
        self.message = message
        self.source = source
        super().__init__(message)

    def __str__(self) -> str:
        if self.source:
            return f"{self.message} (in script [{self.source}])"
        return self.message

    def __reduce__(self) -> tuple[type[ScriptRuntimeError], tuple[str, str]]:
        return (type(self), (self.message, self.source))

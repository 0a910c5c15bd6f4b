"""The DSL reader finds each comment once, in one pass, never inside a string.

Scanning with ``finditer`` retried the comment pattern at every offset after the last comment: it
was quadratic in the text after it (a header comment made a 160 KB file take minutes) and, started
inside a string, read ``//example.org/a"`` out of a URL as a comment.
"""

from __future__ import annotations

from costbt_dsl.frontends._cbt_build import Builder

TEXT = """// header
root BTCPP_format="4" main_tree_to_execute="M"

tree M {
  Sequence {
    /* a block comment */
    SetBlackboard output_key="m" value="see http://example.org/a and /* not this */"
    AlwaysSuccess
  }
}
"""


def test_comments_are_found_once_and_never_inside_strings() -> None:
    builder = Builder(TEXT, "t.cbt", ".", [], lambda path: (None, []))
    found = [TEXT[start:end] for start, end, _ in builder.comments]
    assert found == ["// header", "/* a block comment */"]

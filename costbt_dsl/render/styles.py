"""The styles by name: each one's :class:`~costbt_dsl.render._common.StyleRules`."""

from __future__ import annotations

from costbt_dsl.render import _groot, _pytrees, _textbook
from costbt_dsl.render._common import StyleRules
from costbt_dsl.render.layout import Style

__all__ = ["rules"]

_RULES: dict[Style, StyleRules] = {
    Style.textbook: _textbook.RULES,
    Style.groot: _groot.RULES,
    Style.pytrees: _pytrees.RULES,
}


def rules(style: Style) -> StyleRules:
    """How ``style`` draws."""
    return _RULES[Style(style)]

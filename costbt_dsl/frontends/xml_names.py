"""Which strings can be XML element or attribute names, so every front end's IR can be written as XML.

BehaviorTree.CPP reads node IDs as element names and ports as attribute names, so a YAML key or a
quoted DSL name that XML cannot spell (``"odd name"``, ``"1st"``) has no BT.CPP file to be written
to. The front ends refuse such names where they are read (``YAML012``, ``CBT013``), which keeps the
writers total. A name is an XML 1.0 ``Name`` with at most one ``:`` between two non-empty parts (a
namespace prefix, as ``xsi:schemaLocation``).
"""

from __future__ import annotations

import re
from functools import lru_cache

__all__ = ["is_xml_name"]

# XML 1.0 (fifth edition) §2.3 NameStartChar and NameChar, without ':' (handled as the prefix mark).
_START = (
    "A-Z_a-z\u00c0-\u00d6\u00d8-\u00f6\u00f8-\u02ff\u0370-\u037d\u037f-\u1fff\u200c-\u200d"
    "\u2070-\u218f\u2c00-\u2fef\u3001-\ud7ff\uf900-\ufdcf\ufdf0-\ufffd\U00010000-\U000effff"
)
_REST = _START + r"\-.0-9\u00b7\u0300-\u036f\u203f-\u2040"
_NCNAME = f"[{_START}][{_REST}]*"
_NAME = re.compile(f"(?:{_NCNAME}:)?{_NCNAME}")
_NAME_CACHE_SIZE = 4096


@lru_cache(maxsize=_NAME_CACHE_SIZE)
def is_xml_name(name: str) -> bool:
    """Whether ``name`` can be written as an XML element or attribute name (optionally ``prefix:local``)."""
    return _NAME.fullmatch(name) is not None

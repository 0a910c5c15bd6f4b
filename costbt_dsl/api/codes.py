"""The diagnostic codes of node types registered in Python and of node packages (``NODE0xx``)."""

from __future__ import annotations

CODES: dict[str, str] = {
    "NODE001": "a node package cannot be loaded (import error, no register(factory), or it raised)",
    "NODE002": "a node type cannot be registered (a built-in or taken ID, not a node class or function)",
    "NODE003": "a node type's ports are not valid (a bad or repeated name, not a port declaration)",
    "NODE004": "a node package's type is not used: the backend implements that ID itself (warning)",
}

"""``python -m costbt_dsl.schema [DIR]``: rewrite the committed generic schemas (default DIR: ``schemas``)."""

from __future__ import annotations

import sys

from costbt_dsl.schema.committed import write_generic_schemas


def main(argv: list[str]) -> int:
    """Write the generic schemas into ``argv[0]`` (default ``schemas``); print each path; 2 on bad usage."""
    if len(argv) > 1 or (argv and argv[0].startswith("-")):
        sys.stderr.write("usage: python -m costbt_dsl.schema [DIR]\n")
        return 2
    try:
        for path in write_generic_schemas(argv[0] if argv else "schemas"):
            sys.stdout.write(path + "\n")
    except OSError as exc:
        sys.stderr.write(f"error: cannot write the schemas: {exc.strerror or exc}\n")
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

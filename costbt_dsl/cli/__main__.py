"""``python -m costbt_dsl.cli``: the ``costbt`` command."""

from costbt_dsl.cli.main import main

main()

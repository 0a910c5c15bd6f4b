"""``python -m costbt_dsl`` runs the command line."""

from costbt_dsl.cli.main import main

main()

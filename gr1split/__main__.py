"""``python -m gr1split``: the same command line as the ``gr1split`` script."""

from gr1split.cli import main

main(prog_name="gr1split")

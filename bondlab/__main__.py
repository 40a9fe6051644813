"""``python -m bondlab``: the ``bondlab`` command."""

from bondlab.cli import main

main()

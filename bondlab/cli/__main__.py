"""``python -m bondlab.cli``: the ``bondlab`` command."""

from bondlab.cli import main

main()

"""``python -m cranedyn.cli``: the same as the ``cranedyn`` command."""

from .app import main

main()

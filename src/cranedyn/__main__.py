"""``python -m cranedyn``: the same as the ``cranedyn`` command."""

from .cli.app import main

main()

"""The ``cranedyn`` command line (typer): one module per command group.

Importing this package stays light: every command imports what it needs when it runs."""

from .app import app, main

__all__ = ["app", "main"]

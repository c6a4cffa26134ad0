"""The ``biped`` command line (:func:`main`; the subcommands in :mod:`.app` and :mod:`.train`, shared argument
helpers in :mod:`.args`)."""

from .app import build_parser, main

__all__ = ["build_parser", "main"]

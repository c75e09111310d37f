"""Subcommands of the ``frictiongym`` command line (see :mod:`frictiongym.cli`)."""

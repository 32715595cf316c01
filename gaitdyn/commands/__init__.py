"""Subcommands of the ``gaitdyn`` command, one module each (see :mod:`gaitdyn.cli`)."""

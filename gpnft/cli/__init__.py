"""The ``gpnft`` command line: one typer app (:mod:`gpnft.cli.core`: one-line errors, Ctrl-C, progress)
with its commands in three modules: the pipeline, the studies, and what a scenario is. Importing
them registers their commands, in the order ``gpnft --help`` lists them."""

from __future__ import annotations

from . import pipeline_commands  # noqa: F401

# isort: split
from . import study_commands  # noqa: F401

# isort: split
from . import info_commands  # noqa: F401
from .core import INTERRUPTED, app, main, open_viewer

__all__ = ["INTERRUPTED", "app", "main", "open_viewer"]

"""Errors a user can cause, each rendered by the CLI as one line (no traceback)."""

from __future__ import annotations


def one_line(text: str) -> str:
    """``text`` with control characters (newlines, carriage returns, ...) written as escapes, so a
    message quoting user input stays on one line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


class GpnftError(Exception):
    """Base class: a problem the user can fix (bad file, bad field, incompatible model)."""


class ConfigError(GpnftError):
    """A scenario file (or an override) has a field that is missing or not allowed.

    The message always names the file, the field and what is allowed.
    """

    def __init__(self, source: str, field: str, message: str):
        self.source = source
        self.field = field
        super().__init__(f"{source}: field '{one_line(field)}': {message}")


class DataError(GpnftError):
    """A dataset or model file cannot be used (wrong format, scenario or layout)."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C, with a note on what was kept; the CLI prints the note as its one line (exit 130)."""


class ModelError(GpnftError):
    """An MJCF file has an element the controller cannot handle (message names file and element)."""

    def __init__(self, path: str, element: str, why: str):
        self.path = str(path)
        self.element = element
        super().__init__(f"{path}: {element}: {why}")


def describe_exception(exc: BaseException) -> str:
    """``Type: message`` on one line, for failures reported inside a study's results."""
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__

"""The shipped scenarios: found by name, listed with their descriptions, copied for editing.

The scenarios live in ``configs/`` at the repository root and ship inside the wheel as
``gpnft/configs/`` (pyproject's force-include, as ``models/`` is). :func:`scenarios_dir` finds the packaged folder
(installed) or the checkout's ``configs/`` (editable install, or run from the source tree); no
other code looks for ``configs/``.

A scenario reference is either a path to a YAML file (a file that exists always wins) or the name
of a shipped scenario: the file name without ``.yaml`` (``arm``, ``rendezvous``).
"""

from __future__ import annotations

import re
from pathlib import Path

import yaml

from ..errors import ConfigError, GpnftError

SUFFIX = ".yaml"
_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")
# the top-level ``extends:`` line of a scenario file: key, value, optional trailing comment
_EXTENDS_LINE = re.compile(r"^(extends:[ \t]*)([^#\n]*?)([ \t]*#.*)?$", re.MULTILINE)


def scenarios_dir() -> Path:
    """The folder of shipped scenarios: ``gpnft/configs`` if packaged, else the checkout's ``configs/``."""
    return shipped_dir("configs", "scenarios")


def shipped_dir(name: str, what: str) -> Path:
    """A folder shipped beside the package: ``gpnft/<name>`` in a wheel, ``<checkout>/<name>`` in a checkout."""
    package = Path(__file__).resolve().parents[1]
    for cand in (package / name, package.parent / name):
        if cand.is_dir():
            return cand
    raise GpnftError(f"no shipped {what} found (looked for {package / name} and {package.parent / name})")


def names() -> list[str]:
    """Names of the shipped scenarios, sorted."""
    return sorted(p.name.removesuffix(SUFFIX) for p in scenarios_dir().glob(f"*{SUFFIX}") if p.is_file())


def is_name(ref: str) -> bool:
    """Whether ``ref`` looks like a scenario name (no folder, no ``.yaml``) rather than a path."""
    return bool(_NAME.match(ref)) and not ref.endswith((".yaml", ".yml"))


def packaged(name: str) -> Path | None:
    """The shipped file of scenario ``name``, or None if there is no such scenario."""
    if not is_name(name):
        return None
    path = scenarios_dir() / f"{name}{SUFFIX}"
    return path if path.is_file() else None


def _known() -> str:
    return ", ".join(names()) or "none"


def resolve(ref: str | Path) -> Path:
    """A scenario file from a path (an existing file wins) or a shipped scenario's name."""
    path = Path(ref)
    if path.is_file():
        return path
    found = packaged(str(ref))
    if found is not None:
        return found
    what = "not a file" if path.exists() else "no such file"
    raise GpnftError(f"{ref}: {what}, and no shipped scenario of that name (scenarios: {_known()})")


def resolve_extends(config: Path, ref: str) -> Path:
    """The base of ``extends: ref`` in file ``config``: a file relative to ``config`` if it exists,
    else a shipped scenario's name."""
    beside = config.parent / ref
    if beside.is_file():
        return beside.resolve()
    found = packaged(ref)
    if found is not None:
        return found.resolve()
    raise ConfigError(
        str(config),
        "extends",
        f"{ref!r}: no such file beside this one, and no shipped scenario of that name (scenarios: {_known()})",
    )


def copy_text(name: str) -> str:
    """The text of shipped scenario ``name`` (comments kept), its ``extends:`` of a shipped file
    rewritten to the base's name, so that the copy resolves from any folder."""
    src = packaged(name)
    if src is None:
        raise GpnftError(f"{name}: no shipped scenario of that name (scenarios: {_known()})")
    text = src.read_text(encoding="utf-8")

    def rewrite(m: re.Match) -> str:
        ref = yaml.safe_load(m.group(2)) if m.group(2).strip() else None
        if not isinstance(ref, str):
            return m.group(0)
        base = resolve_extends(src, ref)
        stem = base.name.removesuffix(SUFFIX)
        if base.parent != scenarios_dir().resolve() or packaged(stem) is None:
            raise GpnftError(f"{src}: extends {ref!r}, which is not a shipped scenario; cannot copy it alone")
        return f"{m.group(1)}{stem}{m.group(3) or ''}"

    return _EXTENDS_LINE.sub(rewrite, text)


def models_dir() -> Path:
    """The folder with the MJCF models (``models/`` beside the package, or packaged)."""
    return shipped_dir("models", "MJCF models")

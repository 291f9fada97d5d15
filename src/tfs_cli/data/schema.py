"""Episode schema versions across files and datasets: their names, and the refusal to mix them.

A dataset, a merge or a training store holds episodes of one schema (data/episode.py `SCHEMAS`):
the task suites differ, so their episodes do not train or compare together.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from tfs_cli.data.episode import SCHEMA_VERSION, SCHEMAS, read_attrs
from tfs_cli.errors import TfsError, first_line


def schema_name(version: Any) -> str:
    """E.g. "2 (task suite v2)"."""
    known = isinstance(version, int) and version in SCHEMAS
    return f"{version} ({SCHEMAS[version] if known else 'unknown'})"


def schemas_text(counts: dict[Any, int]) -> str:
    """One schema's name, or each with its count of episodes when they mix."""
    if len(counts) == 1:
        return schema_name(next(iter(counts)))
    return ", ".join(f"{schema_name(v)} × {n}" for v, n in counts.items())


def file_schema(attrs: dict[str, Any]) -> Any:
    """An episode's schema version from its root attributes (files before versioning: 1)."""
    return attrs.get("schema_version", 1)


def source_schemas(files: list[Path]) -> set:
    """The schema versions of the episode files of one dataset (root attributes only)."""
    versions = set()
    for file in files:
        try:
            versions.add(file_schema(read_attrs(file)))
        except (OSError, KeyError, ValueError) as exc:
            raise TfsError(f"{file} cannot be read ({first_line(exc)}): run `tfs validate`") from None
    return versions


def one_schema(sources: dict[Path, set], action: str, alternative: str) -> Any:
    """The one schema version of every source's episodes; else a TfsError naming each source's schemas,
    e.g. action "share a training store", alternative "build one store per schema"."""
    versions = set().union(*sources.values())
    if len(versions) == 1:
        return versions.pop()
    held = ", ".join(f"{source} has " + " and ".join(f"schema {schema_name(v)}" for v in sorted(vs, key=str))
                     for source, vs in sources.items())
    old = ", ".join(str(s) for s, vs in sources.items() if vs != {SCHEMA_VERSION})
    raise TfsError(f"{held}: episodes of different schemas cannot {action}; re-collect {old} with this tfs "
                   f"(it writes schema {SCHEMA_VERSION}), or {alternative}")


def check_appendable(folder: Path, version: Any, fix: str) -> None:
    """A TfsError unless the dataset whose manifest records schema `version` may take new episodes (this tfs's)."""
    if version != SCHEMA_VERSION:
        raise TfsError(f"{folder} holds episodes of schema {schema_name(version)} and this tfs writes schema "
                       f"{schema_name(SCHEMA_VERSION)}: {fix}")

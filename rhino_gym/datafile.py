"""Shared helpers for the TOML data files (robots, workcells).

Every loader error names the file and the key, so a student who edits a data
file sees at once what is wrong and where.
"""
from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any


class DataFileError(ValueError):
    """A robot or workcell data file is missing, malformed or inconsistent."""

    def __init__(self, path: Path | str, key: str, message: str) -> None:
        self.path = str(path)
        self.key = key
        super().__init__(f"{path}: [{key}] {message}")


def read_toml(path: Path) -> dict[str, Any]:
    """Parse a TOML file, turning syntax errors into DataFileError."""
    try:
        with open(path, "rb") as handle:
            return tomllib.load(handle)
    except FileNotFoundError:
        raise DataFileError(path, "-", "file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise DataFileError(path, "-", f"not valid TOML: {exc}") from None


class Reader:
    """Typed access to a TOML table that reports the dotted key on error."""

    def __init__(self, path: Path, table: dict[str, Any], prefix: str = "") -> None:
        self.path = path
        self.table = table
        self.prefix = prefix

    def _key(self, key: str) -> str:
        return f"{self.prefix}.{key}" if self.prefix else key

    def error(self, key: str, message: str) -> DataFileError:
        return DataFileError(self.path, self._key(key), message)

    def raw(self, key: str) -> Any:
        if key not in self.table:
            raise self.error(key, "missing")
        return self.table[key]

    def sub(self, key: str) -> "Reader":
        value = self.raw(key)
        if not isinstance(value, dict):
            raise self.error(key, "must be a table")
        return Reader(self.path, value, self._key(key))

    def number(self, key: str, *, low: float | None = None, high: float | None = None,
               default: float | None = None) -> float:
        if default is not None and key not in self.table:
            return float(default)
        value = self.raw(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, f"must be a number, got {value!r}")
        if low is not None and value < low:
            raise self.error(key, f"must be >= {low}, got {value}")
        if high is not None and value > high:
            raise self.error(key, f"must be <= {high}, got {value}")
        return float(value)

    def string(self, key: str, default: str | None = None) -> str:
        if default is not None and key not in self.table:
            return default
        value = self.raw(key)
        if not isinstance(value, str):
            raise self.error(key, f"must be a string, got {value!r}")
        return value

    def numbers(self, key: str, length: int | None = None) -> list[float]:
        value = self.raw(key)
        if not isinstance(value, list) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value
        ):
            raise self.error(key, f"must be a list of numbers, got {value!r}")
        if length is not None and len(value) != length:
            raise self.error(key, f"must have {length} entries, got {len(value)}")
        return [float(v) for v in value]


def resolve(name_or_path: str | Path, folder: Path) -> Path:
    """A bare name means a file shipped in `folder`; anything else is a path."""
    candidate = Path(name_or_path)
    if candidate.suffix == ".toml" or candidate.parent != Path("."):
        return candidate
    return folder / f"{name_or_path}.toml"

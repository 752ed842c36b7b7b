"""Command-line options generated from the library's config dataclasses.

Each dataclass field becomes ``--field-name`` (``--field-name=value`` works too), with its
``metadata["help"]`` and default in ``--help``; fields of a nested dataclass become dotted
options (``--video.crf=28``). ``--config=FILE`` (JSON, YAML or TOML, keys as field names) sets
any field; flags given on the command line win over the file.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import tomllib
import types
import typing
from pathlib import Path
from typing import Any

import yaml

from tdex_data.errors import ConfigError

_MISSING = object()


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _parse_bool(text: str) -> bool:
    value = text.strip().lower()
    if value in ("1", "true", "yes", "on"):
        return True
    if value in ("0", "false", "no", "off"):
        return False
    raise argparse.ArgumentTypeError(f"expected true or false, got {text!r}")


def _base_type(hint: Any) -> Any:
    """``int | None`` -> ``int``; other hints unchanged."""
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        return args[0] if len(args) == 1 else str
    return hint


def _fields(cls: type, prefix: str = "") -> list[tuple[str, dataclasses.Field[Any], Any]]:
    """``(dotted name, field, type)`` of every leaf field, nested dataclasses flattened."""
    hints = typing.get_type_hints(cls)
    out = []
    for f in dataclasses.fields(cls):
        hint = _base_type(hints[f.name])
        name = prefix + f.name
        if dataclasses.is_dataclass(hint):
            out += _fields(hint, name + ".")  # type: ignore[arg-type]
        else:
            out.append((name, f, hint))
    return out


def _default(f: dataclasses.Field[Any]) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return _MISSING


def add_dataclass_arguments(parser: argparse.ArgumentParser, cls: type) -> None:
    """Add one option per field of ``cls`` (and ``--config``) to ``parser``."""
    parser.add_argument("--config", type=Path, default=None, help="JSON, YAML or TOML file setting any option below")
    for name, f, hint in _fields(cls):
        default = _default(f)
        help_text = f.metadata.get("help", "")
        required = default is _MISSING
        help_text += " (required)" if required else f" (default: {default})"
        kwargs: dict[str, Any] = {"dest": name, "default": argparse.SUPPRESS, "help": help_text}
        if hint is bool:
            kwargs.update(nargs="?", const=True, type=_parse_bool, metavar="BOOL")
        else:
            kwargs.update(type=Path if hint is Path else hint, metavar=name.split(".")[-1].upper())
        parser.add_argument(_flag(name), **kwargs)


def _read_config_file(path: Path) -> dict[str, Any]:
    try:
        text = path.read_text()
        if path.suffix == ".json":
            data = json.loads(text)
        elif path.suffix == ".toml":
            data = tomllib.loads(text)
        elif path.suffix in (".yaml", ".yml"):
            data = yaml.safe_load(text)
        else:
            raise ConfigError(f"{path}: config files must end in .json, .toml, .yaml or .yml")
    except (OSError, json.JSONDecodeError, tomllib.TOMLDecodeError, yaml.YAMLError) as exc:
        raise ConfigError(f"{path}: cannot read config file ({exc})") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: a config file must hold a mapping of option names to values")
    return data


def _flatten(data: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out = {}
    for key, value in data.items():
        name = prefix + str(key).replace("-", "_")
        if isinstance(value, dict):
            out.update(_flatten(value, name + "."))
        else:
            out[name] = value
    return out


def _coerce(name: str, value: Any, hint: Any) -> Any:
    """A config-file value as the option's type, converted as the command line converts it."""
    if value is None:
        return None
    try:
        if hint is bool:
            return value if isinstance(value, bool) else _parse_bool(str(value))
        if hint in (int, float) and isinstance(value, bool):
            raise ValueError("a boolean is not a number")
        return hint(value) if hint in (int, float, str, Path) else value
    except (ValueError, TypeError, argparse.ArgumentTypeError) as exc:
        raise ConfigError(f"option {_flag(name)}: cannot use {value!r} as {getattr(hint, '__name__', hint)}") from exc


def _build(cls: type, values: dict[str, Any], prefix: str = "") -> Any:
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for f in dataclasses.fields(cls):
        hint = _base_type(hints[f.name])
        name = prefix + f.name
        if dataclasses.is_dataclass(hint):
            kwargs[f.name] = _build(hint, values, name + ".")  # type: ignore[arg-type]
        elif name in values:
            kwargs[f.name] = _coerce(name, values[name], hint)
        elif _default(f) is _MISSING:
            raise ConfigError(f"missing required option {_flag(name)}")
    return cls(**kwargs)


def dataclass_from_args(cls: type, args: argparse.Namespace) -> Any:
    """Build ``cls`` from parsed arguments, a ``--config`` file under them."""
    known = {name for name, _, _ in _fields(cls)}
    values: dict[str, Any] = {}
    if getattr(args, "config", None) is not None:
        from_file = _flatten(_read_config_file(args.config))
        unknown = sorted(set(from_file) - known)
        if unknown:
            raise ConfigError(f"{args.config}: unknown options {', '.join(unknown)}")
        values.update(from_file)
    values.update({k: v for k, v in vars(args).items() if k in known})
    return _build(cls, values)

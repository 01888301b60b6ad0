"""Reading a case file: its TOML refused with one line where it cannot be read, validated into
a ``CaseConfig``; and the numeric leaves of a config by dotted path.
"""

import tomllib
from pathlib import Path
from typing import Annotated, get_args, get_origin

from pydantic import BaseModel

from ..errors import InputError
from .schema import CaseConfig
from .validate import validate


def read_toml(path) -> dict:
    """The TOML file at ``path`` as a dict; a file that is missing, a folder, not UTF-8 text,
    not TOML, or nested too deeply for the parser is refused with one line."""
    path = Path(path)
    if path.is_dir():
        raise InputError(str(path), "is a directory, not a config file")
    if not path.is_file():
        raise InputError(str(path), "no such config file")
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(str(path), f"not UTF-8 text (byte {exc.start}): a config is a TOML "
                                    "text file") from None
    except OSError as exc:
        raise InputError(str(path), f"cannot be read: {exc.strerror}") from None
    if "\x00" in text:
        raise InputError(str(path), "is a binary file, not a TOML config")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(str(path), f"not valid TOML ({exc})") from None
    except RecursionError:
        raise InputError(str(path), "nests too deeply to be a config") from None


def leaf_paths(cfg: BaseModel, prefix="", unset=False) -> dict:
    """All numeric leaves of a config as {dotted path: value}; with ``unset``, also the real
    fields left unset ({path: None}, e.g. a per-gear ``tip_diameter`` that inherits the shared
    one), which a value may still be given to."""
    out = {}
    for name, value in cfg:
        path = f"{prefix}{name}"
        if isinstance(value, BaseModel):
            out.update(leaf_paths(value, path + ".", unset))
        elif isinstance(value, int | float) and not isinstance(value, bool):
            out[path] = value
        elif value is None and unset and _takes_float(type(cfg).model_fields[name].annotation):
            out[path] = None
    return out


def _takes_float(annotation) -> bool:
    """``float``, ``float | None``, or either with constraints (``Annotated[float, ...]``)."""
    if get_origin(annotation) is Annotated:
        return _takes_float(get_args(annotation)[0])
    return annotation is float or any(_takes_float(a) for a in get_args(annotation))


def load_case(path) -> CaseConfig:
    """Read the model sections of a TOML file (study sections, if any, are left aside)."""
    data = read_toml(path)
    data = {k: v for k, v in data.items() if k not in ("fuzzy", "study")}
    return validate(CaseConfig, data)

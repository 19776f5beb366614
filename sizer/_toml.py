"""Reading a TOML input file: every failure an InputError naming the file (and the line)."""

from __future__ import annotations

import json
import re
import tomllib
from pathlib import Path

from .errors import InputError


def load_toml(path) -> dict:
    """Read a TOML file or raise InputError naming the file (and the line for bad syntax)."""
    path = Path(path)
    if path.is_dir():
        raise InputError(path, allowed="is a directory; expected a TOML file")
    try:
        text = path.read_bytes()
    except FileNotFoundError:
        raise InputError(path, allowed="no such file") from None
    except OSError as exc:
        raise InputError(path, allowed=f"cannot be read ({exc.strerror})") from None
    try:
        # "utf-8-sig": a byte-order mark, as some Windows editors write, is not an error
        content = text.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(path, allowed="is not UTF-8 text; expected a TOML file (save it as UTF-8)") from None
    try:
        return tomllib.loads(content)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(path, allowed=_toml_error(content, exc)) from None


def _toml_error(content: str, exc) -> str:
    """tomllib's message, with what it leaves out: the key written twice, or that the file
    is JSON (or another format) rather than TOML."""
    message = str(exc)
    stripped = content.lstrip()
    if stripped[:1] in "{[" and not re.match(r"\[\[?\s*[A-Za-z0-9_.\"' -]+\]\]?\s*(#.*)?$",
                                          stripped.splitlines()[0] if stripped else ""):
        try:
            json.loads(content)
        except ValueError:
            pass
        else:
            return ("is JSON, not TOML: write it as TOML (key = value lines under [table] headers, as in "
                    "architectures/*.toml and constraints/*.toml)")
    found = re.search(r"\(at line (\d+), column (\d+)\)", message)
    line_no = int(found.group(1)) if found else None
    line = content.splitlines()[line_no - 1].strip() if line_no and line_no <= len(content.splitlines()) else ""
    if message.startswith("Cannot overwrite a value") and "=" in line:
        key = line.split("=", 1)[0].strip()
        table = _table_at(content, line_no)
        dotted = f"{table}.{key}" if table else key
        return f"key {dotted} is given twice (line {line_no}); remove one of them"
    twice = re.match(r"Cannot declare \((.*)\) twice", message)
    if twice:
        name = ".".join(part.strip().strip("'\"") for part in twice.group(1).split(",") if part.strip())
        return f"table [{name}] is declared twice (line {line_no}); merge the two tables"
    return f"not valid TOML: {message}" + (f": {line[:60]}" if line else "")


def _table_at(content: str, line_no: int) -> str:
    """The [table] header in force at a line (for naming a duplicated key)."""
    table = ""
    for text in content.splitlines()[:line_no - 1]:
        header = re.match(r"\s*\[\[?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$", text)
        if header:
            table = header.group(1).replace('"', "").replace("'", "").replace(" ", "")
    return table

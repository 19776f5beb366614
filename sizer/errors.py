"""User-facing errors: one line naming the file, the key, the value and what is allowed."""

from __future__ import annotations


def _toml_repr(value) -> str:
    """A value as the user wrote it in TOML (true/false, "text", numbers), shortened if huge."""
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, str):
        text = '"' + value.replace('"', '\\"') + '"'
    else:
        text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


class InputError(Exception):
    """A mistake in a user's input file or command line (exit code 2)."""

    def __init__(self, source, key=None, value=None, allowed="", *, has_value=True):
        self.source = str(source)
        self.key = key
        self.value = value
        self.allowed = allowed
        self.has_value = has_value and key is not None
        super().__init__(self.message)

    @property
    def message(self) -> str:
        where = self.source
        if self.key is not None:
            where += f": {self.key}"
            if self.has_value:
                where += f" = {_toml_repr(self.value)}"
        return f"{where}: {self.allowed}" if self.allowed else where

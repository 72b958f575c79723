"""The project's exception types.

Every error caused by user input (a file, a parameter, a message) is a ``ConfigError``
or a ``ScanError``. Both subclass ``ValueError`` so callers that already catch
``ValueError`` keep working, and the CLI turns them into one line on stderr.
"""

from __future__ import annotations

from collections.abc import Mapping

__all__ = ["ConfigError", "ScanError", "WallfollowError"]


class WallfollowError(Exception):
    """Base class of every error this package raises on purpose."""


class ConfigError(WallfollowError, ValueError):
    """A file or mapping of settings is wrong.

    ``source`` names the file (or ``None`` for in-memory data), ``field`` the offending
    key as a dotted path (``"walls[2][0]"``, ``"kp_theta"``), and the message says what
    was expected. ``str(err)`` reads ``"<source>: <field>: <message>"``.
    """

    def __init__(self, message: str, *, source: str | None = None, field: str | None = None):
        self.source = source
        self.field = field
        self.message = message
        parts = [p for p in (source, field) if p]
        super().__init__(": ".join([*parts, message]))

    def renamed(self, names: Mapping[str, str]) -> ConfigError:
        """This error with its field spelled as the caller's edge spells it (a command
        line option, a constructor argument): a new error when ``names`` maps the field,
        else this one."""
        if self.field not in names:
            return self
        return ConfigError(self.message, source=self.source, field=names[self.field])


class ScanError(WallfollowError, ValueError):
    """A laser scan's metadata is inconsistent (``field`` names the offending field)."""

    def __init__(self, message: str, *, field: str | None = None):
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}" if field else message)

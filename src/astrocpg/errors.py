"""The project's one exception type, shared by every layer.

A leaf module (it imports nothing of astrocpg), so the chip, the controller and the
body can all raise it without importing each other. An error names the parameter
in library terms (``duration_s``, ``rate_hz``); the CLI maps those names to its flags.
"""

from __future__ import annotations

from typing import Any

_UNSET: Any = object()


class AstrocpgError(ValueError):
    """Bad input or an impossible request, described in one line.

    ``param`` and ``value`` (when given) name what was wrong; ``reason`` says why.
    ``str(err)`` is the whole message: ``"<who>: <param> = <value!r> <reason>"``.
    ``mentions``: other parameters the reason names (``"cannot be combined with
    processes"``), which the CLI shows as their flags too.
    """

    def __init__(self, message: str = "", *, param: str | None = None, value: Any = _UNSET,
                 reason: str | None = None, who: str | None = None, mentions: tuple[str, ...] = ()) -> None:
        self.param = param
        self.mentions = tuple(mentions)
        self.value = None if value is _UNSET else value
        self.has_value = value is not _UNSET
        self.reason = reason
        self.who = who
        super().__init__(message or self.render(param))

    def render(self, name: str | None, who: bool = True) -> str:
        """The message with the parameter called ``name`` (the CLI passes its flag)."""
        if self.reason is None:
            return self.args[0] if self.args else ""
        head = f"{self.who}: " if self.who and who else ""
        if name is None:
            return f"{head}{self.reason}"
        if self.has_value:
            return f"{head}{name} = {self.value!r} {self.reason}"
        return f"{head}{name} {self.reason}"

    def for_flags(self, flags: dict[str, str]) -> str:
        """The message with the library name replaced by its command-line flag."""
        if self.param is None or self.param not in flags:
            return str(self)
        if self.reason is not None:
            if not self.mentions:
                return self.render(flags[self.param], who=False)
            import re

            reason = self.reason
            for name in self.mentions:
                if name in flags:
                    reason = re.sub(rf"(?<![\w-]){re.escape(name)}(?![\w-])", flags[name], reason)
            named = AstrocpgError(param=self.param, value=self.value if self.has_value else _UNSET, reason=reason)
            return named.render(flags[self.param], who=False)
        text = str(self)
        for prefix in (f"{self.param} = ", f"{self.param} "):
            if text.startswith(prefix):
                return flags[self.param] + text[len(self.param):]
        return text


def param_error(param: str, value: Any, reason: str, who: str | None = None) -> AstrocpgError:
    """Shorthand: ``param_error("duration_s", -1, "must be positive")``."""
    return AstrocpgError(param=param, value=value, reason=reason, who=who)

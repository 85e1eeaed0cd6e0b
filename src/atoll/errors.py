"""User-facing errors: each carries one line for the terminal and an exit code."""


import re

_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


class AtollError(Exception):
    """An error the user can act on. The CLI prints `atoll: error: <message>` and exits."""

    exit_code = 1

    def __str__(self) -> str:
        # one line whatever the user typed: control characters (a newline in a path) as escapes
        return _CONTROL.sub(lambda m: repr(m.group())[1:-1], super().__str__())


class UsageError(AtollError):
    """Bad command-line or scene input."""

    exit_code = 2


class NoAdapterError(AtollError):
    """No usable GPU adapter (not even the software one)."""

    exit_code = 2


class DeviceLostError(AtollError):
    """The GPU device was lost (destroyed, driver reset, removed): Renderer.reset_device() makes a new one."""


class ShaderError(AtollError):
    """A WGSL file failed to load or compile; the message names pass, file and line."""

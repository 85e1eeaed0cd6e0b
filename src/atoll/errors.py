"""User-facing errors: each carries one line for the terminal and an exit code."""


class AtollError(Exception):
    """An error the user can act on. The CLI prints `atoll: error: <message>` and exits."""

    exit_code = 1


class UsageError(AtollError):
    """Bad command-line or scene input."""

    exit_code = 2


class NoAdapterError(AtollError):
    """No usable GPU adapter (not even the software one)."""

    exit_code = 2


class ShaderError(AtollError):
    """A WGSL file failed to load or compile; the message names pass, file and line."""

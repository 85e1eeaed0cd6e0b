"""Notes: facts the user should know that are not errors (an 8-bit heightmap's precision, a glTF
extension read approximately). Raised as warnings of class AtollNote, so Python code can filter
them as usual; the command line prints each once as `atoll: note: ...` (cli.main)."""

from __future__ import annotations

import warnings


class AtollNote(UserWarning):
    """Something worth knowing about the input, that did not stop the frame."""


def note(message: str) -> None:
    warnings.warn(AtollNote(message), stacklevel=2)


def print_notes_to_stderr() -> None:
    """Show AtollNotes as one line each on stderr, once per message (the CLI)."""
    import sys

    shown: set[str] = set()
    previous = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, AtollNote):
            text = str(message)
            if text not in shown:
                shown.add(text)
                print(f"atoll: note: {text}", file=sys.stderr, flush=True)
            return
        previous(message, category, filename, lineno, file, line)

    warnings.showwarning = show
    warnings.simplefilter("always", AtollNote)

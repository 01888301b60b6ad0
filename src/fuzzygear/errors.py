"""Errors that name what went wrong in terms a user can act on."""


class InputError(ValueError):
    """Invalid user input. ``str()`` is one line: ``field: what is allowed``.

    Parameters
    ----------
    field : str
        Dotted config path of the offending value (``geometry.pinion.teeth``).
    message : str
        What is wrong and what is allowed.
    """

    def __init__(self, field: str, message: str):
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}")

    def __reduce__(self):
        # rebuilt from both parts when it crosses a process (a pool's worker raised it)
        return type(self), (self.field, self.message)


class Interrupted(Exception):
    """A study stopped by the user (Ctrl-C) after committing what had finished. ``str()`` is
    the one line to print: how much is saved and how to resume."""


class ConvergenceError(RuntimeError):
    """A quasi-static position whose Newton iteration did not converge."""

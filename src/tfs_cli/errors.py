"""The one error type users see: a single line naming the problem and the fix."""


class TfsError(Exception):
    """A user-facing error; the CLI prints its message on one line and exits with code 2."""

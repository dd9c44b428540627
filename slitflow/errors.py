"""Errors a user can fix: printed as one line, exit code 2, no traceback."""


class UserError(Exception):
    """Bad input or a refused operation; the message says what to do."""

"""User-facing errors: the CLI prints their message on one line and exits with code 2."""


class MdrltError(Exception):
    """A problem with the user's input (file, name, argument); the message names it."""


class ContourError(MdrltError):
    """A contour file or definition is unusable."""

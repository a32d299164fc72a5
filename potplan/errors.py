"""The error base of the whole suite.

:class:`PotplanError` lives in the lowest layer so that every package (``potplan``,
``baselines``, ``benchmarks``) can derive its own errors from it without importing the
layers above; the ``benchmark`` CLI catches it and prints one line with exit code 2.
"""


class PotplanError(Exception):
    """Base of every error the CLI reports as a one-line message with exit code 2."""

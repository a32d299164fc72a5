"""``python -m benchmarks`` is the ``benchmark`` command."""

from benchmarks.cli.main import entry

entry()

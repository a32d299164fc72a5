"""The ``benchmark`` command: one module per subcommand (``run``, ``report``, ``list``,
``replay``, ``check``, ``show``, ``plan``), all sharing one argument style and
:mod:`._common`'s helpers; :mod:`.main` parses, dispatches and turns every
:class:`potplan.errors.PotplanError` into one line on stderr with exit code 2.

The only layer that prints.  May import every layer below it: :mod:`benchmarks.report`,
:mod:`benchmarks.harness`, :mod:`benchmarks.world`, :mod:`baselines`, :mod:`potplan`.
"""

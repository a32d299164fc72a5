"""A griffe extension: the docstrings' Sphinx roles as mkdocstrings cross-references.

The code's docstrings name other objects the way Sphinx does (``:class:`~a.b.C```,
``:func:`f```, ``:mod:`a.b```); this rewrites each as an autorefs link (``[C][a.b.C]``),
so the API pages link them and ``mkdocs build --strict`` fails on one that names nothing.
A bare name (``:class:`Motion```) resolves in the scope of the object whose docstring
holds it (mkdocstrings' scoped cross-references).
"""

from __future__ import annotations

import re

import griffe

ROLE = re.compile(r":(?:py:)?(class|func|mod|meth|data|attr|exc|obj):`(~?)([\w.]+)(\(\))?`")


def _link(match: re.Match) -> str:
    short, target, call = match.group(2), match.group(3), match.group(4) or ""
    title = target.rsplit(".", 1)[-1] if short else target
    return f"[`{title}{call}`][{target}]"


class SphinxRoles(griffe.Extension):
    def on_object(self, *, obj, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = ROLE.sub(_link, obj.docstring.value)

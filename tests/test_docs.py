"""The front door: the README's promises about itself, and its example run as written.

(The documentation site is built by ``mkdocs build --strict`` in ``.ci/run``: a broken
link, a page left out of the navigation or an API reference that does not resolve fails
CI there; mkdocs is not part of the test extra.)
"""

from __future__ import annotations

import math
import re
import subprocess
import sys

from support import REPO

README = (REPO / "README.md").read_text(encoding="utf-8")


def _blocks(text: str, lang: str = "") -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", text, re.S)


def test_the_readme_is_a_front_door():
    assert len(README.splitlines()) <= 150
    # exactly two Quickstart commands, the ones .ci/run runs
    quickstart = README.split("## Quickstart", 1)[1].split("\n## ", 1)[0]
    commands = [b.strip() for b in _blocks(quickstart)]
    assert len(commands) == 2
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8")
    assert commands[0] in ci
    assert commands[1].split(" && ", 1)[1].replace("'", "") in ci.replace("'", "")


def test_every_documentation_page_the_readme_names_exists():
    named = set(re.findall(r"`(docs/[\w-]+\.md)`", README))
    assert named and all((REPO / p).is_file() for p in named)
    nav = (REPO / "mkdocs.yml").read_text(encoding="utf-8")
    assert all(p.removeprefix("docs/") in nav for p in named)


def test_the_readmes_ompl_example_runs_as_written(tmp_path):
    (example,) = [b for b in _blocks(README, "python") if "PotentialAStar" in b]
    assert len(example.strip().splitlines()) <= 15
    out = subprocess.run([sys.executable, "-c", example], capture_output=True, text=True,
                         cwd=tmp_path, timeout=300)
    assert out.returncode == 0, out.stderr
    status, length = out.stdout.strip().splitlines()[-1].rsplit(" ", 1)
    # around the wall's top corners (4, 8) and (6, 8): the shortest path in the plane,
    # and at most the 8-direction grid's 1/cos(22.5 deg) longer
    shortest = 2 * math.hypot(3.0, 7.0) + 2.0
    assert status == "Exact solution"
    assert shortest - 1e-9 <= float(length) <= shortest / math.cos(math.pi / 8)


def test_every_module_has_its_api_page_entry():
    """Each module of the three packages is on an API page (docs/api/*.md), so the site
    documents it and its cross-references resolve (``mkdocs build --strict``); the
    private shim, the entry point and the perf scripts (run as scripts) are not."""
    import importlib
    import pkgutil
    import re

    pages = "".join(p.read_text(encoding="utf-8") for p in (REPO / "docs" / "api").glob("*.md"))
    listed = set(re.findall(r"^::: (\S+)", pages, re.M))
    missing = []
    for package in ("potplan", "baselines", "benchmarks"):
        root = importlib.import_module(package)
        for info in pkgutil.walk_packages(root.__path__, package + "."):
            name = info.name
            if name in listed or name in {"potplan._moved", "benchmarks.__main__"} \
                    or name.startswith("benchmarks.perf"):
                continue
            missing.append(name)
    assert missing == []

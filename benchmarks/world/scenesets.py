"""Find scene files and scene sets.

The scenes folder is, in order: ``$POTPLAN_SCENES``; ``./scenes`` in the current
directory; the ``scenes/`` folder of the source tree this package was installed from.
A scene set is a sub-folder; its scenes are its ``*.yaml`` files, one scene per line of
each ``*.scen`` MovingAI scenario file (limited to the buckets named in the set's
``buckets.txt`` if present), and one episode per eligible pedestrian of each ``*.txt``
pedestrian file (the ETH/UCY format, :mod:`benchmarks.world.pedestrians`).  A scene
argument on the command line is a file (a YAML scene, an OMPL.app ``.cfg`` problem), a
folder, a set name, ``FILE.scen#LINE`` for
one MovingAI scenario or ``FILE.txt#ID`` for one pedestrian's episode.
"""

from __future__ import annotations

import difflib
import functools
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import FieldProblem, SceneError, UnknownNameError
from .limits import scenes_root
from .loader import load_scene
from .scene import Scene


@dataclass(frozen=True)
class SceneSource:
    """Where one scene comes from: a YAML file, or one line of a .scen file."""

    path: Path
    line: int | None = None
    set_name: str = ""
    bucket: int | None = field(default=None, compare=False)  # a MovingAI scenario's

    @classmethod
    def from_id(cls, scene_id: str, set_name: str = "") -> SceneSource:
        """The source named by :attr:`id` (``FILE`` or ``FILE.scen#LINE``)."""
        path, _, line = scene_id.partition("#")
        return cls(Path(path), int(line) if line else None, set_name)

    @property
    def id(self) -> str:
        return f"{self.path}#{self.line}" if self.line is not None else str(self.path)

    @functools.cached_property
    def key(self) -> str:
        """The scene's name for seeds and run ids: its path relative to the scenes folder
        (``basic/wall.yaml``, ``movingai/x.map.scen#12``), so a checkout anywhere gives the
        same seeds; the resolved absolute path for a file outside the scenes folder.
        Worked out once per source (a sweep asks for it several times a run)."""
        return scene_key(self.id)

    def load(self) -> Scene:
        if self.line is None and is_cfg(self.path):
            from .omplapp import load_cfg

            return load_cfg(self.path)
        if self.line is None:
            return load_scene(self.path)
        if is_pedestrian_file(self.path):
            from .pedestrians import episode_scene

            return episode_scene(self.path, self.line)
        scene = _scenarios(str(self.path), self.path.stat().st_mtime_ns).get(self.line)
        if scene is None:
            raise SceneError(FieldProblem(str(self.path), f"line {self.line}",
                                          "no scenario on that line"))
        return scene


@functools.lru_cache(maxsize=4)
def _scenarios(path: str, mtime_ns: int) -> dict[int, Scene]:
    """Every scenario of a .scen file by line, its map read once (a corpus of thousands
    of lines loads in one pass, not one pass per line); keyed by the file's mtime."""
    from .movingai import scenes_from_scen

    del mtime_ns  # part of the cache key only
    return {int(s.path.rpartition("#")[2]): s for s in scenes_from_scen(path)}


def is_pedestrian_file(path) -> bool:
    """A ``.txt`` file other than a MovingAI set's ``buckets.txt``."""
    path = Path(path)
    return path.suffix == ".txt" and path.name != "buckets.txt"


def _pedestrian_files(folder: Path) -> list[Path]:
    return [p for p in sorted(folder.glob("*.txt")) if is_pedestrian_file(p)]


def pedestrian_sources(path: Path, set_name: str = "") -> list[SceneSource]:
    """One source per episode of a pedestrian file (bucket 0: ``--sample K`` draws K of
    each file's episodes)."""
    from .pedestrians import episodes

    return [SceneSource(path, ident, set_name, 0) for ident in episodes(path)[0]]


def is_cfg(path) -> bool:
    """An OMPL.app problem file (:mod:`benchmarks.world.omplapp`)."""
    return Path(path).suffix == ".cfg"


def set_names(root: Path | None = None) -> list[str]:
    root = root or scenes_root()
    if not root.is_dir():
        return []
    return sorted(p.name for p in root.iterdir()
                  if p.is_dir() and (any(p.glob("*.yaml")) or any(p.glob("*.scen"))
                                     or _pedestrian_files(p)))


def set_description(name: str, root: Path | None = None) -> str:
    """The first line of the set's README.md (what the set tests)."""
    readme = (root or scenes_root()) / name / "README.md"
    if readme.exists():
        for line in readme.read_text(encoding="utf-8").splitlines():
            line = line.strip().lstrip("#").strip()
            if line:
                return line
    return ""


def _buckets(folder: Path) -> set[int] | None:
    f = folder / "buckets.txt"
    if not f.exists():
        return None
    return {int(tok) for tok in f.read_text().split() if tok.strip().isdigit()}


def sources_in_folder(folder: Path, set_name: str = "") -> list[SceneSource]:
    out = [SceneSource(p, None, set_name) for p in sorted(folder.glob("*.yaml"))]
    out += [SceneSource(p, None, set_name) for p in sorted(folder.glob("*.cfg"))]
    buckets = _buckets(folder)
    for scen in sorted(folder.glob("*.scen")):
        from .movingai import read_scen

        for sc in read_scen(scen):
            if buckets is None or sc.bucket in buckets:
                out.append(SceneSource(scen, sc.line, set_name, sc.bucket))
    for txt in _pedestrian_files(folder):
        out += pedestrian_sources(txt, set_name)
    return out


def _holds_scene_files(folder: Path) -> bool:
    """Whether ``folder`` itself holds a file a sweep reads (not its sub-folders)."""
    return any(next(folder.glob(g), None) for g in ("*.yaml", "*.cfg", "*.scen")) or \
        bool(_pedestrian_files(folder))


def resolve(arg: str, root: Path | None = None) -> list[SceneSource]:
    """Scene sources named by one command-line argument.

    Raises
    ------
    UnknownNameError
        If the argument is no file, folder or set (with a did-you-mean), or a folder
        without scene files of its own.
    """
    root = root or scenes_root()
    path_part, _, line = arg.partition("#")
    p = Path(path_part)
    if line:
        if not p.is_file():
            raise UnknownNameError(f"{path_part}: no such scenario file")
        if is_pedestrian_file(p) and not line.isdigit():
            raise UnknownNameError(f"{arg}: the part after '#' must be a pedestrian id")
        if not line.isdigit():
            raise UnknownNameError(f"{arg}: the part after '#' must be a line number")
        return [SceneSource(p, int(line), p.parent.name)]
    if p.is_file() and p.suffix == ".scen":  # every scenario of one MovingAI file
        from .movingai import read_scen

        return [SceneSource(p, sc.line, p.parent.name, sc.bucket) for sc in read_scen(p)]
    if p.is_file() and is_pedestrian_file(p):  # every episode of one pedestrian file
        return pedestrian_sources(p, p.parent.name)
    if p.is_file():
        return [SceneSource(p, None, p.parent.name)]
    if p.is_dir() or (root / arg).is_dir():
        folder, name = (p, p.name) if p.is_dir() else (root / arg, arg)
        found = sources_in_folder(folder, name)
        if not found and not _holds_scene_files(folder):
            inner = sorted(d.name for d in folder.iterdir() if d.is_dir() and
                           _holds_scene_files(d))
            hint = f" (its sub-folders with scenes: {', '.join(inner[:5])})" if inner else ""
            raise UnknownNameError(f"{arg}: a folder without scene files (.yaml, .cfg, .scen "
                                   f"or pedestrian .txt); sub-folders are not searched: "
                                   f"name them{hint}")
        return found
    known = set_names(root)
    close = difflib.get_close_matches(arg, known, n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    raise UnknownNameError(f"{arg}: no such scene file, folder or set{hint}; "
                           f"sets: {', '.join(known) or 'none found in ' + str(root)}")


def iter_scene_files(paths: list[str]) -> Iterator[Path]:
    """Every file ``benchmark check`` should validate under the given paths."""
    for arg in paths:
        p = Path(arg)
        if p.is_dir():
            yield from sorted(p.rglob("*.yaml"))
            yield from sorted(p.rglob("*.cfg"))
            yield from sorted(p.rglob("*.scen"))
            yield from (f for f in sorted(p.rglob("*.txt")) if is_pedestrian_file(f))
        else:
            yield p


def scene_key(scene_id: str, root: Path | None = None) -> str:
    """:attr:`SceneSource.key` of a scene id."""
    path, sep, line = scene_id.partition("#")
    return _file_key(path, str(root or scenes_root())) + sep + line


@functools.lru_cache(maxsize=1024)
def _file_key(path: str, root: str) -> str:
    """The key of a scene file under ``root``: worked out once per file (the thousands of
    scenarios of one .scen file share it; resolving a path is a system call per part)."""
    p = Path(path).resolve()
    base = Path(root).resolve()
    return p.relative_to(base).as_posix() if base in p.parents else p.as_posix()


def select_scenarios(sources: list[SceneSource], buckets: frozenset[int] | None = None,
                     sample: int | None = None, seed: int = 0) -> list[SceneSource]:
    """MovingAI scenarios of the given ``buckets`` only, and of each map's bucket at most
    ``sample`` scenarios drawn without replacement from ``seed`` (each map and bucket
    its own stream, keyed by the scenario file's name, so adding a map changes no other's
    sample and the same corpus anywhere gives the same sample); kept in file order.
    Other sources pass unchanged."""
    import zlib

    import numpy as np

    out, groups = [], {}
    for src in sources:
        if src.line is None or src.bucket is None:
            out.append(src)
        elif buckets is None or src.bucket in buckets:
            groups.setdefault((src.path.name, src.bucket), []).append(src)
    for (key, bucket), group in sorted(groups.items()):
        if sample is not None and len(group) > sample:
            rng = np.random.default_rng([seed, zlib.crc32(key.encode()), bucket])
            keep = set(rng.choice(len(group), size=sample, replace=False).tolist())
            group = [g for k, g in enumerate(group) if k in keep]
        out += group
    return out

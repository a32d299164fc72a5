"""A results folder written elsewhere, read as untrusted input.

Results folders travel: ``reports/example`` ships with the repository, and people send
each other sweeps to ``benchmark report``, ``replay`` and ``arena``.  Reading one must not
run code it names, nor trust its values' types:

- :func:`read_meta`: ``meta.json`` parsed with a size limit, each field the suite uses
  checked for its type (a one-line error naming the file and field otherwise);
- :class:`PluginFile`: a plugin as a sweep records it, its path and the sha256 of its
  content (``meta.json["plugins"]``); :func:`plugins_of` reads them back.  Reading a
  folder never imports one: ``replay`` and a resumed ``run`` load only files the user
  names with ``--plugin``, and refuse one whose content is not a recorded plugin's
  unless told ``--plugin-changed-ok`` (:func:`check_plugins`);
- :func:`check_writable`: a sweep's folder is written to once before any run starts
  (a read-only mount is refused then, not after the first run);
- :func:`write_atomic`, :func:`fresh`: outputs written into a folder that may hold
  links planted by its sender replace those links instead of writing through them;
- :func:`sweep_identity`, :func:`check_resumable`: what a resumed sweep must share
  with the one stored in the folder (schema, configs, scene content, plugins).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from ..errors import UsageError

#: the largest ``meta.json`` read (a sweep of 10,000 scenes lists their ids and hashes)
META_LIMIT = 16 * 1024 * 1024


def _strings(v) -> bool:
    return type(v) is list and all(type(x) is str for x in v)


def _string_map(v) -> bool:
    return type(v) is dict and all(type(x) is str for x in v.values())


def _number_or_none(v) -> bool:
    return v is None or (type(v) in (int, float))


def _int_or_none(v) -> bool:
    return v is None or type(v) is int


def _scalars(v) -> bool:
    return type(v) is dict and all(x is None or type(x) in (str, int, float, bool)
                                   for x in v.values())


def _plugins(v) -> bool:
    return type(v) is list and all(
        type(x) is str or (type(x) is dict and type(x.get("path")) is str
                           and type(x.get("sha256")) is str) for x in v)


#: the fields of ``meta.json`` the suite reads, and what each must be
META_FIELDS = {
    "planners": (_strings, "a list of planner names"),
    "scene_ids": (_strings, "a list of scene ids"),
    "plugins": (_plugins, "a list of {path, sha256} objects"),
    "configs": (_string_map, "an object of planner -> config hash"),
    "scenes": (_string_map, "an object of scene key -> content hash"),
    "versions": (_string_map, "an object of package -> version"),
    "machine": (_scalars, "an object of plain values"),
    "seed": (_int_or_none, "a whole number"),
    "runs": (_int_or_none, "a whole number or null"),
    "schema_version": (_int_or_none, "a whole number"),
    "memory_limit_mb": (_number_or_none, "a number"),
    "time_limit_s": (_number_or_none, "a number"),
    "drive_time_limit_s": (_number_or_none, "a number"),
    "dynamic_time_limit_s": (_number_or_none, "a number"),
    "sim_time_limit_s": (_number_or_none, "a number"),
    **{k: (lambda v: v is None or type(v) is str, "a string")
       for k in ("preset", "perception", "command", "date", "suite_version", "git_commit",
                 "code_digest")},
}


def read_meta(folder) -> dict:
    """``folder/meta.json`` as a dict ({} when there is none).

    Raises
    ------
    UsageError
        For a file over :data:`META_LIMIT`, not JSON, not an object, or with a field of
        :data:`META_FIELDS` of the wrong type (the message names the file and field).
    """
    from ..errors import SceneError
    from ..world.limits import LoadLimits, read_text_limited

    path = Path(folder) / "meta.json"
    if not path.exists():
        return {}
    try:  # regular file, size limit, UTF-8: as a scene file is read
        text = read_text_limited(path, LoadLimits(max_file_bytes=META_LIMIT), "meta.json")
    except SceneError as e:
        raise UsageError(str(e)) from None
    try:
        meta = json.loads(text)
    except json.JSONDecodeError as e:
        raise UsageError(f"{path}: not JSON ({e.msg} at line {e.lineno})") from None
    except RecursionError:
        raise UsageError(f"{path}: nested too deeply") from None
    if type(meta) is not dict:
        raise UsageError(f"{path}: expected a JSON object")
    for name, (ok, what) in META_FIELDS.items():
        if name in meta and not ok(meta[name]):
            raise UsageError(f"{path}: {name}: expected {what}")
    return meta


@dataclass(frozen=True)
class PluginFile:
    """A plugin as a sweep records it: the path given and the sha256 of its content
    (empty for a folder written before hashes were recorded)."""

    path: str
    sha256: str

    @classmethod
    def read(cls, path) -> tuple[PluginFile, bytes]:
        """The record of the file at ``path`` and the bytes it hashed (what is imported).

        Raises
        ------
        UsageError
            When the file cannot be read.
        """
        try:
            data = Path(path).read_bytes()
        except OSError as e:
            raise UsageError(f"--plugin {path}: cannot read it ({e.strerror})") from None
        return cls(str(path), hashlib.sha256(data).hexdigest()), data

    def as_meta(self) -> dict:
        return {"path": self.path, "sha256": self.sha256}

    def __str__(self) -> str:
        return f"{self.path} (sha256 {self.sha256[:12]})" if self.sha256 else \
            f"{self.path} (no hash recorded)"


def plugins_of(meta: dict) -> list[PluginFile]:
    """The plugins a sweep's ``meta.json`` records (as checked by :func:`read_meta`)."""
    return [PluginFile(x, "") if type(x) is str else PluginFile(x["path"], x["sha256"])
            for x in meta.get("plugins", [])]


def check_plugins(given: list[tuple[PluginFile, bytes]], recorded: list[PluginFile],
                  changed_ok: bool, where: str) -> None:
    """Refuse a ``--plugin`` file whose content is no recorded plugin's (``where``: the
    folder's ``meta.json``), unless ``changed_ok``.

    Raises
    ------
    UsageError
        Naming the file, its hash and what the sweep recorded.
    """
    if changed_ok:
        return
    hashes = {p.sha256 for p in recorded if p.sha256}
    for plugin, _ in given:
        if plugin.sha256 in hashes:
            continue
        used = ", ".join(map(str, recorded)) or "none"
        raise UsageError(f"--plugin {plugin.path}: its content (sha256 {plugin.sha256[:12]}) is "
                         f"not that of a plugin the sweep of {where} used (recorded: {used}); "
                         "pass --plugin-changed-ok to load it anyway")


def write_atomic(path, text: str) -> None:
    """Write ``path`` whole or not at all, never through a link planted there: the text
    goes to a new temporary file beside it (created exclusively), which is then renamed
    over ``path`` (a symbolic link at ``path`` is replaced, its target left alone)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        mask = os.umask(0)
        os.umask(mask)
        os.fchmod(fd, 0o666 & ~mask)  # as open() would have made it
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_folder(folder, files) -> list[Path]:
    """Replace ``folder`` with one holding exactly ``files`` ((name, text) pairs): they
    are written into a new folder beside it (created exclusively, so no file can be a
    link planted there), which then takes ``folder``'s place (the old one, or a link
    planted in its place, moved aside and removed).  A reader sees the old set or the
    new one, never a file half written; a failure leaves the old folder as it was.  One
    rename for the set, not one a file: a sweep's 10,000 logs 2.1 -> 0.0 s of renames."""
    folder = Path(folder)
    new = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", dir=folder.parent))
    try:
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(new, 0o777 & ~mask)  # as mkdir would have made it
        paths = []
        for name, text in files:
            with open(new / name, "x", encoding="utf-8") as f:
                f.write(text)
            paths.append(folder / name)
        old = None
        if folder.is_symlink() or folder.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{folder.name}-old.", dir=folder.parent))
            os.replace(folder, old / folder.name)
        os.replace(new, folder)
    except BaseException:
        shutil.rmtree(new, ignore_errors=True)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)  # a moved link is removed, not followed
    return paths


def fresh(path) -> Path:
    """``path`` with whatever was there removed (a file a library will create anew, e.g.
    a table's temporary file: a link planted there is not written through)."""
    path = Path(path)
    with contextlib.suppress(FileNotFoundError):
        path.unlink()
    return path


def check_writable(folder: Path, option: str = "--out") -> None:
    """Write to ``folder`` once (a file created, synced and removed, and its store, if
    there is one, opened for appending) so that a read-only folder is refused before any
    run.

    Raises
    ------
    UsageError
        Naming the folder and the system's reason.
    """
    try:
        fd, probe = tempfile.mkstemp(prefix=".write-check-", dir=folder)
        try:
            os.write(fd, b"potplan\n")
            os.fsync(fd)
        finally:
            os.close(fd)
            with contextlib.suppress(OSError):
                os.unlink(probe)
        store = Path(folder) / "runs.jsonl"
        if store.is_symlink():
            raise UsageError(f"{store}: a symbolic link; a sweep appends only to a file of its "
                             "own folder")
        if store.exists():  # a file of its own may be read-only in a writable folder
            os.close(os.open(store, os.O_WRONLY | os.O_APPEND))
    except OSError as e:
        raise UsageError(f"{option} {folder}: the results folder is not writable "
                         f"({e.strerror}); nothing was run") from None


def sweep_identity(sources, planners) -> dict:
    """What a resumed sweep must share with the stored one: schema, configs, scenes."""
    from baselines import registry

    from .records import SCHEMA_VERSION

    hashes = content_hashes([scene for _, scene in sources])
    return {"schema_version": SCHEMA_VERSION,
            "configs": {n: registry.get(n).config_hash() for n in planners},
            "scenes": {src.key: h for (src, _), h in zip(sources, hashes)}}


def content_hashes(scenes: list, threads: int | None = None) -> list[str]:
    """:func:`~benchmarks.world.scene.content_hash` of each scene, in order, on up to
    ``threads`` threads (default: one per core).  A grid scene's hash is mostly sha256
    over its map's rows, which releases the GIL: a corpus's 10,000 scenarios of 256² to
    1024² maps hash in about half the time on two cores.  The first scene of each grid
    is hashed first, alone, so that its rows' text is built once, not once per thread."""
    from concurrent.futures import ThreadPoolExecutor

    from ..world.scene import content_hash

    out: list[str | None] = [None] * len(scenes)
    seen: set[int] = set()
    for i, scene in enumerate(scenes):
        if scene.grid is not None and id(scene.grid) not in seen:
            seen.add(id(scene.grid))
            out[i] = content_hash(scene)
    rest = [i for i, h in enumerate(out) if h is None]
    threads = threads or os.cpu_count() or 1
    if threads < 2 or len(rest) < 2 * threads:
        for i in rest:
            out[i] = content_hash(scenes[i])
        return out

    def hash_share(k: int) -> None:
        for i in rest[k::threads]:
            out[i] = content_hash(scenes[i])

    with ThreadPoolExecutor(threads) as pool:
        list(pool.map(hash_share, range(threads)))  # list(): a thread's error is raised
    return out


def check_resumable(out: Path, identity: dict, plugins: list | None = None,
                    changed_ok: bool = False) -> None:
    """Refuse to resume a folder written with another schema, config or scene content,
    or (``plugins``: the ``--plugin`` files read, unless ``changed_ok``) with a plugin
    whose content is not one the stored sweep recorded."""
    meta_path = out / "meta.json"
    store = out / "runs.jsonl"
    if not meta_path.exists() or not store.exists() or not store.stat().st_size:
        return
    try:
        old = read_meta(out)
    except UsageError as e:
        raise UsageError(f"{e}; use --fresh to start over") from None
    changed = []
    if old.get("schema_version", 1) != identity["schema_version"]:
        changed.append(f"schema version ({old.get('schema_version', 1)}, this suite writes "
                       f"{identity['schema_version']})")
    for kind, what in (("configs", "config of planner"), ("scenes", "content of scene")):
        before = old.get(kind, {})
        changed += [f"{what} {name}" for name, h in identity[kind].items()
                    if name in before and before[name] != h]
    if changed:
        more = f" and {len(changed) - 3} more" if len(changed) > 3 else ""
        raise UsageError(f"{out}: holds a sweep written with another {', '.join(changed[:3])}"
                         f"{more}; use --fresh to discard it, or another --out")
    recorded = plugins_of(old)
    if plugins and any(p.sha256 for p in recorded):  # folders of before hashes: no check
        check_plugins(plugins, recorded, changed_ok, str(meta_path))

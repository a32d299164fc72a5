"""Resource limits applied while reading scene, map and scenario files.

A leaf of :mod:`benchmarks.world`: the YAML loader and the MovingAI reader both use it,
so neither needs the other for its limits.
"""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass
from pathlib import Path

from ..errors import FieldProblem, SceneError


@dataclass(frozen=True)
class LoadLimits:
    """Resource limits applied while loading.

    max_file_bytes : a scene or .scen file larger than this is refused unread
        (default 64 MiB); a .map file may be as large as a map of ``max_grid_cells``
        cells with its line ends and header (:meth:`map_file_bytes`: an 8192 x 8192 map
        is 64 MiB and 8 KiB).
    max_grid_cells : a grid layer with more cells than this is refused before its
        rows are read (default 2**26, an 8192 x 8192 grid: about 1 GB for potplan's
        15-byte-per-cell working arrays).
    max_mesh_faces : a mesh with more triangles than this is refused after reading
        (default 1,000,000: OMPL.app's largest, the alpha puzzle's, has about 16,000).
    """

    max_file_bytes: int = 64 * 1024 * 1024
    max_grid_cells: int = 2**26
    max_mesh_faces: int = 1_000_000

    @property
    def map_file_bytes(self) -> int:
        """The largest .map file read: ``max_grid_cells`` cells plus 1 MiB of line ends
        and header, or ``max_file_bytes`` if that is more."""
        return max(self.max_file_bytes, self.max_grid_cells + (1 << 20))


DEFAULT_LIMITS = LoadLimits()


def read_text_limited(path: Path, limits: LoadLimits, what: str = "file",
                      max_bytes: int | None = None) -> str:
    """Read a text file, refusing one over the size limit (``max_bytes``, by default
    ``limits.max_file_bytes``) before reading it, and anything but a regular file (a
    scene named by someone else's results may point at ``/dev/zero``)."""
    limit = limits.max_file_bytes if max_bytes is None else max_bytes
    p = str(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise SceneError(FieldProblem(p, "", f"{what} not found")) from None
    except OSError as e:
        raise SceneError(FieldProblem(p, "", f"cannot read: {e.strerror}")) from None
    if not stat.S_ISREG(st.st_mode):  # a device or pipe has no size and may never end
        raise SceneError(FieldProblem(p, "", "not a regular file"))
    if st.st_size > limit:
        raise SceneError(FieldProblem(p, "", f"{st.st_size:,} bytes is over the limit of "
                                        f"{limit:,} bytes"))
    try:
        with open(path, "rb") as f:  # its measured size, and a byte to see it grow (a
            # read of the limit's size allocates the limit: 64 MiB in a run's child, which
            # met its memory limit at once)
            data = f.read(st.st_size + 1)
        if len(data) > st.st_size:
            raise SceneError(FieldProblem(p, "", "changed while it was read"))
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise SceneError(FieldProblem(p, "", "not a UTF-8 text file")) from None
    except OSError as e:
        raise SceneError(FieldProblem(p, "", f"cannot read: {e.strerror}")) from None


def scenes_root() -> Path:
    """The scenes folder: ``$POTPLAN_SCENES``; else ``./scenes`` in the current directory
    (if it holds a README.md); else the ``scenes/`` folder of the source tree."""
    env = os.environ.get("POTPLAN_SCENES")
    if env:
        return Path(env)
    cwd = Path.cwd() / "scenes"
    if (cwd / "README.md").exists():
        return cwd
    return Path(__file__).resolve().parent.parent.parent / "scenes"


def map_allowed(base: Path, reference: str) -> bool:
    """May a scene in folder ``base`` read the map file ``reference``?  Only inside the
    scene's own folder tree or the scenes folder (no ``../../etc/passwd``)."""
    target = (Path(base) / reference).resolve()
    roots = (Path(base).resolve(), scenes_root().resolve())
    return any(target == r or r in target.parents for r in roots)

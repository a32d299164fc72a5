"""How the report's figures tell planners apart, and how they are encoded.

A plot with twenty lines in twenty colours has pairs no reader tells apart, so figures
that draw one line per planner are small multiples: one panel per planner group
(:func:`planner_groups`: the paper's planner and its variants; OMPL's planners; OMPL's
planners with the simplifier; the sensor-based boundary followers (hit-and-leave, wall
following, edge detection); the histogram, potential-field and local planners; anything
else), and
within a panel every planner has its own colour from :data:`PALETTE` (eight colours
chosen to stay distinct, also for the common colour-vision deficiencies: Okabe & Ito's
set with its yellow replaced by olive).  A group of more than eight cycles the line
style as well, so no two planners of one panel share colour and style
(:func:`panel_styles`).

Charts are SVG (crisp at any zoom, small for lines and bars); drawings with a raster
under them (scene thumbnails over the potential field) are palette PNGs at
:data:`PNG_DPI`.
"""

from __future__ import annotations

import base64
import io
from dataclasses import dataclass

import matplotlib

PALETTE = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000",
           "#999933"]
LINESTYLES = ["-", "--", ":", "-."]
PNG_DPI = 150

#: group titles, in the order panels are drawn
GROUPS = ("the paper's planner and its variants", "OMPL's sampling planners",
          "OMPL's planners + path simplifier", "boundary followers (bug, wall, edge)",
          "histogram, potential-field and local planners", "other planners")
#: the roles of the boundary followers
_FOLLOWERS = {"hit-and-leave", "wall-following", "edge-detection"}


@dataclass(frozen=True)
class Style:
    color: str
    linestyle: str

    @property
    def kw(self) -> dict:
        return {"color": self.color, "linestyle": self.linestyle}


def group_of(planner: str, kind: str, tags) -> str:
    """The panel a planner is drawn in, from its kind and tags (and, for OMPL's
    planners, whether its registration runs the simplifier)."""
    tags = set(tags or ())
    if "paper" in tags or "paper-variant" in tags or kind == "grid":
        return GROUPS[0]
    if kind == "sampling":
        return GROUPS[2] if _simplifies(planner) else GROUPS[1]
    if kind in ("reactive", "local"):
        return GROUPS[3] if tags & _FOLLOWERS else GROUPS[4]
    return GROUPS[5]


def _simplifies(planner: str) -> bool:
    from baselines import registry

    try:
        return registry.get(planner).simplify
    except registry.RegistryError:
        return False


def planner_groups(order: list[str], records) -> list[tuple[str, list[str]]]:
    """(group title, its planners in ``order``) for the groups that have planners."""
    info = {}
    for r in records:
        info.setdefault(r.planner, (r.kind, r.tags))
    members: dict[str, list[str]] = {g: [] for g in GROUPS}
    for p in order:
        kind, tags = info.get(p, ("", ()))
        members[group_of(p, kind, tags)].append(p)
    return [(g, ps) for g, ps in members.items() if ps]


def panel_styles(planners: list[str]) -> dict[str, Style]:
    """A distinct (colour, line style) for each planner of one panel, in order."""
    n = len(PALETTE)
    return {p: Style(PALETTE[k % n], LINESTYLES[(k // n) % len(LINESTYLES)])
            for k, p in enumerate(planners)}


def png_uri(fig, dpi: int = PNG_DPI, colors: int = 256) -> str:
    """The figure as PNG, cropped to its drawn contents as ``bbox_inches="tight"`` would
    (pad ``savefig.pad_inches``), reduced to a palette of ``colors`` by an octree (lines
    keep their exact colours; a smooth field under them becomes bands) and about a
    seventh of the size."""
    from PIL import Image

    img = _tight_render(fig, dpi)
    if img is None:  # drawn outside the figure: let matplotlib grow the canvas
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
        img = Image.open(io.BytesIO(buf.getvalue()))
    out = io.BytesIO()
    img.convert("RGB").quantize(colors=colors, method=Image.Quantize.FASTOCTREE,
                                dither=Image.Dither.NONE).save(out, format="PNG", optimize=True)
    return "data:image/png;base64," + base64.b64encode(out.getvalue()).decode()


def _tight_render(fig, dpi: int):
    """The figure drawn once at ``dpi`` and cropped to its tight box, or None when some
    artist lies outside the figure.  ``savefig(bbox_inches="tight")`` draws a figure
    twice (once to find the box) and encodes a PNG we would decode again: a third of a
    scene thumbnail's time."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    canvas = FigureCanvasAgg(fig)
    fig.set_dpi(dpi)
    canvas.draw()
    box = fig.get_tightbbox(canvas.get_renderer()).padded(
        matplotlib.rcParams["savefig.pad_inches"])
    width, height = fig.get_size_inches()
    if box.x0 < 0 or box.y0 < 0 or box.x1 > width or box.y1 > height:
        return None
    img = Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba(),
                           "raw", "RGBA", 0, 1)
    return img.crop((round(box.x0 * dpi), round((height - box.y1) * dpi),
                     round(box.x1 * dpi), round((height - box.y0) * dpi)))


def svg_uri(fig) -> str:
    """The figure as SVG with its text kept as text (small, selectable)."""
    buf = io.BytesIO()
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "potplan"}):
        fig.savefig(buf, format="svg", bbox_inches="tight", metadata={"Date": None})
    return "data:image/svg+xml;base64," + base64.b64encode(buf.getvalue()).decode()

"""``benchmark show SCENE -o out.png``: draw a scene."""

from __future__ import annotations

from ._common import load_one, output_path


def add_parser(sub, name: str) -> None:
    p = sub.add_parser(name, help="draw a scene to a PNG",
                       description="Draw a scene: obstacles (grey), C-space obstacles for the "
                                   "robot's reference point (dashed blue), the robot at start "
                                   "(green) and goal (red), moving obstacles (orange) with their "
                                   "trajectories (dotted). 3D scenes are drawn from above.")
    p.add_argument("scene", help="scene file, or FILE.scen#LINE")
    p.add_argument("-o", "--output", default="scene.png", help="PNG to write (default scene.png)")
    p.add_argument("-t", "--time", type=float, default=0.0,
                   help="time at which to draw moving obstacles (default 0)")


def run(args) -> int:
    from ..world.draw import draw_scene, new_figure, save_figure  # matplotlib: only to draw

    out = output_path(args.output)
    scene = load_one(args.scene)
    fig, ax = new_figure(scene)
    draw_scene(ax, scene, t=args.time)
    save_figure(fig, out)
    print(f"wrote {out}")
    return 0

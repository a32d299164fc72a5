"""Pedestrians that react: the Social Force model, stepped with the execution loop.

The model (Helbing & Molnár, "Social force model for pedestrian dynamics", Phys. Rev. E
51, 1995), with the pedestrian interaction of the extended model of Moussaïd, Helbing,
Garnier, Johansson, Combe & Theraulaz, "Experimental study of the behavioural mechanisms
underlying self-organization in human crowds", Proc. R. Soc. B 276, 2009, and the group
coherence of Moussaïd, Perozo, Garnier, Helbing & Theraulaz, "The walking behaviour of
pedestrian social groups and its impact on crowd dynamics", PLoS ONE 5(4), 2010.  Each
agent ``i`` with position ``x``, velocity ``v``, preferred speed ``v0`` and goal:

- **driving** (H&M eq. 2): ``(v0 e - v) / tau`` toward its goal (``e``), ``tau`` 0.5 s;
- **other pedestrians and the robot** (Moussaïd 2009 eqs. 3-5): with ``e_ij`` the unit
  vector from ``i`` to ``j``, ``D = lambda (v_i - v_j) + e_ij``, ``t = D / |D|``,
  ``n`` the left normal of ``t``, ``theta`` the signed angle from ``t`` to ``e_ij`` (the
  paper says "the angle between"; this sign turns a pedestrian away from the side the
  other is on) and
  ``B = gamma |D|``: ``f = -A exp(-d/B) [exp(-(n' B theta)^2) t + sign(theta)
  exp(-(n B theta)^2) n]`` with the paper's fitted A = 4.5, lambda = 2.0, gamma = 0.35,
  n = 2, n' = 3 (``d`` the distance between centres);
- **walls** (H&M eq. 7): ``U0 / R exp(-d_W / R)`` away from the nearest point of every
  static obstacle's edge, U0 = 10 m²/s², R = 0.2 m (``d_W`` from the agent's edge); the
  workspace boundary is no wall for them (it bounds the robot; pedestrians walk out of
  the scene at their goals);
- **groups** (Moussaïd 2010, attraction term): ``q alpha U`` toward the group's centre
  when farther than ``(N - 1) / 2`` m from it, alpha = 3.0 (as in the ``pysocialforce``
  implementation; the paper fits no single value).

Integration is semi-implicit Euler at the control period: ``v += f dt``, capped at
1.3 ``v0`` (H&M), then ``x += v dt``, so an agent moves in a straight line at constant
speed within each cycle: the motion the certifier checks is the motion simulated.  An
agent within 0.3 m of its goal has arrived and leaves the scene (it exerts no force and
nothing collides with it from then on), as a pedestrian reaching an exit does.  An agent
that ``follows`` the robot takes the robot's current position as its goal every cycle
and never arrives.

Ours: the model is implemented here rather than through ``pysocialforce`` (PyPI 1.1.2):
importing it sets the root logger to DEBUG (every numba compilation is then logged to
the terminal), its ``step_width`` setting is not read from its config, and an agent
whose initial velocity is zero never moves (its speed cap is 1.3 times the initial
speed).  The forces above are the papers'; the group and wall constants are stated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SocialForceParams:
    """The model's constants (see the module docstring for their sources)."""

    tau_s: float = 0.5
    a: float = 4.5
    lambda_: float = 2.0
    gamma: float = 0.35
    n: float = 2.0
    n_prime: float = 3.0
    wall_u0: float = 10.0
    wall_r: float = 0.2
    group_alpha: float = 3.0
    speed_factor: float = 1.3
    goal_radius_m: float = 0.3


DEFAULT_PARAMS = SocialForceParams()


def segments_of(polygons) -> np.ndarray:
    """Every edge of ``polygons`` as rows (ax, ay, bx, by)."""
    rows = []
    for poly in polygons:
        p = np.asarray(poly, dtype=float)[:, :2]
        rows += [(*a, *b) for a, b in zip(p, np.roll(p, -1, axis=0))]
    return np.asarray(rows, dtype=float).reshape(-1, 4)


class SocialForceCrowd:
    """The agents' state, stepped one control period at a time (see the module docstring).

    positions, velocities : (N, 2); goals : (N, 2); speeds : preferred speeds (N,);
    radii : (N,); groups : a group id per agent (-1: alone); follows : whether each agent
    walks toward the robot; walls : static edges (:func:`segments_of`).
    """

    def __init__(self, positions, goals, speeds, radii, groups, follows, walls,
                 params: SocialForceParams = DEFAULT_PARAMS):
        self.x = np.asarray(positions, dtype=float).reshape(-1, 2).copy()
        self.goal = np.asarray(goals, dtype=float).reshape(-1, 2).copy()
        self.v0 = np.asarray(speeds, dtype=float).copy()
        self.radius = np.asarray(radii, dtype=float).copy()
        self.group = np.asarray(groups, dtype=int).copy()
        self.follows = np.asarray(follows, dtype=bool).copy()
        self.walls = np.asarray(walls, dtype=float).reshape(-1, 4)
        self.p = params
        self.v = np.zeros_like(self.x)
        self.gone = np.zeros(len(self.x), dtype=bool)  # arrived and left

    def __len__(self) -> int:
        return len(self.x)

    def step(self, dt: float, robot_xy=None, robot_v=None):
        """Advance every agent by ``dt``, reacting to each other, the walls and (when
        given) the robot at ``robot_xy`` moving at ``robot_v``."""
        if not len(self.x):
            return
        if robot_xy is not None:
            self.goal[self.follows] = np.asarray(robot_xy, dtype=float)[:2]
        self.gone |= self.arrived()
        here = ~self.gone
        f = self.driving() + self.walls_force()
        f += self.interaction(self.x[here], self.v[here])
        if robot_xy is not None:
            rv = np.zeros(2) if robot_v is None else np.asarray(robot_v, dtype=float)[:2]
            f += self.interaction(np.asarray(robot_xy, dtype=float)[None, :2], rv[None])
        f += self.group_force()
        v = self.v + f * dt
        cap = self.p.speed_factor * self.v0
        speed = np.linalg.norm(v, axis=1)
        over = speed > cap
        v[over] *= (cap[over] / speed[over])[:, None]
        v[self.gone] = 0.0
        self.v = v
        self.x = self.x + v * dt

    def arrived(self) -> np.ndarray:
        return (np.linalg.norm(self.goal - self.x, axis=1) <= self.p.goal_radius_m) & \
            ~self.follows

    def driving(self) -> np.ndarray:
        to_goal = self.goal - self.x
        d = np.linalg.norm(to_goal, axis=1, keepdims=True)
        e = np.divide(to_goal, d, out=np.zeros_like(to_goal), where=d > 1e-9)
        f = (self.v0[:, None] * e - self.v) / self.p.tau_s
        f[self.gone] = 0.0
        return f

    def interaction(self, others_x, others_v) -> np.ndarray:
        """Moussaïd et al. (2009): the force on every agent from each row of ``others``
        (the agents themselves, or the robot); a pair at one point exerts none."""
        p = self.p
        diff = others_x[None, :, :] - self.x[:, None, :]  # i -> j
        dist = np.linalg.norm(diff, axis=2)
        ok = dist > 1e-9
        e = np.divide(diff, dist[..., None], out=np.zeros_like(diff), where=ok[..., None])
        big_d = p.lambda_ * (self.v[:, None, :] - others_v[None, :, :]) + e
        length = np.linalg.norm(big_d, axis=2)
        ok &= length > 1e-9
        t = np.divide(big_d, length[..., None], out=np.zeros_like(big_d),
                      where=ok[..., None])
        normal = np.stack([-t[..., 1], t[..., 0]], axis=2)  # left of t
        # the signed angle from t to e: j to the right of t (theta < 0) pushes i left
        theta = np.arctan2(t[..., 0] * e[..., 1] - t[..., 1] * e[..., 0],
                           (e * t).sum(axis=2))
        b = p.gamma * length
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            base = np.where(ok, np.exp(-dist / np.where(ok, b, 1.0)), 0.0)
            along = base * np.exp(-(p.n_prime * b * theta) ** 2)
            side = base * np.sign(theta) * np.exp(-(p.n * b * theta) ** 2)
        f = -p.a * (along[..., None] * t + side[..., None] * normal)
        return f.sum(axis=1)

    def walls_force(self) -> np.ndarray:
        """Helbing & Molnár (1995): repulsion from the nearest point of each wall edge."""
        if not len(self.walls):
            return np.zeros_like(self.x)
        a, b = self.walls[:, :2], self.walls[:, 2:]
        ab = b - a
        len2 = np.maximum((ab * ab).sum(axis=1), 1e-12)
        s = np.clip(((self.x[:, None, :] - a[None]) * ab[None]).sum(axis=2) / len2, 0, 1)
        near = a[None] + s[..., None] * ab[None]
        away = self.x[:, None, :] - near
        d = np.linalg.norm(away, axis=2)
        unit = np.divide(away, d[..., None], out=np.zeros_like(away),
                         where=d[..., None] > 1e-9)
        gap = np.maximum(d - self.radius[:, None], 0.0)
        mag = self.p.wall_u0 / self.p.wall_r * np.exp(-gap / self.p.wall_r)
        return (mag[..., None] * unit).sum(axis=1)

    def group_force(self) -> np.ndarray:
        """Moussaïd et al. (2010): attraction toward the group's centre beyond
        ``(N - 1) / 2`` m of it."""
        f = np.zeros_like(self.x)
        for g in set(self.group[self.group >= 0].tolist()):
            members = np.flatnonzero(self.group == g)
            if len(members) < 2:
                continue
            centre = self.x[members].mean(axis=0)
            to_c = centre - self.x[members]
            d = np.linalg.norm(to_c, axis=1)
            far = d > (len(members) - 1) / 2
            unit = np.divide(to_c, d[:, None], out=np.zeros_like(to_c),
                             where=d[:, None] > 1e-9)
            f[members[far]] += self.p.group_alpha * unit[far]
        return f


def speed_cap(v0: float, params: SocialForceParams = DEFAULT_PARAMS) -> float:
    """The fastest an agent of preferred speed ``v0`` walks (m/s)."""
    return params.speed_factor * v0 if math.isfinite(v0) else math.inf

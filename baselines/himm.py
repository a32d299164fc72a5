"""HIMM histogram grid with VFH steering (default) or VFF forces (option).

J. Borenstein and Y. Koren, "Histogramic in-motion mapping for mobile robot obstacle
avoidance", IEEE Trans. Robotics and Automation 7(4), 1991 (HIMM);
J. Borenstein and Y. Koren, "The vector field histogram - fast obstacle avoidance for
mobile robots", IEEE Trans. Robotics and Automation 7(3), 1991 (VFH);
J. Borenstein and Y. Koren, "Real-time obstacle avoidance for fast mobile robots",
IEEE Trans. Systems, Man, and Cybernetics 19(5), 1989 (VFF).

HIMM (paper 6.1.3): a Cartesian histogram grid of certainty values (CV) 0..15, updated
at every control step while the robot moves (the readings of one scan are applied
together: the decrements of all beams, then the increments). For each sensor reading
only the one cell on the beam's acoustic axis at the measured range is incremented (I+ =
3), and the cells on the axis between the sensor and that cell are decremented (I- = 1);
the incremented cell then goes through the growth-rate operator (GRO), a 3x3 mask with 1
at the centre and 0.5 around it: its CV becomes ``min(15, sum(mask * CV))``, so cells
next to other occupied cells grow faster. A reading with no echo decrements the whole
axis up to the maximum range (our choice for the empty beam).

VFH: the cells of an active window (33 x 33 cells) around the robot contribute
``m = c^2 (a - b d)`` (``a - b d_max = 0``) to the polar sector (alpha = 5 degrees, 72
sectors) they lie in; the polar histogram is smoothed over ``l = 5`` sectors on each
side; sectors under the threshold form valleys; the valley nearest the target sector is
chosen, steering at ``(k_n + k_f) / 2`` with ``k_f`` at most ``s_max = 18`` sectors from
the near border ``k_n`` (straight at the target when it lies well inside a wide valley);
the speed is reduced as ``V' = V_max (1 - min(h_c, h_m) / h_m)``, ``h_c`` the smoothed
density ahead.  Our additions: cells farther away than the goal do not count, so a
wall behind the goal does not block the way to it; the heading turns at most
``max_turn_deg`` per step (a turn-rate limit).  Parameter values are Borenstein &
Koren's (cell 10 cm, window 33, alpha 5 degrees, l 5, s_max 18, I+ 3, I- 1, CV max 15);
the threshold and ``h_m`` were tuned by hand in the VFH paper, and the defaults here
were tuned on the ``basic`` and ``cluttered`` scenes.

VFF (option): repulsive forces ``F_cr C / d^2`` from every window cell toward the robot
plus an attractive force ``F_ct`` toward the target; the robot steers along the sum.

Both detect being trapped: no progress toward the goal for ``trap_window`` steps ends
the run with a failure (VFH's known behaviour in U-shaped traps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .reactive import (
    Act,
    Controller,
    ControllerFailure,
    DriveConfig,
    ProgressMonitor,
    ReactivePlanner,
    angle_to,
)

CV_MAX = 15
I_PLUS = 3
I_MINUS = 1
GRO_MASK = np.array([[0.5, 0.5, 0.5], [0.5, 1.0, 0.5], [0.5, 0.5, 0.5]])


@dataclass(frozen=True)
class HimmConfig(DriveConfig):
    """HIMM/VFH parameters (plus :class:`~baselines.reactive.DriveConfig`).

    steering : "vfh" (default) or "vff".
    cell_size : histogram grid cell (m); Borenstein & Koren: 0.1.
    window : active window side in cells (odd); B&K: 33.
    alpha_deg : sector width; B&K: 5 (72 sectors).
    smoothing : l, sectors averaged on each side; B&K: 5.
    s_max : sectors spanned by a wide valley's steering; B&K: 18.
    threshold : VFH valley threshold on the smoothed density (tuned here).
    h_m : density at which the speed is reduced to ``min_speed_fraction`` (tuned here).
    min_speed_fraction : lowest step as a fraction of ``step``.
    f_cr, f_ct : VFF repulsive and attractive force constants.
    trap_window : steps without progress toward the goal before declaring a trap.
    max_turn_deg : largest heading change per step (the robot's turn-rate limit; B&K's
        robot turns at a bounded rate, which damps VFH's steering).
    """

    steering: str = "vfh"
    cell_size: float = 0.1
    window: int = 33
    alpha_deg: float = 5.0
    smoothing: int = 5
    s_max: int = 18
    threshold: float = 1200.0
    h_m: float = 6000.0
    min_speed_fraction: float = 0.3
    f_cr: float = 1.0
    f_ct: float = 600.0
    trap_window: int = 400
    max_turn_deg: float = 30.0

    def __post_init__(self):
        super().__post_init__()
        if not 0 < self.max_turn_deg <= 180:
            raise ValueError("max_turn_deg must be in (0, 180]")
        if self.steering not in ("vfh", "vff"):
            raise ValueError(f"steering must be vfh or vff, got {self.steering!r}")
        if self.window < 3 or self.window % 2 == 0:
            raise ValueError("window must be an odd number of cells >= 3")
        if not 0 < self.alpha_deg <= 90 or 360 % self.alpha_deg:
            raise ValueError("alpha_deg must divide 360")
        if not self.cell_size > 0:
            raise ValueError("cell_size must be > 0")


class HistogramGrid:
    """The HIMM certainty grid over a rectangle (row = x index, col = y index)."""

    def __init__(self, lo, hi, cell: float):
        self.lo = np.asarray(lo[:2], dtype=float)
        self.cell = cell
        self.shape = tuple(int(math.ceil((h - lo_) / cell)) + 1
                           for lo_, h in zip(lo[:2], hi[:2]))
        self.cv = np.zeros(self.shape, dtype=np.int16)
        self.updates = 0

    def index(self, p) -> tuple[int, int] | None:
        i = int(math.floor((p[0] - self.lo[0]) / self.cell))
        j = int(math.floor((p[1] - self.lo[1]) / self.cell))
        if 0 <= i < self.shape[0] and 0 <= j < self.shape[1]:
            return i, j
        return None

    def update_scan(self, q, angles, ranges, max_range: float) -> None:
        """All readings of one scan (HIMM): first I- along every beam's axis before its
        echo (once per cell and beam, never below 0), then I+ and the GRO at each echo."""
        angles = np.asarray(angles, dtype=float)
        ranges = np.asarray(ranges, dtype=float)
        self.updates += len(angles)
        h, w = self.shape
        m = max(1, int(math.ceil(max_range / (self.cell / 2))))
        d = ranges[:, None] * np.linspace(0.0, 1.0, m + 1)[None, :]  # (beams, samples)
        u = np.stack([np.cos(angles), np.sin(angles)], axis=1)
        pts = np.asarray(q, dtype=float)[:2] + d[:, :, None] * u[:, None, :]
        ij = np.floor((pts - self.lo) / self.cell).astype(np.int64)
        ok = (ij[..., 0] >= 0) & (ij[..., 0] < h) & (ij[..., 1] >= 0) & (ij[..., 1] < w)
        flat = ij[..., 0] * w + ij[..., 1]
        beam = np.broadcast_to(np.arange(len(angles))[:, None], flat.shape)
        echo = (ranges < max_range) & ok[:, -1]
        hit = np.where(echo, flat[:, -1], -1)
        axis = ok & (flat != hit[:, None])  # the echo cell itself is not decremented
        keys = np.unique(beam[axis] * (h * w) + flat[axis])  # each cell once per beam
        cells, counts = np.unique(keys % (h * w), return_counts=True)
        cv = self.cv.reshape(-1)
        cv[cells] = np.maximum(cv[cells] - I_MINUS * counts, 0)
        for cell in hit[echo]:
            i, j = divmod(int(cell), w)
            self.cv[i, j] = min(CV_MAX, self.cv[i, j] + I_PLUS)
            self.grow(i, j)

    def grow(self, i: int, j: int) -> None:
        """Growth-rate operator on cell (i, j): CV = min(15, sum of mask * 3x3 CVs)."""
        i0, i1 = max(0, i - 1), min(self.shape[0], i + 2)
        j0, j1 = max(0, j - 1), min(self.shape[1], j + 2)
        patch = self.cv[i0:i1, j0:j1].astype(float)
        mask = GRO_MASK[i0 - i + 1:i1 - i + 1, j0 - j + 1:j1 - j + 1]
        self.cv[i, j] = min(CV_MAX, int(round(float((patch * mask).sum()))))

    def window(self, q, size: int):
        """(CV values, cell centres) of the active window around ``q``."""
        ci, cj = (int(math.floor((q[k] - self.lo[k]) / self.cell)) for k in range(2))
        h = size // 2
        i0, i1 = max(0, ci - h), min(self.shape[0], ci + h + 1)
        j0, j1 = max(0, cj - h), min(self.shape[1], cj + h + 1)
        cv = self.cv[i0:i1, j0:j1]
        ii, jj = np.meshgrid(np.arange(i0, i1), np.arange(j0, j1), indexing="ij")
        centers = self.lo + (np.stack([ii, jj], -1) + 0.5) * self.cell
        return cv, centers


def polar_histogram(cv, centers, q, alpha_deg: float, d_max: float,
                    beyond: float = math.inf) -> np.ndarray:
    """VFH primary polar histogram: h_k = sum of c^2 (a - b d) over the sector's cells.

    Cells farther than ``beyond`` (the goal's distance plus the robot's radius) are left
    out, so an obstacle behind the goal does not hide it (our addition to VFH).
    """
    n = int(round(360 / alpha_deg))
    occ = cv > 0
    if math.isfinite(beyond):
        occ &= np.linalg.norm(centers - np.asarray(q)[:2], axis=-1) <= beyond
    h = np.zeros(n)
    if not occ.any():
        return h
    d = centers[occ] - np.asarray(q)[:2]
    dist = np.linalg.norm(d, axis=1)
    a, b = d_max, 1.0  # a - b d_max = 0
    m = cv[occ].astype(float) ** 2 * np.maximum(a - b * dist, 0.0)
    beta = np.degrees(np.arctan2(d[:, 1], d[:, 0])) % 360
    k = (beta // alpha_deg).astype(int) % n
    np.add.at(h, k, m)
    return h


def smooth(h: np.ndarray, l: int) -> np.ndarray:  # noqa: E741 (the paper's name)
    """h'_k = sum_{i=-l..l} (l + 1 - |i|) h_{k+i} / (2l + 1), circular."""
    w = (l + 1 - np.abs(np.arange(-l, l + 1))).astype(float)
    ext = np.concatenate([h[-l:], h, h[:l]]) if l else h
    return np.convolve(ext, w, mode="valid") / (2 * l + 1)


def select_direction(hs: np.ndarray, target_sector: int, threshold: float, s_max: int):
    """VFH valley selection: the steering sector (float) or None when no valley exists."""
    n = len(hs)
    free = hs < threshold
    if not free.any():
        return None
    if free.all():
        return float(target_sector)
    # circular runs of free sectors
    start = int(np.argmin(free))  # a blocked sector to start from
    runs, cur = [], []
    for k in range(1, n + 1):
        s = (start + k) % n
        if free[s]:
            cur.append(s)
        elif cur:
            runs.append(cur)
            cur = []
    if cur:
        runs.append(cur)

    def gap(a, b):
        d = abs(a - b) % n
        return min(d, n - d)

    best = min(runs, key=lambda r: min(gap(s, target_sector) for s in r))
    if target_sector in best:
        if len(best) <= s_max:
            return _mid(best[0], best[-1], n)
        pos = best.index(target_sector)
        half = s_max // 2
        if pos >= half and len(best) - 1 - pos >= half:
            return float(target_sector)  # well inside a wide valley: go straight at it
        near = best[0] if pos < half else best[-1]
        k_n = near
    else:
        k_n = min((best[0], best[-1]), key=lambda s: gap(s, target_sector))
    if len(best) > s_max:  # wide valley: k_f is s_max sectors into it
        k_f = (k_n + s_max) % n if k_n == best[0] else (k_n - s_max) % n
    else:
        k_f = best[-1] if k_n == best[0] else best[0]
    return _mid(k_n, k_f, n)


def turn_limited(heading: float, wanted: float, max_turn: float) -> float:
    """``wanted`` clamped to within ``max_turn`` of the current heading."""
    d = (wanted - heading + math.pi) % (2 * math.pi) - math.pi
    return heading + max(-max_turn, min(max_turn, d))


def _mid(a: int, b: int, n: int) -> float:
    d = (b - a) % n
    if d > n / 2:
        d -= n
    return (a + d / 2) % n


class HimmController(Controller):
    """Updates the histogram grid from every reading, then steers by VFH or VFF."""

    def __init__(self, start, goal, config: HimmConfig, rng, robot_radius, sensor, bounds):
        super().__init__(start, goal, config, rng, robot_radius, sensor)
        lo, hi = bounds
        self.grid = HistogramGrid(lo, hi, config.cell_size)
        self.monitor = ProgressMonitor(goal, config.trap_window, config.step / 2)
        self.d_max = math.sqrt(2) * (config.window - 1) / 2 * config.cell_size
        self.counters = {"grid_updates": 0}

    def act(self, q, heading, reading) -> Act:
        cfg = self.config
        self.grid.update_scan(q, reading.angles, reading.ranges, reading.max_range)
        self.counters["grid_updates"] = self.grid.updates
        if not self.monitor.update(q):
            raise ControllerFailure(f"trapped: no progress toward the goal in "
                                    f"{cfg.trap_window} steps ({cfg.steering.upper()})")
        cv, centers = self.grid.window(q, cfg.window)
        target = angle_to(q, self.goal)
        if cfg.steering == "vff":
            return self.vff(q, cv, centers, target)
        return self.vfh(q, cv, centers, target, heading)

    def vfh(self, q, cv, centers, target, heading) -> Act:
        cfg = self.config
        beyond = math.dist(q, self.goal) + self.robot_radius + cfg.cell_size
        h = smooth(polar_histogram(cv, centers, q, cfg.alpha_deg, self.d_max, beyond),
                   cfg.smoothing)
        n = len(h)
        alpha = math.radians(cfg.alpha_deg)
        k_t = int((target % (2 * math.pi)) // alpha) % n
        k = select_direction(h, k_t, cfg.threshold, cfg.s_max)
        order = np.argsort(h, kind="stable")
        alternatives = [(s + 0.5) * alpha for s in order]
        if k is None:
            headings = alternatives
        else:
            theta = target if k == float(k_t) else (k + 0.5) * alpha
            headings = [turn_limited(heading, theta, math.radians(cfg.max_turn_deg)), theta]
            headings += alternatives
        k_c = int((heading % (2 * math.pi)) // alpha) % n
        slow = 1 - min(h[k_c], cfg.h_m) / cfg.h_m
        step = cfg.step * max(cfg.min_speed_fraction, slow)
        return Act(headings, min(step, math.dist(q, self.goal)))

    def vff(self, q, cv, centers, target) -> Act:
        cfg = self.config
        f = cfg.f_ct * np.array([math.cos(target), math.sin(target)])
        occ = cv > 0
        if occ.any():
            d = np.asarray(q)[:2] - centers[occ]
            dist = np.maximum(np.linalg.norm(d, axis=1), cfg.cell_size / 2)
            f += (cfg.f_cr * cv[occ][:, None] / dist[:, None] ** 2 * d / dist[:, None]).sum(0)
        theta = math.atan2(f[1], f[0])
        # when blocked, deviate from the force direction in growing steps
        headings = [theta + s * math.radians(10 * k) for k in range(18) for s in (1, -1)]
        return Act(headings[1:], min(cfg.step, math.dist(q, self.goal)))


class HimmPlanner(ReactivePlanner):
    """HIMM histogram grid + VFH (or VFF) steering, Borenstein & Koren 1991, as an OMPL
    planner.  See the module docstring for the algorithm and parameter sources."""

    controller_class = HimmController

    def make_controller(self, start, goal, rng) -> HimmController:
        si = self.getSpaceInformation()
        b = si.getStateSpace().getBounds()
        bounds = ((b.low[0], b.low[1]), (b.high[0], b.high[1]))
        return HimmController(start, goal, self.config, rng, self.robot_radius,
                              self.sensor_config, bounds)

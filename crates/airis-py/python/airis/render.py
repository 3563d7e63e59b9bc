"""The top-down view of a UAV-IRS env as an RGB image (numpy only).

``UavIrsEnv(render_mode="rgb_array").render()`` returns it; ``"human"`` shows it in a
matplotlib window. The image, ``size_px`` pixels on its longer side:

- buildings filled in grey, darker for a taller roof (courtyards left white);
- a real district's streets, or the grid's roads, in light blue;
- the source as a black triangle;
- the links as lines, green where the hop is clear and red where it is blocked:
  source to UAV, and UAV to each user;
- each user as a black square;
- the UAV as a disc whose colour gives its altitude in the flight box, from blue
  (the floor) to red (the ceiling), and the slot in the top-left corner as a bar
  (its length is the share of the episode gone).

The static layer (buildings and streets) is drawn once per env; a frame copies it and
draws the moving parts, so a frame costs about a millisecond.
"""

from __future__ import annotations

import numpy as np

CLEAR = np.array([40, 160, 60], np.uint8)
BLOCKED = np.array([215, 40, 40], np.uint8)
STREET = np.array([170, 195, 225], np.uint8)


def _fill_rings(img: np.ndarray, rings, to_px, color) -> None:
    """Fills the even-odd region of ``rings`` (lists of [x, y] in metres)."""
    pts = [to_px(np.asarray(r, float)) for r in rings if len(r) >= 3]
    if not pts:
        return
    allp = np.concatenate(pts)
    h, w = img.shape[:2]
    x0, x1 = max(int(np.floor(allp[:, 0].min())), 0), min(int(np.ceil(allp[:, 0].max())), w - 1)
    y0, y1 = max(int(np.floor(allp[:, 1].min())), 0), min(int(np.ceil(allp[:, 1].max())), h - 1)
    if x1 < x0 or y1 < y0:
        return
    xs, ys = np.meshgrid(np.arange(x0, x1 + 1) + 0.5, np.arange(y0, y1 + 1) + 0.5)
    inside = np.zeros(xs.shape, bool)
    for p in pts:
        q = np.roll(p, -1, axis=0)
        for (ax, ay), (bx, by) in zip(p, q):
            if ay == by:
                continue
            crosses = (ay > ys) != (by > ys)
            xint = ax + (ys - ay) * (bx - ax) / (by - ay)
            inside ^= crosses & (xs < xint)
    img[y0 : y1 + 1, x0 : x1 + 1][inside] = color


def _line(img: np.ndarray, a, b, color, width: int = 1) -> None:
    """A line from pixel ``a`` to ``b`` (floats), ``width`` pixels wide."""
    n = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) * 2 + 2
    t = np.linspace(0.0, 1.0, n)
    x = np.rint(a[0] + (b[0] - a[0]) * t).astype(int)
    y = np.rint(a[1] + (b[1] - a[1]) * t).astype(int)
    h, w = img.shape[:2]
    r = width // 2
    for dx in range(-r, r + 1):
        for dy in range(-r, r + 1):
            xx, yy = np.clip(x + dx, 0, w - 1), np.clip(y + dy, 0, h - 1)
            img[yy, xx] = color


def _disc(img: np.ndarray, c, radius: float, color) -> None:
    h, w = img.shape[:2]
    x0, x1 = max(int(c[0] - radius), 0), min(int(c[0] + radius) + 1, w)
    y0, y1 = max(int(c[1] - radius), 0), min(int(c[1] + radius) + 1, h)
    if x1 <= x0 or y1 <= y0:
        return
    ys, xs = np.mgrid[y0:y1, x0:x1]
    m = (xs + 0.5 - c[0]) ** 2 + (ys + 0.5 - c[1]) ** 2 <= radius**2
    img[y0:y1, x0:x1][m] = color


class TopDown:
    """The top-down view of one env's city; :meth:`frame` draws one step on it."""

    def __init__(self, city: dict, config: dict, size_px: int = 512) -> None:
        w, h = city["size_m"]
        src = config["source_m"]
        # The view holds the area and the source (which may stand outside it).
        self.lo = np.array([min(0.0, src[0]), min(0.0, src[1])]) - 10.0
        hi = np.array([max(w, src[0]), max(h, src[1])]) + 10.0
        span = hi - self.lo
        self.scale = size_px / span.max()
        self.size = (int(round(span[1] * self.scale)), int(round(span[0] * self.scale)))
        self.z = (config["city"]["z_min_m"], config["city"]["z_max_m"])
        self.horizon = config["horizon"]
        self.source = src
        img = np.full((*self.size, 3), 255, np.uint8)
        for a, b in city["streets"]:
            _line(img, self.px(a), self.px(b), STREET)
        for x in city["road_x_m"]:
            _line(img, self.px([x, 0.0]), self.px([x, h]), STREET, 3)
        for y in city["road_y_m"]:
            _line(img, self.px([0.0, y]), self.px([w, y]), STREET, 3)
        tops = [b["max"][2] for b in city["boxes"]] + [p["roof_m"] for p in city["prisms"]]
        top = max(tops, default=1.0)

        def grey(z):
            return np.array([int(215 - 150 * z / top)] * 3, np.uint8)

        for b in city["boxes"]:
            (x0, y0, _), (x1, y1, z1) = b["min"], b["max"]
            _fill_rings(img, [[[x0, y0], [x1, y0], [x1, y1], [x0, y1]]], self.px_array, grey(z1))
        for p in city["prisms"]:
            _fill_rings(img, [p["outer"], *p.get("holes", [])], self.px_array, grey(p["roof_m"]))
        self.background = img

    def px_array(self, pts: np.ndarray) -> np.ndarray:
        """Metres (N x 2) to pixel coordinates (x right, y down)."""
        q = (pts - self.lo) * self.scale
        return np.stack([q[:, 0], self.size[0] - q[:, 1]], axis=1)

    def px(self, p) -> np.ndarray:
        return self.px_array(np.asarray([p[:2]], float))[0]

    def frame(self, info: dict) -> np.ndarray:
        """The view of the step whose info is ``info``: an (H, W, 3) uint8 image."""
        img = self.background.copy()
        uav = self.px(info["uav_m"])
        _line(img, self.px(self.source), uav, CLEAR if info["source_los"] else BLOCKED, 2)
        for u, los in zip(info["users_m"], info["user_los"]):
            _line(img, uav, self.px(u), CLEAR if los else BLOCKED, 2)
        for u in info["users_m"]:
            c = self.px(u)
            img[max(int(c[1]) - 3, 0) : int(c[1]) + 4, max(int(c[0]) - 3, 0) : int(c[0]) + 4] = 0
        s = self.px(self.source)
        for k in range(8):
            y = int(s[1]) - 4 + k
            if 0 <= y < img.shape[0]:
                x0, x1 = max(int(s[0]) - k // 2, 0), min(int(s[0]) + k // 2 + 1, img.shape[1])
                img[y, x0:x1] = 0
        lo, hi = self.z
        f = float(np.clip((info["uav_m"][2] - lo) / max(hi - lo, 1e-9), 0.0, 1.0))
        _disc(img, uav, 7.5, np.array([0, 0, 0], np.uint8))
        _disc(img, uav, 6.0, np.array([int(255 * f), 60, int(255 * (1 - f))], np.uint8))
        bar = int((img.shape[1] - 20) * min(info["t"] / max(self.horizon, 1), 1.0))
        img[6:10, 10 : 10 + bar] = (90, 90, 90)
        return img

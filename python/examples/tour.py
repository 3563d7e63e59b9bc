"""A first tour of airis from Python, top to bottom in well under a minute.

1. Make the paper's single-user env (phase control: the action is the UAV's 3-D move).
2. Fly one episode with a simple heuristic and one with a random policy, on the same
   episode seed (the user's path is the same for both: it does not depend on the UAV).
3. Plot the sum rate and the energy per slot, the 3-D trajectories, and a top-down map
   of the city (its buildings, shaded by height, the source, the user's and the UAV's
   paths) into PNG files.
4. Train Stable-Baselines3 PPO briefly if it is installed, or say how to install it.

Run::

    pip install ./crates/airis-py matplotlib      # needs a Rust toolchain, see docs/python.md
    python python/examples/tour.py --out tour
    python python/examples/tour.py --out tour-helsinki --city helsinki   # a real district

``--city helsinki`` flies the real district of ``airis/UavIrsHelsinki-v0`` (central
Helsinki from OpenStreetMap, (c) OpenStreetMap contributors, ODbL 1.0): footprints with
courtyards, the real streets the user walks, a base station on a roof.

The heuristic follows the reference planners' lesson (docs/reproduction.md): fly at
about the speed of least power (10 m/s), stay near the user (45 m, at about 90 m) and
keep both hops in view, looking for another spot when the link is blocked. It is
neither a learner nor a planner, and it knows nothing the env does not say.
"""

from __future__ import annotations

import argparse
import pathlib
import time

import gymnasium as gym
import numpy as np

import airis  # noqa: F401  (registers the airis/ ids)

SPEED_M_PER_SLOT = 10.0  # about the speed of least power (9.8 m/s) with 1 s slots
D_MAX_M = 30.0  # the largest move per slot: an action of norm 1
ALTITUDE_M = 90.0
OFFSET_M = 45.0


class Heuristic:
    """Track a point near the user at about 10 m/s, and look for one with both hops clear.

    It keeps an offset from the user (45 m, at 90 m altitude, first towards the source).
    After each blocked slot it turns the offset by 40 degrees, trying another altitude
    every full turn; while the link is clear it stays where it is.
    """

    def __init__(self) -> None:
        self.angle: float | None = None
        self.turns = 0

    def __call__(self, info: dict, source: np.ndarray) -> np.ndarray:
        uav = np.asarray(info["uav_m"])
        user = np.asarray(info["users_m"][0])
        if self.angle is None:
            d = source[:2] - user[:2]
            self.angle = float(np.arctan2(d[1], d[0]))
        elif info["t"] > 0 and not (info["source_los"] and bool(info["user_los"][0])):
            self.angle += np.radians(40.0)
            self.turns += 1
        altitude = ALTITUDE_M + 15.0 * ((self.turns // 9) % 3)
        offset = OFFSET_M * np.array([np.cos(self.angle), np.sin(self.angle)])
        step = np.array([*(user[:2] + offset), altitude]) - uav
        dist = np.linalg.norm(step)
        if dist > SPEED_M_PER_SLOT:
            step *= SPEED_M_PER_SLOT / dist
        return step / D_MAX_M


def fly(env: gym.Env, policy, seed: int) -> dict:
    """One episode; per slot the sum rate, the energy, the UAV's position and the blockage."""
    obs, info = env.reset(seed=seed)
    source = np.asarray(env.unwrapped.config["source_m"])
    out = {"rate": [], "energy": [], "uav": [np.asarray(info["uav_m"])], "user": [], "blocked": [], "return": 0.0}
    done = False
    while not done:
        action = policy(info, source)
        obs, reward, terminated, truncated, info = env.step(action)
        done = terminated or truncated
        out["return"] += reward
        out["rate"].append(info["rate_sum_mbps"])
        out["energy"].append(info["energy_j"])
        out["uav"].append(np.asarray(info["uav_m"]))
        out["user"].append(np.asarray(info["users_m"][0]))
        out["blocked"].append(not (info["source_los"] and bool(info["user_los"][0])))
    return {k: (np.asarray(v) if isinstance(v, list) else v) for k, v in out.items()}


def draw_city(ax, city: dict, source: np.ndarray) -> None:
    """The city from above: buildings shaded by roof height (darker is taller), a real
    district's streets or the grid's roads, and the source."""
    from matplotlib.patches import Polygon, Rectangle

    tops = [b["max"][2] for b in city["boxes"]] + [p["roof_m"] for p in city["prisms"]]
    top = max(tops, default=1.0)
    shade = lambda h: str(0.85 - 0.6 * h / top)  # noqa: E731  (a grey level)
    ax.add_patch(Rectangle((0.0, 0.0), *city["size_m"], fill=False, lw=0.5, color="0.6"))
    for (a, b) in city["streets"]:
        ax.plot([a[0], b[0]], [a[1], b[1]], color="#7896be", lw=0.4, alpha=0.7)
    w, h = city["size_m"]
    for x in city["road_x_m"]:
        ax.plot([x, x], [0, h], color="#7896be", lw=0.6, alpha=0.7)
    for y in city["road_y_m"]:
        ax.plot([0, w], [y, y], color="#7896be", lw=0.6, alpha=0.7)
    for b in city["boxes"]:
        (x0, y0, _), (x1, y1, z1) = b["min"], b["max"]
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color=shade(z1), lw=0))
    for p in city["prisms"]:
        ax.add_patch(Polygon(p["outer"], closed=True, color=shade(p["roof_m"]), lw=0))
        for hole in p.get("holes", []):
            ax.add_patch(Polygon(hole, closed=True, color="white", lw=0))
    ax.plot(source[0], source[1], "k^", ms=9, label=f"source ({source[2]:.0f} m up)")
    ax.set_xlim(min(0.0, source[0]) - 10, w + 10)
    ax.set_ylim(min(0.0, source[1]) - 10, h + 10)
    ax.set_aspect("equal")


def plot(runs: dict, out: pathlib.Path, city: dict, source: np.ndarray) -> list:
    """rate.png, energy.png, trajectory.png and map.png in `out`; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for key, label, name in [("rate", "sum rate (Mbit/s)", "rate.png"), ("energy", "energy per slot (J)", "energy.png")]:
        fig, ax = plt.subplots(figsize=(6, 3.2))
        for policy, r in runs.items():
            ax.plot(r[key], label=policy, lw=1)
        ax.set_xlabel("slot")
        ax.set_ylabel(label)
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        paths.append(out / name)
    fig = plt.figure(figsize=(6.5, 5.5))
    ax = fig.add_subplot(projection="3d")
    # The buildings (boxes as translucent blocks, a district's prisms as roof outlines),
    # the source, and each UAV path's shadow on the ground, so that its altitude reads
    # off the perspective (the z axis starts at the ground).
    for b in city["boxes"]:
        (x0, y0, z0), (x1, y1, z1) = b["min"], b["max"]
        ax.bar3d(x0, y0, z0, x1 - x0, y1 - y0, z1 - z0, color="0.6", alpha=0.12, shade=False, edgecolor="0.55", linewidth=0.2)
    for p in city["prisms"]:
        ring = np.asarray(p["outer"] + p["outer"][:1], float)
        ax.plot(ring[:, 0], ring[:, 1], np.full(len(ring), p["roof_m"]), color="0.5", lw=0.4)
    ax.plot(*source, "k^", ms=7, label=f"source ({source[2]:.0f} m up)")
    for policy, r in runs.items():
        (line,) = ax.plot(*r["uav"].T, label=f"UAV, {policy}", lw=1.2)
        ax.plot(r["uav"][:, 0], r["uav"][:, 1], np.zeros(len(r["uav"])), color=line.get_color(), lw=0.8, alpha=0.45)
    user = next(iter(runs.values()))["user"]
    ax.plot(user[:, 0], user[:, 1], user[:, 2], "k--", label="user (the same for both)", lw=1)
    ax.set_zlim(0, max(130.0, float(max(r["uav"][:, 2].max() for r in runs.values()))))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m; faint lines: the shadows)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "trajectory.png", dpi=110)
    plt.close(fig)
    paths.append(out / "trajectory.png")
    fig, ax = plt.subplots(figsize=(6.5, 6.5))
    draw_city(ax, city, source)
    ax.plot(user[:, 0], user[:, 1], "k--", lw=1.2, label="user")
    ax.plot(*user[0, :2], "kx", ms=8)
    for policy, r in runs.items():
        (line,) = ax.plot(r["uav"][:, 0], r["uav"][:, 1], lw=1.2, label=f"UAV, {policy} (dot: start, ring: every 50 slots)")
        ax.plot(*r["uav"][0, :2], "o", color=line.get_color())
        ring = r["uav"][50::50]
        ax.plot(ring[:, 0], ring[:, 1], "o", mfc="none", color=line.get_color())
    ax.set_xlabel("x (m, east)")
    ax.set_ylabel("y (m, north)")
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "map.png", dpi=110)
    plt.close(fig)
    paths.append(out / "map.png")
    return paths


def train_sb3(seconds: float) -> None:
    """A short SB3 PPO run if SB3 is installed; otherwise how to install it."""
    try:
        from stable_baselines3 import PPO
    except ImportError:
        print("Stable-Baselines3 is not installed: `pip install stable-baselines3` to train it here "
              "(python/examples/sb3_ppo.py compares it with airis's own PPO).")
        return
    env = gym.make("airis/UavIrs-v0")
    model = PPO("MlpPolicy", env, n_steps=600, batch_size=300, seed=1, verbose=0)
    t0, steps = time.perf_counter(), 0
    while time.perf_counter() - t0 < seconds:
        model.learn(600, reset_num_timesteps=False)
        steps += 600
    obs, _ = env.reset(seed=7)
    ret, done = 0.0, False
    while not done:
        action, _ = model.predict(obs, deterministic=True)
        obs, r, term, trunc, _ = env.step(action)
        ret += r
        done = term or trunc
    print(f"SB3 PPO: {steps} steps in {time.perf_counter() - t0:.0f} s, one evaluation episode returns {ret:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("tour"))
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--sb3-seconds", type=float, default=20.0)
    parser.add_argument("--city", choices=["paper", "helsinki"], default="paper",
                        help="the paper's box city, or the real Helsinki district")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    env = gym.make("airis/UavIrs-v0" if args.city == "paper" else "airis/UavIrsHelsinki-v0")
    print("observation", env.observation_space, "action", env.action_space)
    env.action_space.seed(args.seed)
    runs = {
        "heuristic": fly(env, Heuristic(), args.seed),
        "random": fly(env, lambda info, source: env.action_space.sample(), args.seed),
    }
    for name, r in runs.items():
        speed = np.linalg.norm(np.diff(r["uav"], axis=0), axis=1).mean()
        print(f"{name:>9}: return {r['return']:6.2f} Mbit/J, rate {r['rate'].mean():5.2f} Mbit/s, "
              f"energy {r['energy'].mean():5.1f} J/slot, speed {speed:4.1f} m/s, blocked {r['blocked'].mean():.0%}")
    assert np.array_equal(runs["heuristic"]["user"], runs["random"]["user"]), "the user's path is exogenous"
    source = np.asarray(env.unwrapped.config["source_m"])
    for p in plot(runs, args.out, env.unwrapped.city, source):
        print("wrote", p)
    train_sb3(args.sb3_seconds)
    print(f"tour done in {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()

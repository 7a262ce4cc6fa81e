"""Figures and animations of a run (the project's only matplotlib importer).

Takes arrays, returns nothing but files: trajectories over the field's
contours and the distance to the source (or the level error) against time;
an animation of the run (GIF, or MP4 with ffmpeg).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from field_server.fields import ScalarField  # noqa: E402
from field_server.filament_plume import FilamentPlume  # noqa: E402
from field_server.metrics import source_track  # noqa: E402
from field_server.trajectories import Trajectories  # noqa: E402
from swarm_agent.core.scenario import Scenario  # noqa: E402

# Above this many agents the per-agent lines are one collection without a legend (1000 agents: 30 s -> 2 s).
MAX_LABELLED_AGENTS = 20


def _agent_lines(ax: Axes, x: np.ndarray, y: np.ndarray, width: float) -> None:
    """One line per agent from (K, N) arrays: labelled lines for a small swarm, one collection for a large one."""
    n = x.shape[1]
    if n <= MAX_LABELLED_AGENTS:
        for i in range(n):
            ax.plot(x[:, i], y[:, i], lw=width, label=f"agent {i + 1}")
        return
    ax.add_collection(LineCollection(list(np.stack([x.T, y.T], axis=-1)), linewidths=0.4 * width, colors="C0", alpha=0.5))
    ax.autoscale_view()


def plot_figures(scenario: Scenario, traj: Trajectories, trajectories_png: Path, states_png: Path) -> None:
    """The two figures of every run: ``plot_run`` (trajectories) and ``plot_states`` (states against time)."""
    plot_run(scenario, traj.time, traj.positions, traj.velocities, trajectories_png)
    plot_states(scenario, traj.time, traj.positions, traj.velocities, states_png)


def plot_run(scenario: Scenario, time: np.ndarray, positions: np.ndarray, velocities: np.ndarray, path: Path) -> None:
    """Write a two-panel PNG: trajectories over contours; distance to source and speed vs time.

    Quadrotor runs are drawn in the horizontal plane (the field's plane).
    """
    field = ScalarField(scenario.world.field)
    sources = source_track(field, time)
    positions = positions[..., :2]
    centroid = positions.mean(axis=1)
    fig, (ax_xy, ax_t) = plt.subplots(1, 2, figsize=(13, 5.5))
    if field.has_source:  # a uniform signal alone has no contours
        lo = np.minimum(positions.reshape(-1, 2).min(axis=0), sources.min(axis=0)) - 15
        hi = np.maximum(positions.reshape(-1, 2).max(axis=0), sources.max(axis=0)) + 15
        gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 200), np.linspace(lo[1], hi[1], 200))
        psi = field.value(np.stack([gx, gy], axis=-1), time[-1])
        cs = ax_xy.contour(gx, gy, psi, levels=12, cmap="viridis", linewidths=0.8)
        ax_xy.clabel(cs, fontsize=7)
    _agent_lines(ax_xy, positions[:, :, 0], positions[:, :, 1], 1.0)
    ax_xy.plot(positions[-1, :, 0], positions[-1, :, 1], "ko", ms=3)
    if field.has_source:
        ax_xy.plot(sources[:, 0], sources[:, 1], "r--", lw=1)
        ax_xy.plot(*sources[-1], "r*", ms=12, label="source")
    for o in scenario.mission.obstacles:
        ax_xy.add_patch(plt.Circle(o.center, o.radius, color="grey", alpha=0.6))
    ax_xy.set(xlabel="x [m]", ylabel="y [m]", title=f"{scenario.name}: trajectories", aspect="equal")
    ax_xy.legend(fontsize=7, loc="best")
    dist = np.linalg.norm(centroid - sources, axis=-1)
    ax_t.plot(time, dist, "k", label="centroid to source [m]")
    ax_t.plot(time, np.linalg.norm(velocities, axis=-1).mean(axis=1), "b", lw=0.8, label="mean speed [m/s]")
    if any(p.law == "level_curve" for p in scenario.mission.mode.phases):
        ax_level = ax_t.twinx()
        level = [field.value(c, t) for c, t in zip(centroid, time, strict=True)]
        ax_level.plot(time, level, "g", lw=0.8, label="psi(centroid)")
        ax_level.set_ylabel("psi at centroid", color="g")
    ax_t.set(xlabel="t [s]", title="distance to source and speed")
    ax_t.grid(alpha=0.3)
    ax_t.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_states(scenario: Scenario, time: np.ndarray, positions: np.ndarray, velocities: np.ndarray, path: Path) -> None:
    """Per-agent x position, y velocity and speed against time (thesis Figs. 4.3 and 4.4)."""
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    speed = np.linalg.norm(velocities, axis=-1)
    series = ((positions[:, :, 0], "x position [m]"), (velocities[:, :, 1], "y velocity [m/s]"), (speed, "speed [m/s]"))
    for ax, (values, label) in zip(axes, series, strict=True):
        _agent_lines(ax, np.repeat(time[:, None], values.shape[1], axis=1), values, 0.8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    if scenario.n_agents <= MAX_LABELLED_AGENTS:
        axes[0].legend(fontsize=7, ncol=scenario.n_agents, loc="best")
    axes[0].set_title(f"{scenario.name}: agent states")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_gradient_estimates(time: np.ndarray, true: np.ndarray, estimates: dict[str, np.ndarray], title: str, path: Path) -> None:
    """One agent's gradient components against time: the true gradient and each estimate (thesis Figs. 2.3-2.4)."""
    fig, axes = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    for axis, ax in enumerate(axes):
        ax.plot(time, true[:, axis], "k", lw=2, label="true gradient")
        for label, g in estimates.items():
            ax.plot(time, g[:, axis], lw=1, label=label)
        ax.set_ylabel(f"g_{'xy'[axis]}")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_fusion(time: np.ndarray, truth: np.ndarray, states: dict[str, np.ndarray], title: str, path: Path) -> None:
    """Each filter's node states against the true signal, one panel per filter (thesis Figs. 3.2-3.7)."""
    fig, axes = plt.subplots(len(states), 1, figsize=(10, 2.6 * len(states)), sharex=True, squeeze=False)
    for ax, (label, x) in zip(axes[:, 0], states.items(), strict=True):
        ax.plot(time, x, lw=0.7)
        ax.plot(time, truth, "k", lw=1.8, label="signal")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8, loc="upper right")
    axes[0, 0].set_title(title)
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_singular_values(omegas: np.ndarray, singular_values: dict[str, np.ndarray], path: Path) -> None:
    """Singular values of the network filters against frequency (thesis Fig. 3.1)."""
    fig, ax = plt.subplots(figsize=(8, 5))
    for (label, sv), colour in zip(singular_values.items(), ("C0", "C1", "C2", "C3"), strict=False):
        ax.semilogx(omegas, 20 * np.log10(sv[:, 0]), color=colour, lw=1.5, label=label)
        ax.semilogx(omegas, 20 * np.log10(np.maximum(sv[:, 1:], 1e-12)), color=colour, lw=0.6)
    ax.set(
        xlabel="frequency [rad/s]", ylabel="singular values [dB]", title="consensus filters on the Fig. 1.4 graph", ylim=(-60, 5)
    )
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_sweep(rows: list[dict], keys: list[str], metric: str, path: Path) -> None:
    """A swept metric against the first varied key, one line per combination of the others (field_server.experiments.sweep)."""
    fig, ax = plt.subplots(figsize=(8, 5))
    others = keys[1:]
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        groups.setdefault(tuple(row[k] for k in others), []).append(row)
    numeric = all(isinstance(row[keys[0]], (int, float)) for row in rows)
    for group, members in groups.items():
        xs = [row[keys[0]] for row in members]
        ys = [np.nan if row[metric] is None else row[metric] for row in members]
        label = ", ".join(f"{k}={v}" for k, v in zip(others, group, strict=True)) or metric
        ax.plot(xs if numeric else [str(x) for x in xs], ys, "o-", label=label)
    ax.set(xlabel=keys[0], ylabel=metric, title=f"{metric} against {keys[0]}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_bench(results: dict, path: Path) -> None:
    """bench.png of scripts/bench.sh: lockstep steps/s and CPU per agent-step, batch wall time per agent-step,
    against the number of agents (the ``<N>_agents`` entries of bench.json)."""

    def series(part: str, key: str) -> tuple[list[int], list[float]]:
        rows = sorted(
            (int(name.split("_")[0]), entry[key])
            for name, entry in results.get(part, {}).items()
            if name.endswith("_agents") and entry.get(key) is not None
        )
        return [n for n, _ in rows], [v for _, v in rows]

    fig, (ax_rate, ax_cost) = plt.subplots(1, 2, figsize=(12, 4.5))
    n, rate = series("lockstep", "steps_per_s")
    ax_rate.loglog(n, rate, "o-", label="lockstep through ROS")
    ax_rate.set(xlabel="agents", ylabel="control steps per second", title="throughput")
    n, cpu = series("lockstep", "cpu_s_per_step")
    ax_cost.loglog(n, [1e3 * c / k for c, k in zip(cpu, n, strict=True)], "o-", label="lockstep: CPU of all processes")
    batch_n, wall = series("batch", "wall_s")
    batch_steps = [results["batch"][f"{k}_agents"]["steps"] for k in batch_n]
    ax_cost.loglog(
        batch_n, [1e3 * w / (s * k) for w, s, k in zip(wall, batch_steps, batch_n, strict=True)], "s-", label="batch: wall"
    )
    ax_cost.set(xlabel="agents", ylabel="ms per agent-step", title="cost per agent")
    for ax in (ax_rate, ax_cost):
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


ANIMATION_FORMATS = ("gif", "mp4")


class AnimationError(Exception):
    """An animation this machine cannot write (MP4 without ffmpeg)."""


METHOD_COLOURS = {
    "fixed": "tab:blue",
    "adaptive": "tab:red",
    "coarse_to_fine": "darkred",
    "true_gradient": "tab:green",
    "centralised": "tab:purple",
    "wide": "tab:orange",
    "free": "tab:cyan",
    "basin_hopping": "darkgreen",
    "plume_search": "tab:olive",
    "surge_cast": "tab:brown",
    "surge_cast_n": "tab:pink",
    "surge_cast_stepwise": "sienna",
    "surge_cast_stepwise_n": "hotpink",
    "infotaxis": "tab:gray",
    "infotaxis_n": "gold",
    "infotaxis_swarm": "black",
    "infotaxis_swarm_calibrated": "slateblue",
    "infotaxis_swarm_averaged": "teal",
    "infotaxis_swarm_averaged_space_aware": "darkcyan",
    "infotaxis_swarm_averaged_apart": "olivedrab",
    "infotaxis_swarm_tabled": "mediumvioletred",
    "infotaxis_swarm_probing": "darkgoldenrod",
    "infotaxis_swarm_probing_complete": "peru",
}


def plot_benchmark_class(
    kind: str, background: ScalarField | FilamentPlume, paths: dict[str, np.ndarray], summary: dict, path: Path
) -> None:
    """One class of the seek benchmark: each method's path on the class's first field (the centroid; a
    single robot's; of N robots, the one that ends nearest) over the field's contours or a snapshot of
    its filament plume, and every method's success rate with its 95 % interval (docs/beyond.md)."""
    fig, (ax_xy, ax_rate) = plt.subplots(1, 2, figsize=(13, 5.5), gridspec_kw={"width_ratios": [1.3, 1]})
    if isinstance(background, FilamentPlume):
        tops = background.sources
        shown = background.positions
    else:
        tops = background.source_position()[None, :]
        shown = np.zeros((0, 2))
    every = np.concatenate([*paths.values(), tops])
    lo, hi = every.min(axis=0) - 10, every.max(axis=0) + 10
    if isinstance(background, FilamentPlume):
        inside = np.all((shown > lo) & (shown < hi), axis=1)
        points_per_m = 72 * 5.0 / (hi - lo).max()  # the axes are about 5 inches across
        size = (2 * points_per_m * background.radii[inside]) ** 2  # a disc of each filament's radius
        ax_xy.scatter(*shown[inside].T, s=size, color="0.5", alpha=0.25, lw=0, label="filaments (snapshot)")
    else:
        gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 300), np.linspace(lo[1], hi[1], 300))
        ax_xy.contourf(gx, gy, background.value(np.stack([gx, gy], axis=-1)), levels=30, cmap="Greys", alpha=0.7)
    for method, centroid in paths.items():
        ax_xy.plot(centroid[:, 0], centroid[:, 1], color=METHOD_COLOURS[method], lw=1.4, label=method)
        ax_xy.plot(*centroid[-1], "o", color=METHOD_COLOURS[method], ms=5)
    top_label = "source" if isinstance(background, FilamentPlume) else "global maximum"
    ax_xy.plot(*tops.T, "y*", ms=16, mec="k", ls="none", label=top_label)
    ax_xy.plot(0, 0, "ks", ms=5, label="start")
    ax_xy.set(xlabel="x [m]", ylabel="y [m]", title=f"{kind}: paths on field 0", aspect="equal", xlim=(lo[0], hi[0]))
    ax_xy.legend(fontsize=7, loc="best")
    methods = list(summary)
    rates = np.array([summary[m]["success_rate"] for m in methods])
    low = rates - np.array([summary[m]["interval"][0] for m in methods])
    high = np.array([summary[m]["interval"][1] for m in methods]) - rates
    ax_rate.bar(methods, rates, yerr=[low, high], capsize=4, color=[METHOD_COLOURS[m] for m in methods])
    count = summary[methods[0]]["count"]
    ax_rate.set(ylim=(0, 1.05), ylabel=f"success rate (of {count} fields, 95 % interval)", title=f"{kind}: centroid within 2 m")
    ax_rate.tick_params(axis="x", labelrotation=20)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_arrivals(kind: str, summary: dict, path: Path) -> None:
    """One class of the seek benchmark: each method's fraction of runs that came within 2 m of a source by
    time t (its arrival curve; 1 minus its survival curve), docs/beyond.md."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for method, m in summary.items():
        ax.step(m["arrivals"]["times_s"], m["arrivals"]["reached"], where="post", color=METHOD_COLOURS[method], label=method)
    count = next(iter(summary.values()))["count"]
    ax.set(xlabel="t [s]", ylabel=f"reached within 2 m by t (of {count} fields)", ylim=(0, 1.02), title=f"{kind}: arrivals")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def animation_frames(n_samples: int, fps: int, length_s: float) -> np.ndarray:
    """Indices of the samples shown: fps x length_s frames spread evenly over the run (every sample if fewer)."""
    wanted = max(2, round(fps * length_s))
    return np.arange(n_samples) if n_samples <= wanted else np.unique(np.linspace(0, n_samples - 1, wanted).round().astype(int))


def animate_run(
    scenario: Scenario,
    traj: Trajectories,
    path: Path,
    fps: int = 15,
    length_s: float = 15.0,
    progress: Callable[[int, int], None] | None = None,
) -> int:
    """Write an animation of the run seen from above: the field's contours (moving with it), the source, the
    obstacles, each agent's trail and the formation (the communication graph's links). GIF with Pillow, MP4
    with ffmpeg (by ``path``'s suffix). ``progress(frame, frames)`` after each frame. Returns the frames."""
    kind = path.suffix.lstrip(".")
    if kind not in ANIMATION_FORMATS:
        raise AnimationError(f"{path.name}: an animation is .gif or .mp4")
    if kind == "mp4" and not animation.FFMpegWriter.isAvailable():
        raise AnimationError("an MP4 needs ffmpeg (apt-get install ffmpeg); a GIF needs nothing more (--format gif)")
    field = ScalarField(scenario.world.field)
    time, positions = traj.time, traj.positions[..., :2]
    frames = animation_frames(len(time), fps, length_s)
    sources = source_track(field, time[frames]) if field.has_source else None
    points = positions.reshape(-1, 2) if sources is None else np.vstack([positions.reshape(-1, 2), sources])
    centre, half = (points.min(axis=0) + points.max(axis=0)) / 2, (points.max(axis=0) - points.min(axis=0)).max() / 2 + 10
    lo, hi = centre - half, centre + half  # a square view
    gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 120), np.linspace(lo[1], hi[1], 120))
    moving = field.has_source and (np.any(field.velocity) or field.spread_rate)
    fig, ax = plt.subplots(figsize=(7, 7))
    ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), aspect="equal", xlabel="x [m]", ylabel="y [m]")
    for o in scenario.mission.obstacles:
        ax.add_patch(plt.Circle(o.center, o.radius, color="grey", alpha=0.6))
    contours: list = []

    def draw_contours(t: float) -> None:
        for c in contours:
            c.remove()
        contours.clear()
        if field.has_source:
            contours.append(
                ax.contour(gx, gy, field.value(np.stack([gx, gy], axis=-1), t), levels=12, cmap="viridis", linewidths=0.6)
            )

    draw_contours(time[frames[0]])
    edges = np.array(scenario.mission.edges, dtype=int).reshape(-1, 2) - 1
    links = LineCollection([], colors="k", linewidths=0.5, alpha=0.5)
    trails = LineCollection([], linewidths=0.8, colors=[f"C{i % 10}" for i in range(scenario.n_agents)])
    ax.add_collection(links)
    ax.add_collection(trails)
    (dots,) = ax.plot([], [], "ko", ms=3)
    (source,) = ax.plot([], [], "r*", ms=14)
    title = ax.set_title("")

    def draw(k: int) -> list:
        i = frames[k]
        if moving:
            draw_contours(time[i])
        now = positions[i]
        trails.set_segments(list(positions[: i + 1].transpose(1, 0, 2)))
        links.set_segments(list(np.stack([now[edges[:, 0]], now[edges[:, 1]]], axis=1)))
        dots.set_data(now[:, 0], now[:, 1])
        if sources is not None:
            source.set_data([sources[k, 0]], [sources[k, 1]])
        title.set_text(f"{scenario.name}   t = {time[i]:6.1f} s")
        return [trails, links, dots, source, title]

    movie = animation.FuncAnimation(fig, draw, frames=len(frames), blit=False)
    writer = animation.PillowWriter(fps=fps) if kind == "gif" else animation.FFMpegWriter(fps=fps)
    movie.save(path, writer=writer, dpi=90, progress_callback=progress)
    plt.close(fig)
    return len(frames)

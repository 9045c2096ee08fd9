"""Pictures of an episode from its rosbag2 bag: the paper's Fig. 6/8 view, and an animation.

The picture shows the operational cost map (free white, operable shaded by cost, inoperable
black, unknown grey), the planners' arm reach layer (hatched: where the arm's body would meet
the cabinet), the memory-pool objects labelled with their inferred cost, the true object
outlines, the executed end-effector path and the targets. Everything is read back from
the bag, so a recorded episode can be drawn again later (``paip picture BAG``).
"""
from __future__ import annotations

import argparse
import pathlib
import sys
from dataclasses import dataclass, field

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation, colors  # noqa: E402

from paip_bringup.recording import read_bag  # noqa: E402

TOPICS = {'/paip/cost_map', '/paip/objects', '/paip/sim/ground_truth', '/paip/sim/episode',
          '/paip/ee_odom', '/paip/plan', '/paip/planner/arm_reach'}


@dataclass
class EpisodeTrace:
    """What the pictures need, in time order."""

    cost_maps: list[tuple[float, object]] = field(default_factory=list)
    ee_xy: list[tuple[float, float, float]] = field(default_factory=list)
    objects: object = None
    ground_truth: object = None
    episode: object = None
    plans: list[tuple[float, np.ndarray]] = field(default_factory=list)
    arm_reach: object = None


def load_trace(bag: pathlib.Path) -> EpisodeTrace:
    """Read a recorded episode."""
    trace = EpisodeTrace()
    for topic, stamp, msg in read_bag(bag, TOPICS):
        t = stamp * 1e-9
        if topic == '/paip/cost_map':
            trace.cost_maps.append((t, msg))
        elif topic == '/paip/ee_odom':
            trace.ee_xy.append((t, msg.pose.pose.position.x, msg.pose.pose.position.y))
        elif topic == '/paip/objects':
            trace.objects = msg
        elif topic == '/paip/sim/ground_truth':
            trace.ground_truth = msg
        elif topic == '/paip/sim/episode':
            trace.episode = msg
        elif topic == '/paip/planner/arm_reach':
            trace.arm_reach = msg
        elif topic == '/paip/plan':
            trace.plans.append((t, np.array([[p.pose.position.x, p.pose.position.y]
                                             for p in msg.poses])))
    return trace


def cost_image(grid) -> tuple[np.ndarray, list[float]]:
    """The map as a float image (nan unknown) and its extent in world metres."""
    data = np.asarray(grid.data, dtype=np.float32).reshape(grid.info.height, grid.info.width)
    data[data < 0] = np.nan
    ox, oy = grid.info.origin.position.x, grid.info.origin.position.y
    extent = [ox, ox + grid.info.width * grid.info.resolution,
              oy, oy + grid.info.height * grid.info.resolution]
    return data, extent


def cost_colormap() -> colors.Colormap:
    """White for free, a ramp for operable cost, black for inoperable, grey for unknown."""
    ramp = plt.get_cmap('YlOrRd')(np.linspace(0.15, 1.0, 99))
    table = np.vstack([[1, 1, 1, 1], ramp, [0, 0, 0, 1]])
    return colors.ListedColormap(table).with_extremes(bad=(0.75, 0.75, 0.75, 1.0))


def draw_arm_reach(ax, layer) -> None:
    """Hatch the cells the planners forbid because the arm's body would meet the cabinet."""
    image, extent = cost_image(layer)
    forbidden = np.nan_to_num(image) >= 100
    if not forbidden.any():
        return
    ax.contourf(forbidden.astype(float), levels=[0.5, 1.5], colors='none', hatches=['///'],
                origin='lower', extent=extent)
    ax.contour(forbidden.astype(float), levels=[0.5], colors='tab:gray', linewidths=0.8,
               origin='lower', extent=extent)
    ax.plot([], [], color='tab:gray', lw=0.8, label='arm reach limit (hatched: out of reach)')


def draw(ax, trace: EpisodeTrace, grid, until_s: float | None = None) -> None:
    """One frame: the cost map, objects, path so far and targets."""
    image, extent = cost_image(grid)
    ax.imshow(image, origin='lower', extent=extent, cmap=cost_colormap(), vmin=0, vmax=100,
              interpolation='nearest')
    if trace.arm_reach is not None:
        draw_arm_reach(ax, trace.arm_reach)
    if trace.ground_truth is not None:
        for obj in trace.ground_truth.objects:
            xs = [p.x for p in obj.footprint.points]
            ys = [p.y for p in obj.footprint.points]
            if xs:
                ax.fill(xs, ys, fill=False, ls='--', lw=0.8,
                        ec='tab:purple' if obj.fixed else 'tab:blue')
    if trace.objects is not None:
        for obj in trace.objects.objects:
            label = 'inop.' if not obj.operable and obj.sample_count else (
                f'{obj.operational_cost:.2f}' if obj.sample_count else '?')
            ax.annotate(label, (obj.centroid.x, obj.centroid.y), fontsize=7, ha='center')
    path = np.array([(x, y) for t, x, y in trace.ee_xy if until_s is None or t <= until_s])
    if len(path):
        ax.plot(path[:, 0], path[:, 1], '-', color='tab:green', lw=1.5, label='executed path')
        ax.plot(path[-1, 0], path[-1, 1], 'o', color='tab:green', ms=4)
    if trace.episode is not None:
        for index, target in enumerate(trace.episode.targets):
            ax.plot(target.x, target.y, '*', ms=12, color='red',
                    label='target' if index == 0 else None)
    ax.set_xlabel('x (m)')
    ax.set_ylabel('y (m)')
    ax.set_aspect('equal')


def save_picture(trace: EpisodeTrace, path: pathlib.Path, title: str = '') -> None:
    """The final state of the episode as a PNG."""
    if not trace.cost_maps:
        raise ValueError('the bag holds no cost map')
    fig, ax = plt.subplots(figsize=(6, 6))
    draw(ax, trace, trace.cost_maps[-1][1])
    ax.legend(loc='upper right', fontsize=7)
    ax.set_title(title or 'PaiP episode: operational cost map, objects, executed path')
    fig.colorbar(plt.cm.ScalarMappable(norm=colors.Normalize(0, 100), cmap=cost_colormap()),
                 ax=ax, label='operational cost (100 = inoperable)', shrink=0.8)
    fig.savefig(path, dpi=120, bbox_inches='tight')
    plt.close(fig)


def save_animation(trace: EpisodeTrace, path: pathlib.Path, frame_period_s: float = 1.0,
                   max_frames: int = 120) -> int:
    """The episode as a GIF, one frame per ``frame_period_s`` of sim time; returns frames."""
    if not trace.cost_maps or not trace.ee_xy:
        raise ValueError('the bag holds no cost map or no end-effector motion')
    t0, t1 = trace.ee_xy[0][0], trace.ee_xy[-1][0]
    times = np.append(np.arange(t0, t1, frame_period_s)[:max_frames - 1], t1)  # ends at the end
    stamps = np.array([t for t, _ in trace.cost_maps])
    fig, ax = plt.subplots(figsize=(5, 5))

    def frame(i: int):
        ax.clear()
        index = max(0, int(np.searchsorted(stamps, times[i], side='right')) - 1)
        draw(ax, trace, trace.cost_maps[index][1], until_s=times[i])
        ax.set_title(f't = {times[i] - t0:.1f} s (sim)')

    movie = animation.FuncAnimation(fig, frame, frames=len(times))
    movie.save(path, writer=animation.PillowWriter(fps=4))
    plt.close(fig)
    return len(times)


def main(argv: list[str] | None = None) -> int:
    """``paip picture BAG --out DIR``: draw a recorded episode again."""
    parser = argparse.ArgumentParser(prog='paip picture', description=__doc__.splitlines()[0])
    parser.add_argument('bag', type=pathlib.Path)
    parser.add_argument('--out', type=pathlib.Path, default=pathlib.Path('.'))
    parser.add_argument('--no-animation', action='store_true')
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    trace = load_trace(args.bag)
    save_picture(trace, args.out / 'episode.png')
    print(f'wrote {args.out / "episode.png"}')
    if not args.no_animation:
        frames = save_animation(trace, args.out / 'episode.gif')
        print(f'wrote {args.out / "episode.gif"} ({frames} frames)')
    return 0


if __name__ == '__main__':
    sys.exit(main())

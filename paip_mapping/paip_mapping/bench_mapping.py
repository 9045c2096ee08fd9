"""Benchmark `paip bench-mapping --out DIR`: GridTopoNet inference and the cost map's rate.

1. Inference at the production size (100 x 100), one CPU thread, for the shipped 8-32 weights:
   eager, eager under inference_mode, traced + frozen (BatchNorm folded), and the production
   Predictor (frozen + channels_last); median and p99 of `--runs` calls each.
2. build_cost_map alone (numpy) on a realistic observation, median and p99.
3. The running graph: the installed `cost_map` executable in an isolated domain, fed an observed
   grid at `--grid-rate-hz` and a pool of objects; the receive rate and inter-arrival p99 of
   /paip/cost_map over `--seconds`.
Writes DIR/bench_mapping.json and prints it.
"""
from __future__ import annotations

import argparse
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from paip_mapping.cost_model import PoolObject, build_cost_map
from paip_mapping.evaluate import write_report
from paip_mapping.inference import Predictor, default_weights, load_model
from paip_mapping.map_generator import STREAM_EVAL, map_rng, random_sample
from paip_mapping.synthetic import DEFAULT_GEOMETRY


def _stats(times_ms: list[float] | np.ndarray) -> dict[str, float]:
    times = np.asarray(times_ms)
    return {'median_ms': float(np.median(times)), 'p99_ms': float(np.percentile(times, 99)),
            'runs': int(times.size)}


def _time(call, runs: int, desc: str) -> dict[str, float]:
    for _ in range(10):
        call()
    times = []
    for _ in tqdm(range(runs), desc=desc, leave=False):
        start = time.perf_counter()
        call()
        times.append((time.perf_counter() - start) * 1e3)
    return _stats(times)


def observation(seed: int = 0) -> tuple[np.ndarray, list[PoolObject]]:
    """A realistic observed grid and memory pool.

    Grid: -1 unseen, 100 seen surface, 0 seen free in front. Pool: footprints are the bounding
    boxes of each object's seen cells (what the pool knows).
    """
    sample = random_sample(map_rng(seed, STREAM_EVAL))
    grid = np.full(sample.observed.shape, -1, dtype=np.int8)
    grid[:10] = 0
    grid[sample.observed > 0] = 100
    g = DEFAULT_GEOMETRY
    pool = []
    for k in range(1, int(sample.labels.max()) + 1):
        rows, cols = np.nonzero((sample.labels == k) & (sample.observed > 0))
        if rows.size == 0:
            continue
        corners = np.array([[cols.min(), rows.min()], [cols.max() + 1, rows.min()],
                            [cols.max() + 1, rows.max() + 1], [cols.min(), rows.max() + 1]])
        xy = corners * g.resolution + [g.origin_x, g.origin_y]
        pool.append(PoolObject(k, xy, np.array([40.0 * k, 20.0, 1.0]), 2, k % 5 != 0))
    return grid, pool


def bench_inference(runs: int) -> dict[str, dict]:
    """Variants of 8-32 inference at 100 x 100 on one thread."""
    torch.set_num_threads(1)
    model = load_model(default_weights('8-32'))
    grid, _ = observation()
    x = torch.from_numpy((grid == 100).astype(np.float32))[None, None]
    out: dict[str, dict] = {}
    with torch.no_grad():
        out['eager_no_grad'] = _time(lambda: model(x), runs, 'eager')
    with torch.inference_mode():
        out['eager_inference_mode'] = _time(lambda: model(x), runs, 'inference_mode')
        with warnings.catch_warnings():
            warnings.simplefilter('ignore')  # tracer and jit deprecation warnings
            frozen = torch.jit.freeze(torch.jit.trace(model, x, check_trace=False))
        out['traced_frozen'] = _time(lambda: frozen(x), runs, 'frozen')
    predictor = Predictor(model, threads=1)
    out['predictor_frozen_channels_last'] = _time(lambda: predictor.predict(grid), runs,
                                                  'predictor')
    return out


def bench_cost_model(runs: int) -> dict[str, float]:
    """build_cost_map on a prediction of the shipped weights, with the observation's pool."""
    grid, pool = observation()
    predicted = Predictor(load_model(default_weights('8-32'))).predict(grid)
    return _time(lambda: build_cost_map(grid, predicted, pool, DEFAULT_GEOMETRY), runs,
                 'cost model')


def bench_graph(seconds: float, grid_rate_hz: float) -> dict[str, float]:
    """Receive rate of /paip/cost_map from the installed node, fed grids at grid_rate_hz.

    Each fed grid carries a fresh stamp (the probe's wall clock, which the node copies into the
    cost map), so the latency from publishing a grid to receiving its cost map is measured too.
    """
    from domain_coordinator import domain_id as reserve_domain_id
    from nav_msgs.msg import OccupancyGrid
    from paip_bringup.testing import RosGraph
    from paip_msgs.msg import ObjectArray

    from paip_mapping.cost_map_node import LATCHED
    from paip_mapping.synthetic import box_object, grid_msg, object_array

    arrivals: list[tuple[float, float]] = []  # (receive time, stamp), wall clock s

    def on_map(m: OccupancyGrid) -> None:
        arrivals.append((time.time(), m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec))

    with reserve_domain_id() as domain, tempfile.TemporaryDirectory() as logs:
        graph = RosGraph(domain, Path(logs))
        try:
            graph.start_executable('paip_mapping', 'cost_map')
            grids = graph.publisher(OccupancyGrid, '/paip/observed_grid', LATCHED)
            pool = graph.publisher(ObjectArray, '/paip/objects', LATCHED)
            graph.node.create_subscription(OccupancyGrid, '/paip/cost_map', on_map, LATCHED)
            graph.wait_for_subscribers('/paip/observed_grid', timeout=60.0)
            pool.publish(object_array([box_object(1, (0.4, 0.2), (0.45, 0.25), (50, 50, 2))]))
            msg = grid_msg(observation()[0])
            grids.publish(msg)
            graph.wait_until(lambda: len(arrivals) > 0, 30.0, 'the first cost map')
            start = time.monotonic()
            count0 = len(arrivals)
            next_grid = start
            while time.monotonic() - start < seconds:
                now = time.monotonic()
                if grid_rate_hz > 0 and now >= next_grid:
                    stamp = time.time()
                    msg.header.stamp.sec = int(stamp)
                    msg.header.stamp.nanosec = int((stamp - int(stamp)) * 1e9)
                    grids.publish(msg)
                    next_grid += 1.0 / grid_rate_hz
                time.sleep(0.002)
            elapsed = time.monotonic() - start
            window = arrivals[count0:]
        finally:
            graph.close()
    result = {'seconds': elapsed, 'grid_rate_hz': grid_rate_hz, 'received': len(window),
              'cost_map_rate_hz': len(window) / elapsed}
    first_seen: dict[float, float] = {}
    for received, stamp in window:
        first_seen.setdefault(stamp, received)
    if grid_rate_hz > 0 and first_seen:
        latency = [(received - stamp) * 1e3 for stamp, received in first_seen.items()]
        result.update({'grids_answered': len(first_seen),
                       'latency_median_ms': float(np.median(latency)),
                       'latency_p99_ms': float(np.percentile(latency, 99))})
    return result


def main(argv: list[str] | None = None) -> int:
    """Entry point of `paip bench-mapping`."""
    parser = argparse.ArgumentParser(prog='paip bench-mapping', description=__doc__.split(
        '\n')[0])
    parser.add_argument('--out', type=Path, required=True, help='output folder')
    parser.add_argument('--runs', type=int, default=300, help='timed calls per variant')
    parser.add_argument('--seconds', type=float, default=10.0, help='graph measurement time')
    parser.add_argument('--grid-rate-hz', type=float, default=20.0,
                        help='observed grids fed per second (0: only the timer publishes)')
    parser.add_argument('--skip-graph', action='store_true', help='only the in-process parts')
    args = parser.parse_args(argv)
    result = {'inference_100x100_1_thread': bench_inference(args.runs),
              'cost_model_100x100': bench_cost_model(args.runs), 'torch': torch.__version__}
    if not args.skip_graph:
        result['graph_timer_only'] = bench_graph(args.seconds, 0.0)
        result['graph_fed_grids'] = bench_graph(args.seconds, args.grid_rate_hz)
    write_report(args.out / 'bench_mapping.json', result)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

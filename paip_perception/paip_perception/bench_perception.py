"""`paip bench-perception`: push a seeded set of objects in the simulated cabinet, score theta.

Each object stands alone in the cabinet, centred on the line the arm pushes along (+y from
its home pose, so the push goes through the centre and does not turn it). The bridge's
SimBridge runs in-process (no ROS: the same physics and e-skin as the node, many times
faster). The arm approaches, and from the first touch its impedance reference advances at a
varying speed, v_ref = v0 + v1 sin(2 pi t / period), which excites dx (k), dx_dot (c) and
the friction sign term (f) separately. Every physics step feeds the perception core the EE
state and the tactile frame, every fourth step a proximity scan, exactly as the node would.
The push ends after push_time_s, when the object has been pushed push_distance_m, when the
estimator proves the object inoperable (stall), or at stop_force_n (a safety stop below the
simulator's damage limit).

Writes DIR/objects.jsonl (one line per object) and DIR/summary.json, and prints the summary.
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
import time
from dataclasses import dataclass

import numpy as np

from paip_perception.estimator import EstimatorConfig
from paip_perception.frames import EeState
from paip_perception.interaction import InteractionConfig
from paip_perception.input_checks import check_proximity, check_tactile
from paip_perception.perception_core import PerceptionCore
from paip_perception.workspace import Workspace


@dataclass(frozen=True)
class PushPlan:
    """The scripted push (see the module docstring)."""

    approach_speed_m_s: float = 0.08
    mean_speed_m_s: float = 0.035
    speed_swing_m_s: float = 0.03
    period_s: float = 1.0
    push_time_s: float = 4.0
    push_distance_m: float = 0.12
    stop_force_n: float = 60.0
    stiffness_n_m: float = 1000.0
    damping_n_s_m: float = 60.0
    contact_force_n: float = 0.3
    object_y_m: float = 0.27
    proximity_every: int = 4


def make_object(rng: np.random.Generator, index: int, plan: PushPlan, fixed_probability: float):
    """One seeded object on the push line: a box or a cylinder, theta from the bridge's law."""
    from paip_sim_bridge.scenario import (ESTIMATOR_THETA_RANGE, INOPERABLE_PROBABILITY,
                                          THETA_MAX, ObjectSpec, draw_theta)
    theta, mass = draw_theta(rng, INOPERABLE_PROBABILITY, ESTIMATOR_THETA_RANGE)
    fixed = bool(rng.random() < fixed_probability)
    if fixed:
        theta = list(THETA_MAX)
    height = float(rng.uniform(0.15, 0.17))
    if rng.random() < 0.5:
        half = float(rng.uniform(0.03, 0.045))
        dims, shape = [2 * half, 2 * half, height], 'box'
    else:
        half = float(rng.uniform(0.03, 0.045))
        dims, shape = [half, height], 'cylinder'
    # heavy enough not to tip over its front edge when friction holds its base
    mass = max(mass, 1.5 * theta[2] * 0.10 / (9.81 * half))
    return ObjectSpec(id=index + 1, shape=shape, xy=[0.575, plan.object_y_m + half], yaw=0.0,
                      dims=dims, mass_kg=round(mass, 4), theta=[float(t) for t in theta],
                      fixed=fixed), half


def push_one(sim, spec, plan: PushPlan, core: PerceptionCore, workspace: Workspace) -> dict:
    """Run one push and return the result line of this object."""
    from paip_sim_bridge.scenario import Scenario
    sim.load_scenario(Scenario(seed=spec.id, objects=[spec], targets=[[0.575, 0.5, 0.1]]))
    core.reset()
    ee = sim.ee_state()
    target = ee.position.copy()
    start_t = sim.sim_time_s
    touch_t = None
    start_y = None
    max_force = 0.0
    steps = 0
    max_steps = int((2.5 + plan.push_time_s) / sim.dt)
    stop = 'time'
    while steps < max_steps:
        t = sim.sim_time_s
        if touch_t is None:
            target[1] += plan.approach_speed_m_s * sim.dt
        else:
            tp = t - touch_t
            target[1] += (plan.mean_speed_m_s + plan.speed_swing_m_s
                          * math.sin(2 * math.pi * tp / plan.period_s)) * sim.dt
        sim.set_command(sim.arm.impedance_torques(target, plan.stiffness_n_m,
                                                  plan.damping_n_s_m, force_limit_n=80.0))
        sim.step()
        steps += 1
        t = sim.sim_time_s
        ee = sim.ee_state()
        core.on_ee(EeState(t, ee.position, ee.linear_velocity, ee.angular_velocity))
        tact = sim.tactile()
        elements = [(int(u), True, p, n, float(f), link) for u, p, n, f, link in
                    zip(tact.unit_ids, tact.points, tact.normals, tact.forces_n,
                        tact.link_names)]
        frame, _ = check_tactile(t, elements, workspace)
        core.on_tactile(frame)
        if steps % plan.proximity_every == 0:
            prox = sim.proximity()
            scan, _ = check_proximity(t, prox.unit_ids, prox.origins, prox.directions,
                                      prox.ranges, prox.min_range_m, prox.max_range_m,
                                      workspace)
            if scan is not None:
                core.on_proximity(scan)
        force = float(tact.forces_n.sum()) if len(tact.forces_n) else 0.0
        max_force = max(max_force, force)
        if touch_t is None and force > plan.contact_force_n:
            touch_t, start_y = t, ee.position[1]
        if touch_t is None:
            continue
        if any(o.estimator.stalled for o in core.pool.objects.values()):
            stop = 'stall'
            break
        if force > plan.stop_force_n:
            stop = 'force'
            break
        if ee.position[1] - start_y > plan.push_distance_m:
            stop = 'distance'
            break
        if t - touch_t > plan.push_time_s:
            break
    return summarise(spec, core, touch_t, start_t, sim.sim_time_s, max_force, stop)


def summarise(spec, core: PerceptionCore, touch_t, start_t, end_t, max_force, stop) -> dict:
    """The result line: the pool object with the most contact evidence stands for the object."""
    objs = list(core.pool.objects.values())
    touched = [o for o in objs if o.touched]
    line = {'id': spec.id, 'shape': spec.shape, 'mass_kg': spec.mass_kg,
            'fixed': spec.fixed, 'true_theta': list(spec.theta),
            'true_operable': spec.operable(), 'pool_objects': len(objs),
            'max_force_n': round(max_force, 3), 'stop': stop,
            'touched': touch_t is not None}
    if not touched:
        line.update(estimated_theta=None, estimated_operable=True, samples=0,
                    sim_time_to_converge_s=None, state=0, trace=None)
        return line
    obj = max(touched, key=lambda o: (o.estimator.samples + o.contact_count))
    est = obj.estimator
    done_t = est.converge_time_s
    if est.stalled and done_t is None:
        done_t = est.stall_time_s if est.stall_time_s is not None else end_t
    line.update(
        estimated_theta=[round(float(v), 4) for v in est.reported_theta()],
        estimated_operable=not est.inoperable, samples=est.samples,
        rejected=est.rejected, stalled=est.stalled, converged=est.converged,
        state=obj.state, trace=round(est.trace, 4),
        sim_time_to_converge_s=None if done_t is None else round(done_t - touch_t, 4),
        push_time_s=round(end_t - touch_t, 4))
    return line


def _errors(lines: list[dict], prefix: str) -> dict:
    """Median / p90 relative and median absolute error per component, share within 25 %."""
    out: dict = {}
    if not lines:
        return out
    for i, name in enumerate(('k', 'c', 'f')):
        true = np.array([ln['true_theta'][i] for ln in lines])
        est = np.array([ln['estimated_theta'][i] for ln in lines])
        rel = np.abs(est - true) / true
        out[f'{prefix}{name}_rel_error_median'] = round(float(np.median(rel)), 4)
        out[f'{prefix}{name}_rel_error_p90'] = round(float(np.percentile(rel, 90)), 4)
        out[f'{prefix}{name}_abs_error_median'] = round(float(np.median(np.abs(est - true))), 4)
        out[f'{prefix}{name}_within_25pct'] = round(float(np.mean(rel <= 0.25)), 4)
    return out


def _classification(lines: list[dict]) -> dict:
    """Accuracy of the operable / inoperable decision and its two kinds of error."""
    return {'objects': len(lines),
            'operable_accuracy': round(float(np.mean(
                [ln['estimated_operable'] == ln['true_operable'] for ln in lines])), 4),
            'true_operable': sum(ln['true_operable'] for ln in lines),
            'false_inoperable': sum(ln['true_operable'] and not ln['estimated_operable']
                                    for ln in lines),
            'false_operable': sum(not ln['true_operable'] and ln['estimated_operable']
                                  for ln in lines),
            'operable_converged': sum(ln['true_operable'] and bool(ln.get('converged'))
                                      for ln in lines)}


def summary_of(lines: list[dict], wall_s: float) -> dict:
    """Classification, per-component errors, convergence times, and all of it by shape.

    Errors are given over the converged operable objects and over every touched operable one.
    """
    out = _classification(lines)
    out['wall_time_s'] = round(wall_s, 1)
    operable = [ln for ln in lines if ln['true_operable'] and ln['estimated_theta']]
    out.update(_errors([ln for ln in operable if ln.get('converged')], 'converged_'))
    out.update(_errors(operable, 'all_operable_'))
    conv = [ln['sim_time_to_converge_s'] for ln in lines
            if ln.get('sim_time_to_converge_s') is not None]
    if conv:
        out['sim_time_to_converge_s_median'] = round(float(np.median(conv)), 3)
        out['sim_time_to_converge_s_p99'] = round(float(np.percentile(conv, 99)), 3)
    stalls = [ln['sim_time_to_converge_s'] for ln in lines if ln.get('stalled')]
    if stalls:
        out['sim_time_to_stall_s_median'] = round(float(np.median(stalls)), 3)
        out['stall_force_n_max'] = round(max(ln['max_force_n'] for ln in lines
                                             if ln.get('stalled')), 2)
    out['by_shape'] = {}
    for shape in sorted({ln['shape'] for ln in lines}):
        group = [ln for ln in lines if ln['shape'] == shape]
        entry = _classification(group)
        entry.update(_errors([ln for ln in group if ln['true_operable']
                              and ln['estimated_theta']], 'all_operable_'))
        out['by_shape'][shape] = entry
    return out


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    ap = argparse.ArgumentParser(prog='paip bench-perception', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--objects', type=int, default=50, help='objects to push (default 50)')
    ap.add_argument('--seed', type=int, default=0, help='seed of the object set')
    ap.add_argument('--out', type=pathlib.Path, required=True, help='output folder')
    ap.add_argument('--fixed-probability', type=float, default=0.15,
                    help='share of objects fixed to the shelf (default 0.15)')
    ap.add_argument('--force-noise-n', type=float, default=0.2,
                    help='skin force noise std, N (default 0.2)')
    ap.add_argument('--trace-conf', type=float, default=EstimatorConfig.trace_conf,
                    help='T_conf (default %(default)s)')
    ap.add_argument('--direction-mode', default='onset', choices=('onset', 'current'),
                    help='push direction of the pairs: fixed at contact onset, or the current'
                    ' contact normal (default %(default)s)')
    ap.add_argument('--stall-force-n', type=float, default=EstimatorConfig.stall_force_n,
                    help='stall bound constant, N (default %(default)s)')
    ap.add_argument('--bound-min-samples', type=int, default=EstimatorConfig.bound_min_samples,
                    help='pairs the lower bound needs to prove a limit (1: no floor; default '
                    '%(default)s)')
    args = ap.parse_args(argv)
    from tqdm import tqdm

    from paip_sim_bridge.bridge_core import BridgeConfig, SimBridge
    from paip_sim_bridge.scenario import Scenario
    args.out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(args.seed)
    plan = PushPlan()
    workspace = Workspace()
    est_cfg = EstimatorConfig(force_noise_std_n=max(args.force_noise_n, 0.05),
                              trace_conf=args.trace_conf, stall_force_n=args.stall_force_n,
                              bound_min_samples=args.bound_min_samples)
    core = PerceptionCore(workspace, estimator_config=est_cfg,
                          interaction_config=InteractionConfig(direction_mode=args.direction_mode))
    sim = SimBridge(BridgeConfig(tactile_noise_n=args.force_noise_n, noise_seed=args.seed),
                    Scenario(targets=[[0.575, 0.5, 0.1]]))
    lines = []
    start = time.perf_counter()
    try:
        with open(args.out / 'objects.jsonl', 'w') as out:
            for i in tqdm(range(args.objects), desc='bench-perception', file=sys.stderr):
                spec, _ = make_object(rng, i, plan, args.fixed_probability)
                line = push_one(sim, spec, plan, core, workspace)
                lines.append(line)
                out.write(json.dumps(line) + '\n')
                out.flush()
    finally:
        sim.close()
    summary = summary_of(lines, time.perf_counter() - start)
    summary.update(seed=args.seed, fixed_probability=args.fixed_probability,
                   force_noise_n=args.force_noise_n, trace_conf=args.trace_conf,
                   direction_mode=args.direction_mode,
                   stall_force_n=args.stall_force_n)
    with open(args.out / 'summary.json', 'w') as f:
        json.dump(summary, f, indent=2)
    print(json.dumps(summary, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())

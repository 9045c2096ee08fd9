"""Turn the bridge's numpy readings into ROS messages, filling arrays from buffers.

Filling large array fields element by element from Python lists is slow in rclpy; assigning
``array.array`` built from numpy bytes is many times faster (shared/notes/ros2-from-pypi.md).
"""
from __future__ import annotations

import array

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, Point32, Polygon, Pose, Quaternion, Vector3
from nav_msgs.msg import Odometry
from paip_msgs.msg import (
    EpisodeStatus,
    InteractionObject,
    ObjectArray,
    ProximityArray,
    TactileArray,
    TactileElement,
)
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from paip_sim_bridge.arm import EEState
from paip_sim_bridge.bridge_core import JointState as BridgeJointState
from paip_sim_bridge.bridge_core import ObjectState
from paip_sim_bridge.episode import EpisodeSnapshot
from paip_sim_bridge.eskin import ProximityReading, TactileReading

FRAME = 'world'
EE_FRAME = 'ee'


def f64(values: np.ndarray) -> array.array:
    """float64[] field from a numpy array."""
    out = array.array('d')
    out.frombytes(np.ascontiguousarray(values, dtype=np.float64).tobytes())
    return out


def f32(values: np.ndarray) -> array.array:
    """float32[] field from a numpy array."""
    out = array.array('f')
    out.frombytes(np.ascontiguousarray(values, dtype=np.float32).tobytes())
    return out


def u32(values: np.ndarray) -> array.array:
    """uint32[] field from a numpy array."""
    out = array.array('I')
    out.frombytes(np.ascontiguousarray(values, dtype=np.uint32).tobytes())
    return out


def stamp(sim_time_s: float) -> Time:
    """Sim time as a ROS time stamp."""
    ns = int(round(sim_time_s * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def clock(t: Time) -> Clock:
    """/clock message."""
    return Clock(clock=t)


def joint_state(t: Time, state: BridgeJointState) -> JointState:
    """/joint_states message (effort: the torques applied in the last step)."""
    msg = JointState()
    msg.header.stamp = t
    msg.name = state.names
    msg.position = f64(state.position)
    msg.velocity = f64(state.velocity)
    msg.effort = f64(state.effort)
    return msg


def ee_odometry(t: Time, ee: EEState) -> Odometry:
    """/paip/ee_odom: control point pose and twist, both in world."""
    msg = Odometry()
    msg.header.stamp = t
    msg.header.frame_id = FRAME
    msg.child_frame_id = EE_FRAME
    p, q = ee.position, ee.orientation
    msg.pose.pose.position = Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))
    msg.pose.pose.orientation = Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]),
                                           w=float(q[3]))
    v, w = ee.linear_velocity, ee.angular_velocity
    msg.twist.twist.linear = Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))
    msg.twist.twist.angular = Vector3(x=float(w[0]), y=float(w[1]), z=float(w[2]))
    return msg


def proximity(t: Time, reading: ProximityReading) -> ProximityArray:
    """/paip/proximity from one cast."""
    msg = ProximityArray()
    msg.header.stamp = t
    msg.header.frame_id = FRAME
    msg.unit_ids = u32(reading.unit_ids)
    msg.origins = f32(reading.origins.ravel())
    msg.directions = f32(reading.directions.ravel())
    msg.ranges = f32(reading.ranges)
    msg.min_range_m = float(reading.min_range_m)
    msg.max_range_m = float(reading.max_range_m)
    return msg


def tactile(t: Time, reading: TactileReading) -> TactileArray:
    """/paip/tactile: the units in contact."""
    msg = TactileArray()
    msg.header.stamp = t
    msg.header.frame_id = FRAME
    msg.unit_count = int(reading.unit_count)
    elements = []
    for i, unit in enumerate(reading.unit_ids):
        p, n = reading.points[i], reading.normals[i]
        elements.append(TactileElement(
            unit_id=int(unit), link_name=reading.link_names[i], in_contact=True,
            contact_point=Point(x=float(p[0]), y=float(p[1]), z=float(p[2])),
            normal=Vector3(x=float(n[0]), y=float(n[1]), z=float(n[2])),
            normal_force_n=float(reading.forces_n[i])))
    msg.elements = elements
    return msg


def ground_truth(t: Time, objects: list[ObjectState]) -> ObjectArray:
    """/paip/sim/ground_truth: true pose, footprint and theta of every object."""
    msg = ObjectArray()
    msg.header.stamp = t
    msg.header.frame_id = FRAME
    out = []
    for o in objects:
        p, q = o.position, o.orientation
        centroid = o.footprint.mean(axis=0)
        out.append(InteractionObject(
            id=int(o.id), state=InteractionObject.MODELLED, shape=o.shape,
            pose=Pose(position=Point(x=float(p[0]), y=float(p[1]), z=float(p[2])),
                      orientation=Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]),
                                             w=float(q[3]))),
            centroid=Point(x=float(centroid[0]), y=float(centroid[1]), z=0.0),
            footprint=Polygon(points=[Point32(x=float(x), y=float(y), z=0.0)
                                      for x, y in o.footprint]),
            theta=np.asarray(o.theta, dtype=np.float64),
            covariance=np.zeros(9), trace=0.0, sample_count=0,
            operable=bool(o.operable), fixed=bool(o.fixed),
            operational_cost=float(o.operational_cost)))
    msg.objects = out
    return msg


def episode(t: Time, snap: EpisodeSnapshot) -> EpisodeStatus:
    """/paip/sim/episode."""
    msg = EpisodeStatus()
    msg.header.stamp = t
    msg.header.frame_id = FRAME
    msg.episode = int(snap.episode)
    msg.seed = int(snap.seed) & 0xFFFFFFFF
    msg.targets = [Point(x=float(x), y=float(y), z=float(z)) for x, y, z in snap.targets]
    msg.targets_reached = [bool(r) for r in snap.targets_reached]
    msg.tolerance_m = float(snap.tolerance_m)
    d = snap.distance_to_target_m
    msg.distance_to_target_m = float(d) if np.isfinite(d) else -1.0
    msg.success = bool(snap.success)
    msg.catastrophic = bool(snap.catastrophic)
    msg.events = list(snap.events)
    msg.max_contact_force_n = float(snap.max_contact_force_n)
    msg.sim_time_s = float(snap.sim_time_s)
    return msg


def bridge_status(mode: str, episode_index: int, steps: int, sim_time_s: float,
                  lockstep_timeouts: int, lockstep_resyncs: int) -> DiagnosticStatus:
    """The `sim_bridge` /diagnostics status (paip_bringup.episode reads it by this name).

    The counts run from the episode's start: a time-out is a step with the hold while a
    controller was up (its answer came late or never); a resync, a wait after a late answer
    that expired (the controller missed a state). Either means some commands were applied a
    step after the state they answer, so an episode with none ran in step.
    """
    status = DiagnosticStatus(name='sim_bridge', hardware_id='paip_sim')
    out_of_step = lockstep_timeouts > 0 or lockstep_resyncs > 0
    status.level = DiagnosticStatus.WARN if out_of_step else DiagnosticStatus.OK
    status.message = 'lockstep time-outs this episode' if out_of_step else 'ok'
    values = {'mode': mode, 'episode': str(episode_index), 'steps': str(steps),
              'sim_time_s': f'{sim_time_s:.4f}', 'lockstep_timeouts': str(lockstep_timeouts),
              'lockstep_resyncs': str(lockstep_resyncs)}
    status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
    return status

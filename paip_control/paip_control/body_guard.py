"""Keeping the arm's body off the cabinet while it moves: a repulsive torque, every cycle.

The planners' arm reach layer (reachability.py) keeps the end effector where the arm at rest
clears the cabinet, but the arm is not at rest while it pushes: the null-space posture is soft
(10 N m/rad), and the reaction of a 20 N push swings the elbow sideways. In the E4 runs of
2026-12-15 that put lbr_iiwa_link_4 on the right wall at 171.8 N (damage limit 80 N) with the
end effector on a clear path. The skin cannot help in time: its elbow units sense contact,
not proximity, and by then it is the impact.

So the law gets Khatib's obstacle potential (O. Khatib, "Real-time obstacle avoidance for
manipulators and mobile robots", 1986) on the arm's point nearest the cabinet, from the
measured joint state: within ``activation_distance_m`` of a wall, back or top, a force
``stiffness_n_m * (activation_distance_m - d)`` (clamped to ``max_force_n``) pushes that point
away along the normal, applied as tau = J_p(q)^T F with J_p the Jacobian of the point. A plain
spring rather than Khatib's 1/d form: its force is bounded, so it cannot fight the end
effector's impedance harder than the skin's force limit would let a push. The clearance query
uses the controller's own model client (one closest-points query per cabinet box, a few
hundred microseconds), so no simulator state is read: on a real arm the same code runs on the
measured q and the known cabinet.

A damper ``damping_ns_m * closing speed`` adds to the spring, and from ``braking_distance_m``
(5 cm) in it acts alone, before the spring does: a held arm's self-motion can snap the elbow
from beyond the spring's 2 cm to the wall in 0.1 s (E3 9 s5, replayed in-process), and no 15 N
spring stops 6 to 25 kg at 0.3 m/s within 1 cm. One-sided (it never pulls the body back) and
zero at rest, so the rest postures the reach layer allows and slow presses by a wall keep
what they had.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from paip_control.kinematics import ArmModel
from paip_control.reachability import ArmClearance, BodyProximity


@dataclass(frozen=True)
class BodyGuardConfig:
    """Shape of the potential (activation_distance_m 0: the guard is off)."""

    activation_distance_m: float = 0.02
    stiffness_n_m: float = 1000.0
    damping_ns_m: float = 100.0
    max_force_n: float = 15.0
    braking_distance_m: float = 0.05  # the damper alone acts from here in (<= activation: off)


@dataclass(frozen=True)
class BodyRepulsion:
    """The guard's torque this cycle and what it is answering."""

    tau: np.ndarray                  # (n,) N m
    force_n: float                   # magnitude of the repulsive force, N (0: inactive)
    nearest: BodyProximity | None    # the arm's point nearest the cabinet within reach


class BodyGuard:
    """Repulsion of the arm's nearest point from the cabinet (see the module docstring)."""

    def __init__(self, clearance: ArmClearance, config: BodyGuardConfig) -> None:
        self.clearance = clearance
        self.config = config

    @property
    def model(self) -> ArmModel:
        """The arm model the clearance is measured with."""
        return self.clearance.model

    def repulsion(self, q: np.ndarray, qd: np.ndarray) -> BodyRepulsion:
        """The torque at (q, qd); the model must have been set to q (``model.state`` does)."""
        cfg = self.config
        zero = np.zeros(self.model.dof)
        if cfg.activation_distance_m <= 0.0:
            return BodyRepulsion(zero, 0.0, None)
        reach_m = max(cfg.activation_distance_m, cfg.braking_distance_m)
        nearest = self.clearance.closest_point(reach_m)
        if nearest is None or nearest.link < 0 or nearest.distance_m >= reach_m:
            return BodyRepulsion(zero, 0.0, nearest)   # the base (-1) is fixed: nothing to do
        jac = self.model.point_jacobian(q, nearest.link, nearest.point)
        closing_m_s = -float(nearest.normal @ (jac @ np.asarray(qd, dtype=float)))
        spring = cfg.stiffness_n_m * max(0.0, cfg.activation_distance_m - nearest.distance_m)
        magnitude = float(np.clip(spring + cfg.damping_ns_m * closing_m_s, 0.0,
                                  cfg.max_force_n))
        if magnitude <= 0.0:
            return BodyRepulsion(zero, 0.0, nearest)
        return BodyRepulsion(jac.T @ (magnitude * nearest.normal), magnitude, nearest)

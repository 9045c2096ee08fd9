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

The damper is 400 N s/m and the clamp 30 N (since 2026-12-25; 100 and 15 before): a bag of E3 14
s31 recorded that day ended with the elbow on the left wall at 208.7 N, after joint 1 swung 0.2 rad
with the end effector nearly still, the elbow from 5.6 cm to the wall in 2 s and its last 2.9 cm in
0.25 s, the guard at its 15 N clamp. Replayed in-process six times (plans shifted 0 to 34 ms) the
old guard came within 1.2 to 7.8 mm; 400 N s/m clamped at 30 N kept 11.3 to 11.8 mm and never made
the task yield, while 250 N s/m at 15 N (a catastrophe in 6) or 100 N s/m at 30 N (down to 3.0 mm)
did not. A damper brakes and never holds, so the larger clamp does not fight a push at rest; what
it stops is the snap (test_body_guard's shoves of 20 N for 0.5 s and 30 N for 0.3 s, each of which
put the elbow on the wall at 232 and 352 N before, now stop 16 and 17 mm short). Its rate is capped
by the point's effective mass along the normal, ``damping_rate_limit_1_s`` times m_eff: the flange
near the back panel moves like 1.1 kg, where 400 N s/m explicit damping, a step late, would ring
(dt c / m 1.5); at the elbow (6 to 8 kg) the cap is above 400.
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
    damping_ns_m: float = 400.0
    max_force_n: float = 30.0
    braking_distance_m: float = 0.05  # the damper alone acts from here in (<= activation: off)
    damping_rate_limit_1_s: float = 72.0  # damper at most this x the point's effective mass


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

    def repulsion(self, q: np.ndarray, qd: np.ndarray,
                  mass: np.ndarray | None = None) -> BodyRepulsion:
        """The torque at (q, qd); the model must have been set to q (``model.state`` does).

        ``mass``: M(q) where the caller has it (the controller's ArmState), else computed.
        """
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
        damping = self._damping(q, jac, nearest.normal, mass)
        magnitude = float(np.clip(spring + damping * closing_m_s, 0.0, cfg.max_force_n))
        if magnitude <= 0.0:
            return BodyRepulsion(zero, 0.0, nearest)
        return BodyRepulsion(jac.T @ (magnitude * nearest.normal), magnitude, nearest)

    def _damping(self, q: np.ndarray, jac: np.ndarray, normal: np.ndarray,
                 mass: np.ndarray | None) -> float:
        """damping_ns_m, capped at damping_rate_limit_1_s times the effective mass along normal.

        m_eff = 1 / (n^T J M^-1 J^T n) is what the point weighs when pushed along n; an explicit
        damper applied a step late rings once dt c / m_eff nears 1 (module docstring).
        """
        cfg = self.config
        if cfg.damping_rate_limit_1_s <= 0.0:
            return cfg.damping_ns_m
        m = self.model.mass_matrix(q) if mass is None else mass
        direction = jac.T @ normal
        mobility = float(direction @ np.linalg.solve(m, direction))
        if mobility <= 0.0:
            return cfg.damping_ns_m
        return min(cfg.damping_ns_m, cfg.damping_rate_limit_1_s / mobility)

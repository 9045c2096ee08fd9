"""Recursive least squares for theta = [k, c, f] of F = k dx + c dx_dot + f sign(dx_dot).

Paper eq. 1 to 3 solve Y = H theta + V by least squares; here the same solution is kept in
recursive form so that every interaction pair costs O(1), with the covariance P_t of the
estimate whose trace decides convergence (Tr(P_t) <= T_conf).

Design choices (why):
- Covariance form on a unit-noise matrix P~ = (H^T H + P0^-1)^-1 and a separately estimated
  residual variance s^2, P_t = s^2 P~. The force noise of a real skin is not known exactly
  and the model is an idealisation (inertia, contact chatter), so the trace is scaled by what
  the residuals actually show, with the sensor's stated noise as a floor: an estimate never
  claims more confidence than its data supports.
- Samples with |dx_dot| below a deadband are not used: at rest the friction term is anything
  in [-f, f] (static friction), so sign(dx_dot) is undefined and such samples would bias f.
- Samples with the contact moving back towards the arm (dx_dot below minus the deadband) are
  not used either: an object follows a retreating arm only as far as its spring pushes it,
  so a friction-held one stays where it is while the compliant contact unloads, and those
  samples fit a spring that is not there (E4 objects_1 seed 0 with an occupied target: after
  3 forward pairs, pairs of a retreat at 1 to 2 N on a box standing still gave k 785 N/m with
  its lower bound above k_max, and the target was lost as inoperable; the box's k is 48 N/m.
  The same pairs without the retreat ones: never inoperable, [54, 21, 2.0] against the true
  [48, 21.5, 2.4]). The model F = k dx + c dx_dot + f sign(dx_dot) is fitted on pushes.
- Outlier rejection by innovation gating: once warm, a sample whose a-priori residual exceeds
  gate_sigma standard deviations (of the predicted residual, s^2 (lambda + phi^T P~ phi))
  is dropped. Impact spikes and contact chatter are short and large, which is what a gate
  removes, while Gaussian noise passes. Many rejections in a row mean the estimate, not the
  data, is wrong, so after max_consecutive_rejections the gate lets samples through again.
- Forgetting factor lambda defaults to 1: theta is a constant property of an object, and
  forgetting only inflates variance (and winds P up during weakly exciting pushes). It stays
  a parameter for objects whose response changes (a bottle whose contents slosh).
- Intermittent contact: the estimator is kept across contact episodes (the pool owns one per
  object), because information from an earlier push stays valid; only the displacement
  reference is per episode (see interaction.py).
- A fixed object gives force without motion, which carries no information for least squares.
  It is caught by a capability bound instead: an operable object (k < k_max, c < c_max,
  f < f_max) can never push back with more than k_max dx + c_max dx_dot + f_max. Force above
  that bound for stall_samples consecutive raw tactile frames (observe_frame: every frame,
  not the averaged pairs, since it is a safety check) proves some component is at its limit,
  so the object is inoperable. The constant term is stall_force_n: f_max + 1 N (21 N) by
  default, which is sound (no operable object is ever flagged); it needs no estimate at all.
  It must lie below the force the controller allows, or a fixed object is never proven
  inoperable: with a controller that backs off earlier, set stall_force_n below its limit and
  accept that an object the arm cannot move within its force limit is reported inoperable
  (it is, for that arm).
- The bound test runs only near the first touch (stall_max_displacement_m), so an object that
  slid a few cm and then jammed (against a wall or a fixed object) passed it forever: its
  dx makes k_max dx larger than any force the arm has, and the arm pressed on it for the rest
  of the episode (E3 objects_6 seed 0: 10.2 N for 30 s on a box jammed against the right
  wall). The blocked test catches that case: at least blocked_force_n held with the contact at
  rest (|dx_dot| under velocity_deadband_m_s) for blocked_samples consecutive frames. It is
  not sound against theta_max like the bound (a spring held in balance at that force looks
  the same), but the conclusion is the same one the bound draws at a lowered stall_force_n:
  this arm cannot move the object any further, so it is inoperable for it. 0 turns it off.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from paip_perception.operability import THETA_MAX_DEFAULT, operational_cost, reaches_limit


@dataclass(frozen=True)
class EstimatorConfig:
    """Tuning of the estimator; every field is a node parameter of the same name."""

    theta_max: tuple[float, float, float] = THETA_MAX_DEFAULT
    force_noise_std_n: float = 0.2
    prior_std_scale: float = 1.0
    forgetting_factor: float = 1.0
    velocity_deadband_m_s: float = 0.004
    gate_sigma: float = 4.0
    gate_warmup_samples: int = 30
    max_consecutive_rejections: int = 20
    trace_conf: float = 100.0
    min_samples: int = 30
    stall_force_n: float = 21.0
    stall_samples: int = 6
    stall_max_displacement_m: float = 0.01
    confidence_z: float = 2.0
    blocked_force_n: float = 21.0
    blocked_samples: int = 240
    bound_min_samples: int = 15


class ThetaEstimator:
    """RLS estimate of one object's theta, its covariance and the stall (fixed-object) test."""

    def __init__(self, config: EstimatorConfig | None = None) -> None:
        self.config = config or EstimatorConfig()
        self.theta_max = np.asarray(self.config.theta_max, dtype=float)
        self.reset()

    def reset(self) -> None:
        """Forget everything: prior mean 0, prior std prior_std_scale * theta_max."""
        cfg = self.config
        self.theta = np.zeros(3)
        floor2 = cfg.force_noise_std_n ** 2
        self._p_unit = np.diag((cfg.prior_std_scale * self.theta_max) ** 2) / floor2
        self._rss = 0.0
        self._n_eff = 0.0
        self.samples = 0
        self.rejected = 0
        self.static = 0
        self.unloading = 0
        self._consecutive_rejections = 0
        self._stall_run = 0
        self._blocked_run = 0
        self.stalled = False
        self.stall_force_n = 0.0
        self.stall_time_s: float | None = None
        self.stall_test = ''    # which test proved the stall: 'bound' or 'blocked'
        self.converge_time_s: float | None = None

    @property
    def noise_var(self) -> float:
        """Residual variance s^2 that scales P: the data's, floored by the sensor noise."""
        floor2 = self.config.force_noise_std_n ** 2
        dof = self._n_eff - 3.0
        if dof <= 1.0:
            return floor2
        return max(floor2, self._rss / dof)

    @property
    def covariance(self) -> np.ndarray:
        """P_t = s^2 P~ (3x3, theta units squared)."""
        return self.noise_var * self._p_unit

    @property
    def trace(self) -> float:
        """Tr(P_t)."""
        return float(np.trace(self.covariance))

    @property
    def converged(self) -> bool:
        """Tr(P_t) <= T_conf with at least min_samples pairs used."""
        return self.samples >= self.config.min_samples and self.trace <= self.config.trace_conf

    @property
    def inoperable(self) -> bool:
        """Stalled against the capability bound, or the estimate at its limit.

        The estimate counts once min_samples pairs back it (the first pairs of a push swing
        widely), or earlier when even its lower confidence bound reaches the limit, with at
        least bound_min_samples pairs. Why not wait for convergence: an object that needs more
        than the arm may give is exactly the one that cannot be pushed long enough to
        converge, and taking it for operable is the costly mistake (the planner pushes it); in
        the benchmark, waiting for convergence missed a cylinder with f = 22 N estimated at
        22.4 N. Why a floor under the bound: its sigma comes from residuals floored by the
        skin's noise, and a handful of pairs that fit the model well say nothing of what the
        model leaves out (E3 objects_13 seed 7: 8 pairs at 4 to 8 N over 6.5 mm gave a box of
        k 59 N/m an estimate of 615 N/m, the bound over 400, with the arm far below its 20 N).
        The stall and blocked tests, which need no estimate, still prove a fixed object at once.
        """
        if self.stalled:
            return True
        if not reaches_limit(self.theta, self.theta_max):
            return False
        if self.samples >= self.config.min_samples:
            return True
        if self.samples < self.config.bound_min_samples:
            return False
        std = np.sqrt(np.clip(np.diag(self.covariance), 0.0, None))
        lower = self.theta - self.config.confidence_z * std
        return bool(np.any(lower >= self.theta_max))

    @property
    def modelled(self) -> bool:
        """Theta is trusted: converged, or inoperability proven by a stall."""
        return self.converged or self.stalled

    def reported_theta(self) -> np.ndarray:
        """Theta for the pool: non-negative; a stall raises f to at least the force seen."""
        theta = np.clip(self.theta, 0.0, None)
        if self.stalled:
            theta[2] = max(theta[2], self.stall_force_n, self.theta_max[2])
        return theta

    def cost(self) -> float:
        """Operational cost D of the current estimate."""
        return operational_cost(self.reported_theta(), self.theta_max, not self.inoperable)

    def update(self, dx_m: float, dx_dot_m_s: float, force_n: float,
               stamp_s: float | None = None) -> str:
        """Feed one interaction pair; return 'used', 'static', 'unloading' or 'rejected'."""
        if abs(dx_dot_m_s) < self.config.velocity_deadband_m_s:
            self.static += 1
            return 'static'
        if dx_dot_m_s < 0.0:
            self.unloading += 1
            return 'unloading'
        phi = np.array([dx_m, dx_dot_m_s, np.sign(dx_dot_m_s)])
        if not self._gate(phi, force_n):
            self.rejected += 1
            return 'rejected'
        self._rls_step(phi, force_n)
        if stamp_s is not None and self.converge_time_s is None and self.converged:
            self.converge_time_s = stamp_s
        return 'used'

    def observe_frame(self, dx_m: float, dx_dot_m_s: float, force_n: float,
                      moved_m: float = 0.0, stamp_s: float | None = None) -> bool:
        """Capability bound test on one raw contact frame; True when it newly proves a stall.

        Runs on every tactile frame, not on the averaged pairs, because it is a safety check:
        stall_samples consecutive frames above the bound set `stalled`. Only while the contact
        has moved at most stall_max_displacement_m from the first touch: the test is for force
        without displacement; an object that moves is judged by its estimate. Why: operable
        cylinders that slid sideways 3 to 5 cm pushed back more than the one-dimensional bound
        along the first push direction allows (6 false flags in 100 benchmark objects). The
        blocked test (module docstring) runs wherever the object is.
        """
        over_bound = self._bound_exceeded(dx_m, dx_dot_m_s, force_n, moved_m)
        held = self._held_at_rest(dx_dot_m_s, force_n)   # both run counters advance each frame
        if not (over_bound or held):
            return False
        self.stall_force_n = max(self.stall_force_n, force_n)
        if self.stalled:
            return False
        self.stalled = True
        self.stall_time_s = stamp_s
        self.stall_test = 'bound' if over_bound else 'blocked'
        return True

    def _bound_exceeded(self, dx_m: float, dx_dot_m_s: float, force_n: float,
                        moved_m: float) -> bool:
        """The capability bound, stall_samples frames in a row, near the first touch."""
        cfg = self.config
        k_max, c_max, _ = self.theta_max
        bound = k_max * max(dx_m, 0.0) + c_max * max(dx_dot_m_s, 0.0) + cfg.stall_force_n
        if moved_m > cfg.stall_max_displacement_m or force_n <= bound:
            self._stall_run = 0
            return False
        self._stall_run += 1
        return self._stall_run >= cfg.stall_samples

    def _held_at_rest(self, dx_dot_m_s: float, force_n: float) -> bool:
        """At least blocked_force_n with the contact at rest, blocked_samples frames in a row."""
        cfg = self.config
        if (cfg.blocked_samples <= 0 or force_n < cfg.blocked_force_n
                or abs(dx_dot_m_s) >= cfg.velocity_deadband_m_s):
            self._blocked_run = 0
            return False
        self._blocked_run += 1
        return self._blocked_run >= cfg.blocked_samples

    def _gate(self, phi: np.ndarray, y: float) -> bool:
        """Innovation gate at gate_sigma once warm; reopens after a run of rejections."""
        cfg = self.config
        if self.samples < cfg.gate_warmup_samples:
            return True
        innovation = y - float(phi @ self.theta)
        var = self.noise_var * (cfg.forgetting_factor + float(phi @ self._p_unit @ phi))
        if innovation * innovation <= (cfg.gate_sigma ** 2) * var:
            self._consecutive_rejections = 0
            return True
        self._consecutive_rejections += 1
        if self._consecutive_rejections > cfg.max_consecutive_rejections:
            self._consecutive_rejections = 0
            return True
        return False

    def _rls_step(self, phi: np.ndarray, y: float) -> None:
        """Standard covariance-form RLS with forgetting, plus the residual sum of squares."""
        lam = self.config.forgetting_factor
        p_phi = self._p_unit @ phi
        denom = lam + float(phi @ p_phi)
        gain = p_phi / denom
        innovation = y - float(phi @ self.theta)
        self.theta = self.theta + gain * innovation
        self._p_unit = (self._p_unit - np.outer(gain, p_phi)) / lam
        self._p_unit = 0.5 * (self._p_unit + self._p_unit.T)
        # a-posteriori residual = innovation * lam / denom; RSS_t = lam RSS + e_prior e_post
        self._rss = lam * self._rss + innovation * innovation * lam / denom
        self._n_eff = lam * self._n_eff + 1.0
        self.samples += 1

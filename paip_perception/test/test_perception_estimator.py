"""The theta estimator on synthetic pushes with known theta and stated noise.

Noise in every case unless said otherwise: force 0.2 N, speed 1 mm/s, displacement 0.2 mm
(standard deviations, Gaussian), 240 Hz, 3 s push at 0.02 +- 0.015 m/s. At that excitation
c is known to about +-0.8 N s/m, so the cases keep c >= 15 N s/m for a 10 % bound.
"""
import numpy as np
import pytest

from paip_perception.estimator import EstimatorConfig, ThetaEstimator
from paip_perception.synthetic import PushProfile, fixed_object_push, synthetic_push

THETAS = [(120.0, 15.0, 3.0), (20.0, 20.0, 0.5), (350.0, 100.0, 15.0), (50.0, 300.0, 8.0),
          (200.0, 40.0, 1.0)]


def run(est: ThetaEstimator, data) -> list[str]:
    """Each sample as a raw frame (stall test) and as a pair (least squares)."""
    out = []
    for t, x, v, f in zip(*data):
        stalled = est.observe_frame(x, v, f, abs(x), stamp_s=t)
        out.append('stall' if stalled else est.update(x, v, f, t))
    return out


@pytest.mark.parametrize('theta', THETAS)
def test_recovers_theta_within_10_percent_and_converges(theta):
    est = ThetaEstimator()
    run(est, synthetic_push(np.array(theta), PushProfile(), np.random.default_rng(1)))
    np.testing.assert_allclose(est.theta, theta, rtol=0.10)
    assert est.converged and est.trace <= est.config.trace_conf
    assert est.converge_time_s is not None and est.converge_time_s < 3.0
    assert not est.inoperable and est.modelled
    assert 0.0 <= est.cost() < 1.0


def test_not_converged_before_enough_data():
    est = ThetaEstimator()
    t, x, v, f = synthetic_push(np.array([120.0, 15.0, 3.0]), PushProfile(),
                                np.random.default_rng(2))
    run(est, (t[:20], x[:20], v[:20], f[:20]))
    assert not est.converged and est.trace > est.config.trace_conf


def test_constant_speed_push_does_not_claim_convergence_on_c_and_f():
    """c v and f sign(v) are collinear at constant speed: the trace must stay large."""
    est = ThetaEstimator()
    profile = PushProfile(speed_swing_m_s=0.0, speed_noise_m_s=0.0)
    run(est, synthetic_push(np.array([120.0, 15.0, 3.0]), profile, np.random.default_rng(3)))
    assert not est.converged


def test_outlier_spikes_are_gated():
    """5 % of samples carry +15 N spikes (contact chatter): still within 10 %."""
    rng = np.random.default_rng(4)
    t, x, v, f = synthetic_push(np.array([120.0, 15.0, 3.0]), PushProfile(), rng)
    spikes = rng.random(len(f)) < 0.05
    spikes[:40] = False   # the gate needs a warm estimate; early spikes are a separate case
    f = f + 15.0 * spikes
    est = ThetaEstimator()
    run(est, (t, x, v, f))
    np.testing.assert_allclose(est.theta, [120.0, 15.0, 3.0], rtol=0.10)
    assert est.rejected >= int(0.8 * spikes.sum())
    plain = ThetaEstimator(EstimatorConfig(gate_sigma=1e9))
    run(plain, (t, x, v, f))
    assert abs(plain.theta[2] - 3.0) > abs(est.theta[2] - 3.0)


def test_static_samples_are_not_used():
    est = ThetaEstimator()
    for i in range(100):
        assert est.update(0.01, 0.0, 5.0, i / 240) == 'static'
    assert est.samples == 0 and not est.inoperable


def test_fixed_object_flagged_inoperable_before_the_force_limit():
    """Force ramps at 40 N/s against an immovable object; the arm's limit would be 30 N."""
    est = ThetaEstimator()
    t, x, v, f = fixed_object_push(240.0, 40.0, 1.0, np.random.default_rng(5))
    flagged_at = None
    for ti, xi, vi, fi in zip(t, x, v, f):
        if est.observe_frame(xi, vi, fi, abs(xi), stamp_s=ti):
            flagged_at = fi
            break
        est.update(xi, vi, fi, ti)
    assert flagged_at is not None and flagged_at < 23.0
    assert est.inoperable and est.modelled and est.cost() == 1.0
    assert est.stall_test == 'bound'    # the node's log names the test
    assert est.reported_theta()[2] >= est.config.theta_max[2]


def test_stall_test_only_for_objects_that_have_not_moved():
    est = ThetaEstimator()
    for i in range(20):
        assert not est.observe_frame(0.0, 0.0, 30.0, moved_m=0.05, stamp_s=i / 240)
    assert not est.stalled
    assert any(est.observe_frame(0.0, 0.0, 30.0, moved_m=0.002, stamp_s=1 + i / 240)
               for i in range(20))


def test_heavy_but_operable_object_is_not_flagged_while_breaking_away():
    """Static friction 18 N < f_max: the force rises to 18 N at rest, then the object slides."""
    rng = np.random.default_rng(6)
    est = ThetaEstimator()
    ramp = np.linspace(0, 18.0, 120)
    for i, fi in enumerate(ramp):
        x, v, f = rng.normal(0, 2e-4), rng.normal(0, 1e-3), fi + rng.normal(0, 0.2)
        assert not est.observe_frame(x, v, f, abs(x), stamp_s=i / 240)
        est.update(x, v, f, i / 240)
    run(est, synthetic_push(np.array([100.0, 20.0, 18.0]), PushProfile(), rng))
    assert not est.stalled and not est.inoperable
    np.testing.assert_allclose(est.theta, [100.0, 20.0, 18.0], rtol=0.10)


@pytest.mark.parametrize('theta', [(150.0, 30.0, 25.0), (450.0, 20.0, 5.0)])
def test_theta_beyond_limit_is_inoperable(theta):
    est = ThetaEstimator()
    run(est, synthetic_push(np.array(theta), PushProfile(), np.random.default_rng(7)))
    assert est.inoperable and est.cost() == 1.0


def test_reset_forgets():
    est = ThetaEstimator()
    run(est, synthetic_push(np.array([120.0, 15.0, 3.0]), PushProfile(), np.random.default_rng(8)))
    est.reset()
    assert est.samples == 0 and not est.converged and np.all(est.theta == 0)


def test_an_object_that_slid_then_jammed_is_found_blocked():
    """Moved 3 cm (past the bound test's reach), then held at 10 N without motion for 1 s."""
    est = ThetaEstimator(EstimatorConfig(blocked_force_n=8.0, blocked_samples=120))
    for _ in range(119):
        assert not est.observe_frame(0.03, 0.0, 10.0, moved_m=0.03)
    assert est.observe_frame(0.03, 0.0, 10.0, moved_m=0.03, stamp_s=5.0)
    assert est.stalled and est.inoperable and est.stall_time_s == 5.0
    assert est.stall_test == 'blocked'


def test_motion_or_a_light_push_is_not_blocked():
    est = ThetaEstimator(EstimatorConfig(blocked_force_n=8.0, blocked_samples=120))
    for i in range(400):
        # sliding at 1 cm/s under 10 N, then at rest under 6 N, then a run cut by motion
        assert not est.observe_frame(0.03, 0.01, 10.0, moved_m=0.03)
        assert not est.observe_frame(0.03, 0.0, 6.0, moved_m=0.03)
        assert not est.observe_frame(0.03, 0.0 if i % 100 else 0.02, 10.0, moved_m=0.03)
    assert not est.stalled
    off = ThetaEstimator(EstimatorConfig(blocked_force_n=8.0, blocked_samples=0))
    assert not any(off.observe_frame(0.03, 0.0, 10.0, moved_m=0.03) for _ in range(500))


def test_pairs_of_a_retreat_are_not_used():
    """A friction-held box stands still while the arm backs off: the contact unloads.

    The pairs the loop gave (E4 objects_1 seed 0, target occupied, box theta [48, 21.5, 2.4]):
    three pushes, then a retreat at 1 to 2 N with dx still 1 to 3 mm. Fitted, the retreat
    pairs give k near 800 N/m with the lower bound above k_max: the box lost as inoperable.
    """
    push = [(0.002006, 0.01231, 2.0834), (0.002743, 0.00604, 2.2836),
            (0.002684, 0.00459, 2.8568)]
    retreat = [(0.003257, -0.00904, 2.1655), (0.001257, -0.01400, 1.3633)]
    est = ThetaEstimator()
    assert [est.update(*p) for p in push] == ['used'] * 3
    assert [est.update(*p) for p in retreat] == ['unloading'] * 2
    assert est.samples == 3 and est.unloading == 2
    assert not est.inoperable and est.cost() < 1.0


# The eight pairs the loop gave a box of theta [59, 40, 4.8] (E3 objects_13 seed 7, recorded
# 2026-12-24): (dx m, dx_dot m/s, force N), two touches by links 5 and 6.
FEW_STEEP_PAIRS = [(0.00019, 0.00403, 4.100), (0.00061, 0.00801, 4.373), (0.00127, 0.00701, 4.199),
                   (0.00190, 0.00865, 4.649), (0.00275, 0.01592, 5.115), (0.00402, 0.02198, 5.446),
                   (0.00569, 0.01850, 6.835), (0.00652, 0.00783, 7.776)]


def test_a_handful_of_pairs_does_not_prove_a_limit_by_the_bound():
    """Those pairs fit k near 615 N/m with the lower bound over k_max: proven inoperable.

    With bound_min_samples of them required, the estimate stays operable (its cost below 1)
    until more pairs back it; without the floor (1) the old verdict returns.
    """
    floored, unfloored = ThetaEstimator(), ThetaEstimator(EstimatorConfig(bound_min_samples=1))
    for pair in FEW_STEEP_PAIRS:
        assert floored.update(*pair) == 'used' and unfloored.update(*pair) == 'used'
    assert floored.theta[0] > floored.theta_max[0]
    assert not floored.inoperable and floored.cost() < 1.0
    assert unfloored.inoperable and unfloored.cost() == 1.0

"""The sim-to-wall rate that turns the planner's sim-time budget into a wall-clock cap."""
import pytest

from paip_planner.sim_rate import SimRate


def feed(rate: SimRate, sim_per_wall: float, start_sim_s: float = 0.0, seconds: float = 2.0,
         wall0_s: float = 100.0) -> None:
    """Ticks of 20 ms sim time with the wall clock running 1 / sim_per_wall as fast."""
    for k in range(int(seconds / 0.02) + 1):
        sim = start_sim_s + 0.02 * k
        rate.update(sim, wall0_s + (sim - start_sim_s) / sim_per_wall)


def test_a_sim_at_a_third_of_real_time_triples_the_wall_budget():
    rate = SimRate()
    feed(rate, 1.0 / 3.0)
    assert rate.ratio == pytest.approx(1.0 / 3.0)
    assert rate.wall_budget_s(0.012) == pytest.approx(0.036)


def test_the_rate_is_one_until_enough_sim_time_is_known():
    rate = SimRate(min_span_s=0.2)
    assert rate.ratio == 1.0
    rate.update(0.0, 10.0)
    rate.update(0.1, 11.0)      # 0.1 s of sim time: too little to judge
    assert rate.ratio == 1.0 and not rate.known
    rate.update(0.2, 12.0)
    assert rate.known and rate.ratio == pytest.approx(0.1)


def test_a_counted_search_gets_the_slowest_rate_s_cap_until_the_rate_is_known():
    rate = SimRate(floor=0.1)
    assert rate.wall_cap_s(0.012) == pytest.approx(0.12)
    assert rate.wall_budget_s(0.012) == pytest.approx(0.012)
    feed(rate, 0.5)
    assert rate.wall_cap_s(0.012) == pytest.approx(0.024)


def test_only_the_last_window_counts():
    rate = SimRate(window_s=1.0)
    feed(rate, 1.0, seconds=5.0)
    feed(rate, 0.25, start_sim_s=5.02, seconds=2.0, wall0_s=105.02)
    assert rate.ratio == pytest.approx(0.25, rel=0.05)


def test_a_paused_sim_is_clipped_and_a_reset_clock_starts_over():
    rate = SimRate(floor=0.1)
    rate.update(0.0, 0.0)
    rate.update(0.5, 60.0)      # half a sim second in a wall minute
    assert rate.ratio == 0.1
    rate.update(0.1, 61.0)      # the sim clock went back: a new episode
    assert rate.ratio == 1.0
    with pytest.raises(ValueError):
        SimRate(floor=0.0)

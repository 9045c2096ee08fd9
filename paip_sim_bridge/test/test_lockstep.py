"""LockstepAnswers: which command answers the newest state after a lockstep time-out."""
from paip_sim_bridge.lockstep import LockstepAnswers


def test_in_step_every_command_answers_the_newest_state():
    answers = LockstepAnswers(resync_s=0.1)
    assert all(answers.command(now_s=0.01 * k) for k in range(5))
    assert not answers.resync_due(now_s=10.0)


def test_the_late_answer_to_a_timed_out_state_does_not_step():
    answers = LockstepAnswers(resync_s=0.1)
    answers.timed_out()                     # stepped with the hold: s_k is owed an answer
    assert not answers.command(now_s=1.00)  # a_k, late
    assert answers.command(now_s=1.01)      # a_k+1: answers the newest state
    assert not answers.resync_due(now_s=5.0)


def test_a_stall_over_several_time_outs_owes_one_answer_each():
    answers = LockstepAnswers(resync_s=0.1)
    for _ in range(3):
        answers.timed_out()
    assert [answers.command(now_s=2.0 + 0.001 * k) for k in range(4)] == [
        False, False, False, True]


def test_a_controller_that_skipped_the_older_state_is_stepped_after_resync():
    answers = LockstepAnswers(resync_s=0.1)
    answers.timed_out()
    assert not answers.command(now_s=1.0)   # in truth the answer to the newest state
    assert not answers.resync_due(now_s=1.05)
    assert answers.resync_due(now_s=1.10)   # nothing followed: step with it
    assert not answers.resync_due(now_s=1.20)   # once
    assert answers.command(now_s=1.21)      # and back in step


def test_reset_forgets_what_is_owed():
    answers = LockstepAnswers(resync_s=0.1)
    answers.timed_out()
    answers.reset()
    assert answers.command(now_s=0.0)


def test_no_time_out_while_the_wait_after_a_late_answer_runs():
    answers = LockstepAnswers(resync_s=0.5)
    answers.timed_out()
    assert not answers.resync_pending()     # waiting for the late answer: time-outs count
    assert not answers.command(now_s=1.0)   # the late answer came
    assert answers.resync_pending()         # the controller answers: the node does not time out
    assert answers.command(now_s=1.3)       # a slow answer to the newest state still steps
    assert not answers.resync_pending()


def test_time_outs_and_expired_waits_are_counted_until_a_new_episode():
    answers = LockstepAnswers(resync_s=0.1)
    answers.timed_out()
    answers.timed_out()
    assert not answers.command(now_s=1.0)
    assert not answers.command(now_s=1.01)
    assert answers.command(now_s=1.02)      # caught up: owed nothing, nothing expired
    answers.timed_out()
    assert not answers.command(now_s=2.0)
    assert answers.resync_due(now_s=2.2)
    assert (answers.timeouts, answers.resyncs) == (3, 1)
    answers.reset()
    assert (answers.timeouts, answers.resyncs) == (0, 0)

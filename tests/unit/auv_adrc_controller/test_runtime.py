"""LoopRuntime without DDS: the shell logic every controller node and ``auv sim`` share
(issue 12, part 1): dt from stamps, dt <= 0, setpoint hold, failsafe entry and exit, bumpless
reset from the applied actuator value, and a state gap found by ``on_state`` (issue 11, part 2).
"""
import math

import pytest

from auv_adrc_controller.runtime import build_loop, LoopRuntime, NEUTRAL
from auv_model.state import VehicleState

MS = 1_000_000  # ns


class RecordingLoop:
    """A loop that records what the runtime asks of it; its command is ``u`` (settable)."""

    def __init__(self):
        self.updates = []   # (setpoint, dt)
        self.resets = []    # command the loop was reset to
        self.u = 1.0
        self.debug = ([], [])

    def reset(self, state, command=None):
        self.resets.append(command)

    def update(self, setpoint, state, dt):
        self.updates.append((setpoint, dt))
        return self.u


def state(depth=2.0, heading=0.3, speed=1.0):
    return VehicleState.from_euler((0.0, 0.0, depth), (0.0, 0.0, heading), (speed, 0, 0, 0, 0, 0))


def runtime(kind='depth', timeout=0.5):
    loop = RecordingLoop()
    return LoopRuntime(kind, loop, state_timeout=timeout, nominal_dt=0.01), loop


def test_dt_is_the_stamp_difference_and_the_first_is_nominal():
    rt, loop = runtime()
    rt.set_setpoint(5.0)
    rt.on_state(0, state(), 0.0)
    rt.on_state(20 * MS, state(), 0.02)
    rt.on_state(30 * MS, state(), 0.03)
    assert [dt for _, dt in loop.updates] == pytest.approx([0.01, 0.02, 0.01])


@pytest.mark.parametrize('stamp', [10 * MS, 5 * MS])  # duplicate, reordered
def test_dt_le_0_skips_the_state_and_repeats_the_command(stamp):
    rt, loop = runtime()
    rt.set_setpoint(5.0)
    rt.on_state(0, state(), 0.0)
    u = rt.on_state(10 * MS, state(), 0.01)
    loop.u = 99.0
    assert rt.on_state(stamp, state(), 0.02) == u
    assert len(loop.updates) == 2 and not rt.failsafe


@pytest.mark.parametrize('kind, held', [('depth', 2.0), ('heading', 0.3), ('speed', 0.0)])
def test_before_a_setpoint_the_loop_holds_the_first_value_seen(kind, held):
    rt, loop = runtime(kind)
    rt.on_state(0, state(depth=2.0, heading=0.3), 0.0)
    rt.on_state(10 * MS, state(depth=2.5, heading=0.4), 0.01)  # drifted: still the first value
    assert [sp for sp, _ in loop.updates] == pytest.approx([held, held])
    rt.set_setpoint(7.0)
    rt.on_state(20 * MS, state(), 0.02)
    assert loop.updates[-1][0] == 7.0


def test_failsafe_before_any_state_and_after_state_timeout():
    rt, loop = runtime()
    assert rt.check_timeout(0.0) and rt.failsafe  # nothing to control yet
    rt.on_state(0, state(), 0.0)
    assert not rt.failsafe and rt.command == 1.0
    assert not rt.check_timeout(0.5)  # exactly state_timeout: not yet
    assert rt.check_timeout(0.51) and rt.failsafe and rt.command == NEUTRAL


@pytest.mark.parametrize('first_reading', ['watchdog', 'state'])
def test_states_before_the_clock_started_are_no_gap_and_no_failsafe(first_reading):
    # Seen in CI: a sim-time heading controller's odom matched before its /clock, so its clock
    # read 0, then jumped to the simulation's 3.13 s -- a false 3.13 s state gap and a reset.
    rt, loop = runtime()
    rt.set_setpoint(0.3)
    for k in range(5):  # received while the node clock reads nothing yet
        rt.on_state(k * 10 * MS, state(), None)
    if first_reading == 'watchdog':
        assert not rt.check_timeout(3.13) and not rt.failsafe  # the clock's start is no timeout
        rt.on_state(50 * MS, state(), 3.135)
    else:
        rt.on_state(50 * MS, state(), 3.13)
        assert not rt.check_timeout(3.135)
    assert rt.gap is None and rt.gaps == 0 and not rt.failsafe
    assert len(loop.resets) == 1 and len(loop.updates) == 6  # one start, every state used
    # from then on the clock is judged as usual
    assert not rt.check_timeout(3.6)
    assert rt.check_timeout(3.7) and rt.failsafe


def test_failsafe_exit_resets_with_nominal_dt_from_the_applied_value():
    rt, loop = runtime()
    rt.set_setpoint(5.0)
    rt.set_applied(0.1)
    rt.on_state(0, state(), 0.0)
    rt.on_state(10 * MS, state(), 0.01)
    assert loop.resets == [0.1]  # start-up: take over from the fin where it is
    assert rt.check_timeout(1.0)
    assert rt.applied == NEUTRAL  # the plant neutralises a silent loop's joint
    rt.set_applied(0.02)          # ... unless actuators/state says otherwise before the state
    # a respawned plant starts its stamps at 0 again: not a dt <= 0 skip, a fresh start
    rt.on_state(0, state(), 1.0)
    assert not rt.failsafe and loop.resets == [0.1, 0.02]
    assert loop.updates[-1][1] == pytest.approx(0.01)
    assert rt.gap is None and rt.gaps == 0  # the watchdog reported this one


def test_a_gap_found_by_on_state_is_reported_and_resumes_from_the_applied_value():
    rt, loop = runtime('speed')
    rt.set_setpoint(1.5)
    rt.on_state(0, state(), 0.0)
    rt.set_applied(159.7)
    rt.on_state(10 * MS, state(), 0.01)
    assert rt.gap is None
    # no watchdog ran in between (the executor served the state first): 0.6 s of nothing
    rt.set_applied(150.0)  # the plant held the last command; actuators/state came first
    rt.on_state(610 * MS, state(), 0.61)
    assert rt.gap is not None and rt.gaps == 1
    assert rt.gap.age == pytest.approx(0.6)
    assert (rt.gap.from_stamp_ns, rt.gap.to_stamp_ns) == (10 * MS, 610 * MS)
    assert '0.600 s' in rt.gap.describe() and '0.010 -> 0.610' in rt.gap.describe()
    assert loop.resets[-1] == 150.0  # not neutral: bumpless from what is applied
    assert loop.updates[-1][1] == pytest.approx(0.01)  # not one 0.6 s step
    assert not rt.failsafe
    rt.on_state(620 * MS, state(), 0.62)
    assert rt.gap is None and rt.gaps == 1


def test_a_jump_in_the_stamps_is_a_gap_even_if_states_kept_arriving():
    """A frozen controller's queue keeps only the newest states and its clock catches up
    gradually: receipts look regular, but 0.6 s of states are missing."""
    rt, loop = runtime('speed')
    rt.on_state(0, state(), 0.0)
    rt.set_applied(120.0)
    rt.on_state(10 * MS, state(), 0.01)
    rt.on_state(610 * MS, state(), 0.02)
    assert rt.gaps == 1 and rt.gap.age == pytest.approx(0.6)
    assert loop.resets[-1] == 120.0 and loop.updates[-1][1] == pytest.approx(0.01)


def test_a_real_loop_resumes_after_a_gap_at_the_applied_propeller_speed():
    """End to end through the ADRC speed loop: after a gap its first command is the applied
    shaft speed plus at most what one nominal step changes, not a restart from zero."""
    loop = build_loop('speed', {})
    rt = LoopRuntime('speed', loop, state_timeout=0.5, nominal_dt=0.01)
    rt.set_setpoint(1.5)
    s = state(speed=1.2)  # slower than the setpoint: the loop drives the shaft up
    applied = 0.0
    for k in range(300):  # 3 s at 100 Hz
        rt.set_applied(applied)
        applied = rt.on_state(k * 10 * MS, s, k * 0.01)
    assert applied > 100.0
    rt.set_applied(applied)
    u = rt.on_state(3600 * MS, s, 3.6)
    assert rt.gaps == 1
    assert math.isclose(u, applied, rel_tol=0.02), (u, applied)


def test_replace_loop_resets_bumplessly():
    rt, loop = runtime()
    rt.set_applied(0.05)
    rt.on_state(0, state(), 0.0)
    new = RecordingLoop()
    rt.replace_loop(new, state())
    assert new.resets == [0.05]
    rt.on_state(10 * MS, state(), 0.01)
    assert new.resets == [0.05] and len(new.updates) == 1


@pytest.mark.parametrize('bad', [0.0, -1.0, math.nan, math.inf])
def test_timeouts_must_be_positive_and_finite(bad):
    with pytest.raises(ValueError, match='state_timeout'):
        LoopRuntime('depth', RecordingLoop(), state_timeout=bad)
    with pytest.raises(ValueError, match='nominal_dt'):
        LoopRuntime('depth', RecordingLoop(), nominal_dt=bad)
    with pytest.raises(ValueError, match='kind'):
        LoopRuntime('pitch', RecordingLoop())



def drain_backlog(rt, order, odom, act):
    """Feed ``rt`` the odom and actuators/state backlogs of a stalled node in ``order`` (a string
    of 'o'/'a'); returns the commands answered, ``{stamp: command}``, as the node publishes them."""
    answered = {}
    for kind in order:
        if kind == 'a':
            rt.set_applied(*reversed(act.pop(0)))
        else:
            stamp, st, now = odom.pop(0)
            u = rt.on_state(stamp, st, now)
            if u is not None:
                answered[stamp] = u
        answered.update(rt.take_answers())
    return answered


@pytest.mark.parametrize('order', ['aoaoaoao', 'oaoaoaoa', 'ooooaaaa', 'aaaaoooo', 'oaaoaoao',
                                   'o' * 14 + 'a' * 14])
def test_a_gap_reset_takes_the_applied_value_of_its_own_step_whatever_the_drain_order(order):
    """After a stall a node drains two backlogs: the plant had neutralised the silent loop's
    propeller (cmd_timeout), so each step's applied speed differs. The reset must start from the
    speed of the step it answers, not from whichever actuators/state came through first (seen in
    CI: 151.0 applied before the gap, 101.4 at the step answered). rclpy's EventsExecutor drains a
    whole backlog of odometry before the actuators/state one: more states than one backlog's depth
    before the first applied value (seen: reset from 140.6 where the plant applied 96.3)."""
    rt, loop = runtime('speed')
    rt.set_setpoint(1.5)
    rt.set_applied(151.0, 0)
    rt.on_state(0, state(), 0.0)
    rt.set_applied(151.0, 10 * MS)
    rt.on_state(10 * MS, state(), 0.01)
    steps = [610 + 10 * k for k in range(len(order) // 2)]
    applied = {s * MS: 101.4 - 3.0 * k for k, s in enumerate(steps)}
    odom = [(s * MS, state(), 1.0 + 0.001 * k) for k, s in enumerate(steps)]
    act = [(s * MS, applied[s * MS]) for s in steps]
    answered = drain_backlog(rt, order, odom, act)
    assert rt.gaps == 1
    assert list(answered) == [s * MS for s in steps]     # every step answered, once, in order
    assert loop.resets[-1] == applied[steps[0] * MS]     # the first state after the gap's own
    assert rt.last_reset == (steps[0] * MS, applied[steps[0] * MS])  # what the node logs
    assert [dt for _, dt in loop.updates[-len(steps):]] == pytest.approx([0.01] * len(steps))
    assert not rt.pending


def held_after_a_gap(before, n):
    """A speed loop in control at ``before`` rad/s (stamp 10 ms), then ``n`` states 20 ms apart
    (50 Hz, as the SIGSTOP fault test runs) from 610 ms on, after a 0.6 s gap, all held (no
    applied value of theirs yet): ``(rt, loop, stamps)``."""
    rt, loop = runtime('speed')
    rt.set_setpoint(1.5)
    rt.set_applied(before, 10 * MS)
    rt.on_state(10 * MS, state(), 0.01)
    stamps = [(610 + 20 * k) * MS for k in range(n)]
    for k, s in enumerate(stamps):
        assert rt.on_state(s, state(), 1.0 + 0.001 * k) is None   # held: no value yet
    return rt, loop, stamps


def test_a_gap_reset_whose_own_value_left_the_backlog_takes_the_first_held_step_with_one():
    """The actuators/state backlog kept only the newest values (keep-last): the oldest held
    states have none. The reset starts at the first held step whose own value arrives, with it,
    not at the oldest with the value applied before the gap."""
    rt, loop, steps = held_after_a_gap(151.0, 14)
    for k, s in enumerate(steps[4:]):                            # the first 4 values were lost
        rt.set_applied(97.0 - k, s)
    answered = rt.take_answers()
    assert [s for s, _ in answered] == steps[4:]                 # from the reset step on
    assert rt.last_reset == (steps[4], 97.0) and loop.resets[-1] == 97.0
    # the first step after the reset is a first step (nominal_dt), not the 20 ms from a held
    # step that never ran: that let a rate-limited fin move twice its first-step bound (CI)
    assert [dt for _, dt in loop.updates[-len(answered):]] == pytest.approx(
        [0.01] + [0.02] * (len(answered) - 1))
    assert not rt.pending


def test_a_held_reset_waits_three_backlogs_at_most():
    """No actuators/state for the reset step (lost, or a navigation source that publishes none):
    after MAX_HELD states the reset takes the newest earlier value and every held step is
    answered."""
    rt, loop = runtime('speed')
    rt.expect_applied = True
    assert rt.on_state(0, state(), 0.0) is None          # waits for the value of step 0
    rt.set_applied(42.0, 0)                              # ... which releases it
    assert rt.take_answers() == [(0, 1.0)] and loop.resets == [42.0]
    assert rt.last_reset == (0, 42.0)                    # in control from the state at 0
    rt.check_timeout(5.0)                                # failsafe: the old values are stale
    stamps = [(10 + k) * MS for k in range(rt.MAX_HELD + 1)]
    assert all(rt.on_state(s, state(), 5.1) is None for s in stamps)
    assert [s for s, _ in rt.take_answers()] == stamps and loop.resets[-1] == NEUTRAL
    assert rt.last_reset == (stamps[0], NEUTRAL)
    assert rt.on_state(stamps[-1] + 10 * MS, state(), 5.11) == 1.0 and not rt.pending


def test_without_stamped_applied_values_nothing_is_held():
    """The headless engine and an odometry source without actuators/state: nothing is held."""
    rt, loop = runtime('speed')
    rt.set_applied(7.0)
    assert rt.on_state(0, state(), 0.0) == 1.0 and loop.resets == [7.0]


def test_a_gap_reset_without_any_held_steps_own_value_never_takes_one_from_before_the_gap():
    """The odometry backlog holds older states than the actuators/state one (stale packets of
    the socket buffer, the newer ones dropped): no held step has its own applied value. The reset
    once took the newest value *before* the first held step -- the cruise value from before the
    gap (159.7 rad/s where the plant applied 153.2 at that step, and less later: the timed-out
    shaft spins down). Once the states of those values are passed (lost), it takes the value
    nearest in time to a held step, at that step."""
    rt, loop, held = held_after_a_gap(159.7, 5)
    rt.set_applied(120.0, 700 * MS)        # only values newer than every held state arrive
    rt.set_applied(119.0, 710 * MS)
    assert rt.pending and not rt.take_answers()          # their states may still come
    assert rt.on_state(715 * MS, state(), 1.1) is None   # ... they were lost: 700, 710 passed
    assert rt.last_reset == (715 * MS, 119.0) and loop.resets[-1] == 119.0   # 5 ms apart
    assert [s for s, _ in rt.take_answers()] == [715 * MS]
    assert loop.updates[-1][1] == pytest.approx(0.01)    # a first step: nominal_dt
    assert not rt.pending


def test_a_held_reset_waits_for_the_state_of_a_value_stamped_after_it():
    """Seen in CI (SIGSTOP of the speed controller, plant pacing off): the odom backlog gave one
    state (4.860 s) whose actuators/state was gone, the next value was 5.350 s's. The reset took
    that value (74.2 rad/s) at the 4.860 s state, where the plant applied 121.1: its first command
    was 38 % off. It waits for the state of 5.350 s and resets there, with its own value."""
    rt, loop, held = held_after_a_gap(159.7, 1)
    rt.set_applied(74.2, 1100 * MS)
    assert rt.pending and not rt.take_answers() and len(loop.resets) == 1
    assert rt.on_state(1100 * MS, state(), 1.5) is None
    assert rt.last_reset == (1100 * MS, 74.2) and loop.resets[-1] == 74.2
    assert [s for s, _ in rt.take_answers()] == [1100 * MS]   # the held 610 ms step is dropped
    assert not rt.pending


def test_a_gap_while_a_reset_is_held_holds_afresh():
    """A second gap while a reset waits: the steps held before it are stale and never answered;
    the reset is matched to the state after the gap."""
    rt, loop, held = held_after_a_gap(159.7, 3)
    assert rt.on_state(1400 * MS, state(), 3.0) is None and rt.gaps == 2
    assert [s for s, _, _ in rt.pending] == [1400 * MS]
    rt.set_applied(60.0, 1400 * MS)
    assert rt.take_answers() == [(1400 * MS, 1.0)] and rt.last_reset == (1400 * MS, 60.0)

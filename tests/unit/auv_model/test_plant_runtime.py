"""PlantRuntime without DDS (issue 12, part 1): integer-ns stamps, per-joint command merging and
saturation, cmd_timeout to neutral, zero-order hold over a period, and the sim-time pacing record
(``note_answer`` / ``lagging``, issue 11 part 2) the plant node uses not to outrun a controller.
"""
import math

import pytest
from hypothesis import given, strategies as st

from auv_model.plant import Plant
from auv_model.plant_runtime import PlantRuntime, periods_due, RealTimePace

MS = 1_000_000  # ns
JOINTS = ('stern_plane', 'rudder', 'propeller')


def make(period_ns=10 * MS, cmd_timeout=0.5):
    return PlantRuntime(Plant(dt=0.005), period_ns, cmd_timeout)


def test_stamps_are_whole_periods_and_each_advance_integrates_one_period():
    rt = make()
    assert rt.substeps == 2 and rt.stamp_ns == 0
    for _ in range(1000):
        rt.advance(0.0)
    assert rt.stamp_ns == 10_000_000_000 and rt.t == 10.0  # no float drift
    assert rt.plant.t == pytest.approx(10.0)


@pytest.mark.parametrize('period_ns', [0, -10 * MS, 7 * MS])
def test_period_must_be_a_positive_multiple_of_dt(period_ns):
    with pytest.raises(ValueError, match='multiple of the integration step'):
        make(period_ns)


def test_cmd_timeout_must_be_finite():
    with pytest.raises(ValueError, match='cmd_timeout'):
        make(cmd_timeout=math.nan)


def test_commands_merge_by_joint_name_and_are_saturated_and_counted():
    rt = make()
    p = rt.plant.params
    rt.command({'propeller': 100.0}, 0.0)
    report = rt.command({'stern_plane': 1.0, 'rudder': -0.1}, 0.0)
    assert rt.held == {'stern_plane': p.fin_max, 'rudder': -0.1, 'propeller': 100.0}
    assert report.saturated == {'stern_plane': (1.0, p.fin_max)}
    assert report.accepted['rudder'] == -0.1
    assert rt.saturation_count == {'stern_plane': 1, 'rudder': 0, 'propeller': 0}
    with pytest.raises(ValueError, match='unknown joint'):
        rt.command({'bow_plane': 0.0}, 0.0)
    with pytest.raises(ValueError, match='not finite'):
        rt.command({'rudder': math.inf}, 0.0)


def test_a_joint_older_than_cmd_timeout_goes_neutral_the_others_hold():
    rt = make(cmd_timeout=0.5)
    rt.command({'stern_plane': 0.1, 'rudder': 0.05, 'propeller': 120.0}, 0.0)
    rt.command({'propeller': 120.0}, 0.4)
    cmd = rt.effective_command(0.5)  # exactly cmd_timeout: still held
    assert (cmd.stern_plane, cmd.rudder, cmd.propeller) == (0.1, 0.05, 120.0) and not rt.timed_out
    cmd = rt.effective_command(0.51)
    assert (cmd.stern_plane, cmd.rudder, cmd.propeller) == (0.0, 0.0, 120.0)
    assert rt.timed_out == {'stern_plane', 'rudder'}
    assert rt.held['stern_plane'] == 0.1  # a fresh command is needed, the held one is kept


def test_before_any_command_every_joint_is_neutral_and_timeout_0_disables():
    rt = make()
    rt.effective_command(0.0)
    assert rt.timed_out == set(JOINTS)
    off = make(cmd_timeout=0.0)
    off.command({'propeller': 50.0}, 0.0)
    assert off.effective_command(1e6).propeller == 50.0 and not off.timed_out


def test_advance_holds_the_command_effective_at_its_start():
    rt = make(cmd_timeout=0.5)
    rt.command({'propeller': 150.0}, 0.0)
    applied = rt.advance(0.0)
    assert applied.propeller == 150.0
    n1 = rt.plant.actuators.propeller
    assert 0.0 < n1 < 150.0  # first-order shaft: moving towards the command
    assert rt.advance(0.6).propeller == 0.0  # stale by then: neutral for the whole period
    assert rt.plant.actuators.propeller < n1


def test_lagging_names_only_controllers_that_answered_and_fell_behind():
    rt = make()
    for _ in range(30):
        rt.advance(0.0)  # state 30, stamp 0.3 s
    assert rt.lagging(JOINTS, 200 * MS) == set()  # nobody answered yet: nothing to wait for
    rt.note_answer({'propeller': 1.0, 'rudder': 0.0}, 250 * MS)
    rt.note_answer({'stern_plane': 0.0}, 50 * MS)
    rt.note_answer({'rudder': 0.0}, 10 * MS)  # a late, reordered answer does not go back
    assert rt.answered_ns['rudder'] == 250 * MS
    assert rt.lagging(JOINTS, 200 * MS) == {'stern_plane'}
    assert rt.lagging(('propeller', 'rudder'), 200 * MS) == set()
    assert rt.lagging(JOINTS, 10 * MS) == set(JOINTS)


@pytest.mark.parametrize('elapsed,done,expected', [
    (0.010, 0, (1, 0)),      # on time
    (0.0149, 0, (1, 0)),     # early or a little late: one period
    (0.004, 0, (1, 0)),      # a tick is never empty
    (0.370, 0, (37, 0)),     # late by 0.36 s (seen in CI under a busy core): catch up
    (0.370, 30, (7, 0)),
    (2.500, 0, (100, 150)),  # a stall beyond the bound: 1 s integrated, the rest skipped
])
def test_a_late_real_time_tick_integrates_the_periods_it_missed(elapsed, done, expected):
    assert periods_due(elapsed, done, 0.01, 100) == expected


@given(ticks=st.lists(st.floats(0.0, 0.5), min_size=1, max_size=60))
def test_model_time_keeps_pace_with_the_wall_clock(ticks):
    """Whatever the tick jitter (no stall beyond the bound here), the integrated model time is
    never behind the wall clock by more than half a period, and every tick integrates."""
    wall, done = 0.0, 0
    for gap in ticks:
        wall += gap
        n, skipped = periods_due(wall, done, 0.01, 100)
        assert skipped == 0 and n >= 1
        done += n
        assert done * 0.01 >= wall - 0.005 - 1e-12


def test_real_time_pace_counts_caught_up_periods_and_skips_beyond_the_bound():
    pace = RealTimePace(0.01, now=100.0, k=7, max_catch_up_s=1.0)
    k = 7
    for now in (100.01, 100.02, 100.37):  # two on time, then a 0.35 s late tick
        n, skipped = pace.due(now, k)
        k += n
    assert k - 7 == 37 and pace.caught_up == 34 and pace.skipped_s == 0.0
    n, skipped = pace.due(103.87, k)  # a 3.5 s stall: 1 s integrated, 2.5 s skipped
    assert n == 100 and skipped == pytest.approx(2.5) and pace.skipped_s == pytest.approx(2.5)
    k += n
    # the base moved on by the skipped time: the next on-time tick owes one period, not 250
    assert pace.due(103.88, k) == (1, 0.0)


@pytest.mark.parametrize('period', [0.0, -0.01, math.nan])
def test_real_time_pace_needs_a_positive_period(period):
    with pytest.raises(ValueError, match='period'):
        RealTimePace(period, 0.0, 0)

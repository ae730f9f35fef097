"""Two real processes exchange nav_msgs/Odometry over DDS under the isolation settings."""
import json
import os
import time

import pytest

from auv_bringup_scripts.launch.procutil import pid_alive

pytestmark = pytest.mark.ros


def test_two_processes_exchange_odometry_and_are_gone_afterwards(procs):
    env = procs.env()
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert env['RMW_IMPLEMENTATION'] == 'rmw_fastrtps_cpp'
    assert env['ROS_DOMAIN_ID'] == str(procs.domain_id) != os.environ.get('ROS_DOMAIN_ID')
    listener = procs.python('listener', '-m', 'tests.support.odom_echo', 'listen', '5', '30')
    talker = procs.python('talker', '-m', 'tests.support.odom_echo', 'talk', '0', '60')
    assert listener.wait(timeout=40) == 0, procs.log('listener')
    lines = [json.loads(x) for x in procs.log('listener').splitlines() if x.startswith('{')]
    assert len(lines) == 5
    for rec in lines:
        k = rec['position'][0]
        assert rec['position'] == [k, 2.0, 3.5]
        assert rec['stamp_ns'] == int(k) * 50_000_000
        assert rec['nu'] == [1.5, 0, 0, 0, 0, 0.1]
    assert pid_alive(talker.pid)
    codes = procs.stop_all()
    assert codes['talker'] == 0, procs.log('talker')  # Ctrl-C ends it cleanly
    for p in (listener, talker):
        assert not pid_alive(p.pid)


def test_fixture_ends_processes_even_when_the_test_fails(ros_domain, tmp_path):
    """The ProcessSet teardown runs in a finally: simulate a failing test body."""
    from tests.conftest import ProcessSet
    ps = ProcessSet(ros_domain, str(tmp_path))
    talker = ps.python('talker', '-m', 'tests.support.odom_echo', 'talk', '0', '60')
    try:
        with pytest.raises(ZeroDivisionError):
            try:
                1 / 0
            finally:
                ps.stop_all()
    finally:
        ps.stop_all()
    deadline = time.monotonic() + 5
    while pid_alive(talker.pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not pid_alive(talker.pid)

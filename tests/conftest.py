"""Test-suite isolation: a private ROS_DOMAIN_ID, localhost-only discovery, and process fixtures.

* Each pytest process (and each xdist worker) locks its own ``ROS_DOMAIN_ID`` with an ``flock``ed
  file under the temp dir, starting from a value derived from its pid, so two runs on the same
  machine never share a domain. Tests that start nodes get yet another locked domain per test.
* ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and ``RMW_IMPLEMENTATION=rmw_fastrtps_cpp`` are set for
  the suite and for every child.
* :func:`procs` starts real processes in their own process groups and guarantees, even when the
  test fails, that every one of them is ended (by pid / process group) and gone afterwards.
"""
import os
import sys
import tempfile

import pytest

from auv_msgs_py import transport

from auv_bringup_scripts.launch.procutil import allocate_domain, ISOLATION, isolated_env, pid_alive, \
    release_domain, start_process, stop_process

def pytest_configure(config):
    os.environ.update(ISOLATION)
    transport.use_loopback()  # as every project process does (the probe too)
    os.environ['ROS_DOMAIN_ID'] = str(allocate_domain())
    os.environ.setdefault('ROS_LOG_DIR', os.path.join(tempfile.gettempdir(), 'auv-adrc-ros-log'))


def pytest_report_header(config):
    return (f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} "
            f"ROS_AUTOMATIC_DISCOVERY_RANGE={os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE']} "
            f"RMW_IMPLEMENTATION={os.environ['RMW_IMPLEMENTATION']}")


@pytest.fixture
def ros_domain():
    """A ROS domain id locked for this test only."""
    dom = allocate_domain()
    yield dom
    release_domain(dom)


class ProcessSet:
    """Real child processes of one test; each in its own process group, logs in ``tmp_path``."""

    def __init__(self, domain_id, log_dir):
        self.domain_id = domain_id
        self.log_dir = log_dir
        self.procs = {}

    def env(self, **extra):
        return isolated_env(self.domain_id, extra=extra)

    def start(self, name, argv, env=None):
        out = open(os.path.join(self.log_dir, f'{name}.log'), 'wb')
        proc = start_process(argv, env=env or self.env(), stdout=out, stderr=out)
        proc.log_path = out.name
        out.close()
        self.procs[name] = proc
        return proc

    def python(self, name, *args, **kw):
        """Start ``python args...`` with the suite's interpreter."""
        return self.start(name, [sys.executable, *args], **kw)

    def log(self, name):
        with open(self.procs[name].log_path, 'rb') as f:
            return f.read().decode(errors='replace')

    def stop(self, name, **kw):
        return stop_process(self.procs[name], **kw)

    def stop_all(self):
        codes = {}
        for name in reversed(list(self.procs)):
            codes[name] = stop_process(self.procs[name])
        return codes

    def pids(self):
        return [p.pid for p in self.procs.values()]


@pytest.fixture
def procs(ros_domain, tmp_path):
    """Start real processes for a test; all of them are ended and verified gone at teardown."""
    ps = ProcessSet(ros_domain, str(tmp_path))
    try:
        yield ps
    finally:
        ps.stop_all()
        left = [pid for pid in ps.pids() if pid_alive(pid)]
        assert not left, f'processes still running after teardown: {left}'

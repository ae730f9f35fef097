# Copyright 2026 auv-adrc contributors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""
Process primitives shared by bringup, the CLI and the test fixtures.

Every child is started in its own session (so it leads its own process group and a signal to
the group reaches its children too) with the isolation environment of :func:`isolated_env`.
:func:`stop_process` ends a child the way ``ros2 launch`` does: SIGINT, wait, SIGTERM, wait,
SIGKILL -- addressed to the child's process group, never to a process we did not start.
"""
import fcntl
import os
import signal
import subprocess
import time

from auv_msgs_py import transport

__all__ = ['isolated_env', 'start_process', 'stop_process', 'pid_alive', 'group_alive',
           'signal_group', 'allocate_domain', 'release_domain']

#: Discovery stays on this machine; Fast DDS is the RMW the project is tested with.
ISOLATION = {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
             'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp'}


def isolated_env(domain_id=None, base=None, extra=None):
    """
    A copy of ``base`` (default ``os.environ``) with the isolation settings enforced.

    ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` is forced unless the caller explicitly passes a
    different value in ``extra`` (only tests that create their own network namespaces do).
    """
    env = dict(os.environ if base is None else base)
    env.update(ISOLATION)
    if domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(int(domain_id))
    env.setdefault('PYTHONUNBUFFERED', '1')
    if extra:
        env.update({k: str(v) for k, v in extra.items()})
    transport.use_loopback(env)  # user data over UDP loopback, not SHM (auv_msgs_py.transport)
    return env


def _parent_death_signal(sig):
    """
    A ``preexec_fn`` asking Linux to send ``sig`` to the child when its parent dies.

    libc is loaded here, in the parent: the child of a threaded parent must not import anything.
    """
    try:
        import ctypes
        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):  # not Linux: the supervisor's own cleanup still runs
        return None
    signum = int(sig)

    def preexec():
        prctl(1, signum, 0, 0, 0)  # PR_SET_PDEATHSIG
    return preexec


_DOMAIN_RANGE = range(1, 101)  # 0 is everyone's default; > 101 collides with ephemeral ports
_LOCKS = {}


def allocate_domain(start=None):
    """
    Lock and return a ROS_DOMAIN_ID that no other user of this function on the machine holds.

    The lock is an ``flock`` on ``<tmp>/auv-adrc-ros-domain-<id>.lock``, released by
    :func:`release_domain` or when the process ends (so a crashed run frees its domain).
    """
    import tempfile
    n = len(_DOMAIN_RANGE)
    start = (os.getpid() * 7 + len(_LOCKS) * 13) % n if start is None else start
    for k in range(n):
        dom = _DOMAIN_RANGE[(start + k) % n]
        if dom in _LOCKS:
            continue
        f = open(os.path.join(tempfile.gettempdir(), f'auv-adrc-ros-domain-{dom}.lock'), 'w')
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            continue
        _LOCKS[dom] = f
        return dom
    raise RuntimeError('no free ROS_DOMAIN_ID in 1..100: too many runs on this machine')


def release_domain(dom):
    """Give back a domain id taken with :func:`allocate_domain`."""
    f = _LOCKS.pop(dom, None)
    if f is not None:
        fcntl.flock(f, fcntl.LOCK_UN)
        f.close()


def start_process(argv, env=None, stdout=None, stderr=None, cwd=None, parent_death_signal=None):
    """
    Start ``argv`` as the leader of a new process group; return the ``Popen``.

    ``parent_death_signal`` (e.g. ``signal.SIGTERM``, Linux only) is sent to the child if the
    starting thread's process dies without stopping it (a supervisor killed with -9); start such
    children from the main thread, since Linux ties the signal to the thread that forked.
    """
    preexec = _parent_death_signal(parent_death_signal) if parent_death_signal else None
    return subprocess.Popen(argv, env=env if env is not None else isolated_env(),
                            stdout=stdout, stderr=stderr, stdin=subprocess.DEVNULL,
                            cwd=cwd, start_new_session=True, preexec_fn=preexec)


def pid_alive(pid):
    """True while a process with this pid exists and is not a zombie."""
    try:
        with open(f'/proc/{pid}/stat', 'rb') as f:
            state = f.read().rsplit(b')', 1)[1].split()[0]
        return state not in (b'Z', b'X')
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return False


def group_alive(pgid):
    """True while a live (not zombie) process is in process group ``pgid``."""
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    # killpg(0) succeeds while zombies remain; look for a live member.
    for entry in os.listdir('/proc'):
        if entry.isdigit():
            try:
                if os.getpgid(int(entry)) == pgid and pid_alive(int(entry)):
                    return True
            except (ProcessLookupError, PermissionError):
                continue
    return False


def signal_group(pgid, sig):
    """Send ``sig`` to process group ``pgid`` (a group already gone is no error)."""
    try:
        os.killpg(pgid, sig)
    except ProcessLookupError:
        pass


def stop_process(proc, sigint_timeout=5.0, sigterm_timeout=3.0, on_signal=None, sigint=True):
    """
    End ``proc`` and its process group: SIGINT, then SIGTERM, then SIGKILL.

    Returns the exit code of the leader (negative signal number when killed by a signal).
    Waits until no member of the group is alive, so nothing is left behind. ``on_signal``, if
    given, is called with each signal as it is sent (for logging escalations). ``sigint=False``
    starts with SIGTERM: a Python process still importing dies of it quietly, where SIGINT would
    print a KeyboardInterrupt traceback (an rclpy node already up handles both alike).
    """
    pgid = proc.pid  # start_new_session made the child its own group leader
    steps = ((signal.SIGINT, sigint_timeout), (signal.SIGTERM, sigterm_timeout),
             (signal.SIGKILL, 5.0))
    for sig, timeout in steps if sigint else steps[1:]:
        if proc.poll() is not None and not group_alive(pgid):
            break
        if on_signal is not None:
            on_signal(sig)
        signal_group(pgid, sig)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if proc.poll() is not None and not group_alive(pgid):
                break
            time.sleep(0.02)
    return proc.wait(timeout=5.0)

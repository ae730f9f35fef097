"""Helpers shared by the end-to-end tests (issue 8): ``auv bringup`` with the real nodes, pids of
its children, and reading the in-test probe's records.

Generic helpers are imported from the integration suite (``wait_for`` of a log pattern,
``diag_levels`` of a node), not copied.
"""
import os
import re
import subprocess
import sys

from tests.support.probe import wait_for as _poll

from tests.integration.test_bringup import STOP_S, wait_for  # noqa: F401  (re-exported)
from tests.integration.test_nodes import CONTROLLERS, diag_levels  # noqa: F401

BIN = os.path.dirname(sys.executable)
AUV = os.path.join(BIN, 'auv')


def exe(name):
    return os.path.join(BIN, name)


def child_pid(procs, bringup, name):
    """Pid of the newest instance of ``name`` that ``auv bringup`` started or respawned."""
    pids = re.findall(rf'(?:started|respawned) {re.escape(name)} \(pid (\d+)\)', procs.log(bringup))
    assert pids, f'{name} was never started:\n' + procs.log(bringup)[-3000:]
    return int(pids[-1])


def run_cli(argv, env, timeout=60, cwd=None):
    """Run a CLI to completion; returns (exit code, stdout + stderr)."""
    r = subprocess.run(argv, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, timeout=timeout, cwd=cwd)
    return r.returncode, r.stdout.decode(errors='replace')


def diag_values(probe, node_name):
    """``[(t, level, message, {key: value})]`` of one node's /diagnostics statuses."""
    from auv_msgs_py import topics
    out = []
    for t, arr in probe.received(topics.DIAGNOSTICS):
        for st in arr.status:
            if st.name == node_name:
                out.append((t, st.level, st.message, {kv.key: kv.value for kv in st.values}))
    return out


def joint_series(probe, topic, joint):
    """``[(t_receipt, stamp_ns, value)]`` of one joint on a JointState topic."""
    from auv_msgs_py import convert
    out = []
    for t, m in probe.received(topic):
        if joint in m.name:
            i = list(m.name).index(joint)
            arr = m.velocity if joint == 'propeller' else m.position
            if len(arr) > i:
                out.append((t, convert.stamp_to_ns(m.header.stamp), float(arr[i])))
    return out


def resets(log, node):
    """``[(stamp_s, applied)]`` a controller logged as where it took (back) control:
    its ``in control from the state stamped <s> s, from the applied <joint> <value>`` lines, in
    the order logged. Only ``node``'s own lines: another loop's reset is not this one's."""
    return [(float(a), float(b)) for a, b in re.findall(
        rf'\[{re.escape(node)}\]: in control from the state stamped (\d+\.\d+) s, from the '
        r'applied \w+ (-?\d+\.?\d*(?:e[-+]?\d+)?)', log)]


def first_fault(log, node):
    """The first line in which ``node`` reported losing its state -- ``state gap: ...`` (found
    by on_state) or ``... FAILSAFE`` (found by the watchdog) -- as a ``re.Match`` whose group 1
    is the report; None if it reported neither. On a busy core another loop can report a gap
    of its own in the same run, so a whole-log search would name the wrong node's."""
    return re.search(rf'\[{re.escape(node)}\]: (state gap: no odom for \d+\.\d+ s'
                     r'|no odom for more than [\d.]+ s: FAILSAFE)', log)


wait_until = _poll  # one polling helper for every test (tests/support/probe.py)

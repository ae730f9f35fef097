"""``auv bringup`` faults made loud (issue 11, part 2), with the small fake nodes of
``bringup_fixtures``: a second bringup on the same domain and namespace refuses to start and
names the running nodes; ``--record`` into a missing or read-only folder starts nothing; a
recorder that dies mid-run makes bringup exit 1 saying what was lost; a real Ctrl-C at any
moment of ``bringup --record`` leaves a file ``auv bag info`` opens, never a traceback."""
import os
import re
import signal
import subprocess

import pytest

from auv_bringup_scripts.launch.procutil import allocate_domain, isolated_env, release_domain
from tests.integration.test_bringup import AUV, child_pids, controller, PLANT, STOP_S, \
    system_file, wait_for
from tests.support.probe import wait_for as wait_until

pytestmark = pytest.mark.ros



def test_a_second_bringup_refuses_and_names_the_running_nodes(procs, tmp_path):
    system = system_file(tmp_path, PLANT + controller())
    procs.start('first', [AUV, 'bringup', system])
    wait_for(procs, 'first', r'all 2 processes ready', timeout=40)
    second = procs.start('second', [AUV, 'bringup', system])
    assert second.wait(timeout=30) == 1, procs.log('second')
    log = procs.log('second')
    assert re.search(r'error: (/depth_controller, /plant|/plant, /depth_controller) already '
                     r'running in ROS domain \d+ \(another auv bringup\?\); starting nothing', log), log
    assert 'started' not in log and 'Traceback' not in log, log
    # another namespace on the same domain, and the same names on another domain, still start
    procs.start('ns', [AUV, 'bringup', system, '--ns', '/auv2'])
    wait_for(procs, 'ns', r'all 2 processes ready', timeout=40)
    other = allocate_domain()
    try:
        procs.start('domain', [AUV, 'bringup', system, '--domain-id', str(other)])
        wait_for(procs, 'domain', r'all 2 processes ready', timeout=40)
        assert procs.stop('domain') == 0
    finally:
        release_domain(other)
    assert procs.stop('ns') == 0
    assert procs.procs['first'].poll() is None, 'the running bringup was disturbed'
    assert procs.stop('first') == 0


@pytest.mark.parametrize('where', ['missing', 'read-only'])
def test_record_into_a_folder_it_cannot_write_starts_nothing(procs, tmp_path, where):
    if where == 'missing':
        out, reason = tmp_path / 'no' / 'such' / 'run.mcap', 'does not exist'
    else:
        # /sys refuses new files even to root (chmod would not stop root)
        out, reason = '/sys/run.mcap', 'is not writable'
    system = system_file(tmp_path, PLANT)
    proc = procs.start('bringup', [AUV, 'bringup', system, '--record', str(out)])
    assert proc.wait(timeout=30) == 2
    log = procs.log('bringup')
    assert 'cannot record here: ' in log and f'directory' in log and reason in log, log
    assert 'nothing was started' in log and 'started plant' not in log and 'Traceback' not in log


def test_a_recorder_killed_mid_run_makes_bringup_exit_1_saying_what_was_lost(procs, tmp_path):
    out = tmp_path / 'run.mcap'
    procs.start('bringup', [AUV, 'bringup', system_file(tmp_path, PLANT), '--record', str(out)])
    wait_for(procs, 'bringup', r'all 2 processes ready', timeout=40)
    wait_for(procs, 'bringup', r'recorder: recording to')
    rec = int(re.search(r'started recorder \(pid (\d+)\)', procs.log('bringup')).group(1))
    os.kill(rec, signal.SIGKILL)
    wait_for(procs, 'bringup', r'recorder ended \(killed by SIGKILL \(-9\)\); not restarted')
    assert procs.procs['bringup'].poll() is None  # the vehicle goes on
    assert procs.stop('bringup', sigint_timeout=STOP_S) == 1
    log = procs.log('bringup')
    assert re.search(rf'error: recorder died \(killed by SIGKILL \(-9\)\) at \d+\.\d s; '
                     rf'{re.escape(str(out))} is truncated: run auv bag repair '
                     rf'{re.escape(str(out))}', log), log[-2000:]
    assert 'bringup ended with exit code 1' in log


@pytest.mark.parametrize('delay', [0.3, 0.5, 0.8, 1.5, 'recorder started', 'recording'])
def test_ctrl_c_early_in_bringup_record_leaves_a_readable_file(procs, tmp_path, delay):
    """A real SIGINT (as a terminal's Ctrl-C) ``delay`` s after start: whatever bringup was
    doing (importing, planning, starting the recorder), no traceback; if the recorder was started,
    its file opens with ``auv bag info`` (complete, or truncated and repairable). Two moments are
    chosen by what happened: just as bringup started the recorder (it is still importing rclpy),
    and once it records."""
    out = tmp_path / 'run.mcap'
    system = system_file(tmp_path, PLANT)
    log_path = tmp_path / 'bringup.log'
    with open(log_path, 'wb') as f:
        proc = subprocess.Popen(
            [AUV, 'bringup', system, '--record', str(out)], env=procs.env(), stdout=f,
            stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True,
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    proc.log_path = str(log_path)
    procs.procs['bringup'] = proc  # ended and checked by the fixture in any case
    if isinstance(delay, float):
        wait_until(lambda: proc.poll() is not None, delay, period=0.01)
    else:
        marker = 'started recorder' if delay == 'recorder started' else 'recorder: recording to'
        assert wait_until(lambda: marker in procs.log('bringup'), 60, period=0.01), \
            procs.log('bringup')
    proc.send_signal(signal.SIGINT)
    code = proc.wait(timeout=60)
    log = procs.log('bringup')
    if log.startswith('Fatal Python error: init_import_site'):
        # SIGINT while the interpreter itself starts (site import: no project code has run,
        # nothing can catch it); seen at 0.2 s on a busy machine. Nothing was started.
        assert not child_pids(log) and not out.exists(), log
        print(f'{delay} s: Ctrl-C interrupted Python start-up itself (outside auv)')
        return
    assert 'Traceback' not in log and 'KeyboardInterrupt' not in log, log
    pids = child_pids(log)
    if 'started recorder' not in log:  # stopped before it started anything: says so
        assert not pids, log
        assert (code == 130 and 'interrupted' in log) or \
            (code == 0 and 'SIGINT received' in log), (code, log)
        return
    assert code == 0, (code, log)
    r = subprocess.run([AUV, 'bag', 'info', str(out)], env=procs.env(), capture_output=True,
                       text=True, timeout=60)
    text = r.stdout + r.stderr
    assert 'Traceback' not in text, text
    assert r.returncode == 0 and 'Status:            complete' in text, (delay, text, log)

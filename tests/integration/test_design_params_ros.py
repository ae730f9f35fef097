"""A real controller node's design parameters: ``auto`` or a number, the value in effect on
/diagnostics (issue 12, "parameters as data").

Only controller processes (no plant): a controller publishes its status once a second from the
start, odom or not, and its parameter services answer from the start.
"""
import os
import subprocess
import sys

from diagnostic_msgs.msg import DiagnosticArray
import pytest

from auv_adrc_controller.runtime import loop_parameters
from auv_msgs_py import topics
from tests.support.probe import Probe

pytestmark = pytest.mark.ros
BIN = os.path.dirname(sys.executable)
TUNED_DEPTH_OMEGA_C = '0.233482 (tuned)'  # config/tuned_gains.yaml, adrc_improved, depth


@pytest.fixture
def probe(ros_domain):
    p = Probe(ros_domain)
    yield p
    p.close()


def status_values(probe, node_name):
    """The key/value pairs of the latest /diagnostics status of ``node_name`` (or None)."""
    for _, arr in reversed(probe.received(topics.DIAGNOSTICS)):
        for st in arr.status:
            if st.name == node_name:
                return {kv.key: kv.value for kv in st.values}
    return None


def wait_in_effect(probe, node_name, expected, timeout=30.0):
    """Wait until the node reports every ``in_effect.<name>: value`` of ``expected``."""
    def seen():
        values = status_values(probe, node_name) or {}
        return all(values.get(f'in_effect.{k}') == v for k, v in expected.items())
    ok = probe.wait_for(seen, timeout)
    got = {k: v for k, v in (status_values(probe, node_name) or {}).items()
           if k.startswith('in_effect.')}
    assert ok, (expected, got)
    return got


def test_a_node_reports_the_design_values_in_effect_and_their_source(procs, probe):
    probe.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    procs.start('auto', [os.path.join(BIN, 'depth_controller'), '--ros-args', '-r',
                         '__ns:=/a', '-p', 'omega_c:=auto'])
    procs.start('pid', [os.path.join(BIN, 'depth_controller'), '--ros-args', '-r', '__ns:=/p',
                        '-p', 'controller:=pid', '-p', 'pid.kd_theta:=0.0', '-p', 'td_r:=1'])
    got = wait_in_effect(probe, '/a/depth_controller', {'omega_c': TUNED_DEPTH_OMEGA_C,
                                                        'pid.kd_theta': '2 (derived)'})
    # one key per design parameter, every one with its source
    auto = [row[0] for row in loop_parameters('depth') if row[1] == 'auto']
    assert sorted(got) == sorted(f'in_effect.{k}' for k in auto) and all(v.endswith(('(set)', '(tuned)', '(derived)'))
                                  for v in got.values()), got
    wait_in_effect(probe, '/p/depth_controller', {
        'pid.kd_theta': '0 (set)',        # 0 is a gain, not "derived"
        'td_r': '1 (set)',                # an integer on the command line is a number
        'pid.kpz': '0.186916 (tuned)',    # the pid family's tuned default
        'omega_c': '0.254026 (derived)'})  # not tuned for pid: derived at u0
    assert probe.get_parameters('/a/depth_controller', ['omega_c', 'omega_o']) == ['auto', 'auto']
    assert probe.get_parameters('/p/depth_controller', ['pid.kd_theta']) == [0.0]
    assert 'tuned: omega_c=0.233482' in procs.log('auto')  # the start-up line says the same


def test_auv_param_set_auto_after_a_number_goes_back_to_the_auto_value(procs, probe):
    probe.subscribe(topics.DIAGNOSTICS, DiagnosticArray)
    procs.start('ctl', [os.path.join(BIN, 'depth_controller')])

    def auv(*args):
        r = subprocess.run([os.path.join(BIN, 'auv'), 'param', *args], env=procs.env(),
                           capture_output=True, text=True, timeout=60)
        return r.returncode, r.stdout.strip(), r.stderr.strip()

    wait_in_effect(probe, '/depth_controller', {'omega_c': TUNED_DEPTH_OMEGA_C})
    assert auv('get', '/depth_controller', 'omega_c') == (0, 'String value is: auto', '')
    assert auv('set', '/depth_controller', 'omega_c', '0.3')[:2] == (0, 'Set parameter successful')
    wait_in_effect(probe, '/depth_controller', {'omega_c': '0.3 (set)'})
    assert auv('get', '/depth_controller', 'omega_c')[1] == 'Double value is: 0.3'
    # refused with the parameter's name; the old value stays
    code, _, err = auv('set', '/depth_controller', 'omega_c', 'fast')
    assert code == 1 and "omega_c: expected auto or a finite number [rad/s], got 'fast'" in err
    code, _, err = auv('set', '/depth_controller', 'omega_c', 'true')
    assert code == 1 and 'omega_c: expected auto or a finite number [rad/s], got True' in err
    assert auv('get', '/depth_controller', 'omega_c')[1] == 'Double value is: 0.3'
    assert auv('set', '/depth_controller', 'omega_c', 'auto')[:2] == (0, 'Set parameter successful')
    wait_in_effect(probe, '/depth_controller', {'omega_c': TUNED_DEPTH_OMEGA_C})
    assert auv('get', '/depth_controller', 'omega_c')[1] == 'String value is: auto'
    assert procs.procs['ctl'].poll() is None, procs.log('ctl')


@pytest.mark.parametrize('value, reason', [
    ('fast', "omega_c: expected auto or a finite number [rad/s], got 'fast'"),
    ('true', 'omega_c: expected auto or a finite number [rad/s], got True'),
])
def test_a_bad_design_value_at_start_up_exits_2_naming_it(procs, value, reason):
    p = procs.start('ctl', [os.path.join(BIN, 'depth_controller'), '--ros-args', '-p',
                            f'omega_c:={value}'])
    assert p.wait(timeout=60) == 2, procs.log('ctl')
    assert reason in procs.log('ctl'), procs.log('ctl')

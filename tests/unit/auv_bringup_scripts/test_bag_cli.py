"""``auv bag`` without DDS traffic: info output, bad inputs -> clear message, exit code, no traceback."""
import os

import pytest

from auv_bringup_scripts import cli
from auv_bringup_scripts.bag.writer import BagWriter
from auv_bringup_scripts.nodes import player

T0 = 1_700_000_000_000_000_000


def _bag(path, n=200):
    from std_msgs.msg import Float64
    with BagWriter(path, chunk_size=2048) as w:
        w.add_topic('/setpoint/depth', 'std_msgs/msg/Float64')
        for i in range(n):
            w.write_message('/setpoint/depth', Float64(data=float(i)), T0 + i * 10_000_000)
    return path


def run(capsys, *argv):
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    assert 'Traceback' not in err and 'Traceback' not in out
    return code, out, err


def test_info(tmp_path, capsys):
    p = _bag(str(tmp_path / 'a.mcap'))
    code, out, err = run(capsys, 'bag', 'info', p)
    assert code == 0, err
    assert 'Duration:          1.990000000s' in out
    assert 'Messages:          200' in out and 'zstd' in out and 'complete' in out
    assert 'Topic: /setpoint/depth | Type: std_msgs/msg/Float64 | Count:     200 | Rate:   100.00 Hz' \
        in out


def test_info_truncated_is_reported_and_repairable(tmp_path, capsys):
    p = _bag(str(tmp_path / 'a.mcap'), n=2000)
    data = open(p, 'rb').read()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:len(data) // 2])
    code, out, err = run(capsys, 'bag', 'info', str(cut))
    assert code == 1 and 'TRUNCATED' in out and 'truncated' in err
    assert 'Messages:' in out
    fixed = str(tmp_path / 'fixed.mcap')
    code, out, err = run(capsys, 'bag', 'repair', str(cut), '-o', fixed)
    assert code == 0
    code, out, err = run(capsys, 'bag', 'info', fixed)
    assert code == 0 and 'complete' in out


@pytest.mark.parametrize('kind', ['missing', 'not_mcap', 'directory', 'empty'])
def test_bad_inputs(tmp_path, capsys, kind):
    p = tmp_path / 'x.mcap'
    if kind == 'not_mcap':
        p.write_text('hello, I am a text file\n')
    elif kind == 'directory':
        p.mkdir()
    elif kind == 'empty':
        p.write_bytes(b'')
    for verb in ('info', 'play'):
        code, out, err = run(capsys, 'bag', verb, str(p))
        assert code == 1
        assert str(p) in err
        assert {'missing': 'no such file', 'not_mcap': 'not an MCAP', 'empty': 'not an MCAP',
                'directory': 'directory'}[kind] in err


def test_play_unknown_type_in_foreign_bag(tmp_path, capsys):
    p = str(tmp_path / 'foreign.mcap')
    with BagWriter(p) as w:
        w.add_topic('/thing', 'foreign_msgs/msg/Thing', qos_yaml='')
        w.write('/thing', b'\x00\x01\x00\x00abcd', T0)
    code, out, err = run(capsys, 'bag', 'play', p)
    assert code == 1
    assert 'foreign_msgs/msg/Thing is not installed' in err and 'nothing to play' in err
    code, out, err = run(capsys, 'bag', 'info', p)
    assert code == 0 and 'foreign_msgs/msg/Thing' in out


def test_record_refuses_existing_and_unwritable(tmp_path, capsys):
    p = _bag(str(tmp_path / 'a.mcap'))
    before = open(p, 'rb').read()
    code, out, err = run(capsys, 'bag', 'record', '-o', p, '-a')
    assert code == 1 and 'exists' in err and '--overwrite' in err
    assert open(p, 'rb').read() == before
    code, out, err = run(capsys, 'bag', 'record', '-o', str(tmp_path / 'no' / 'dir.mcap'), '-a')
    assert code == 1 and 'does not exist' in err
    target = '/sys/x.mcap' if os.geteuid() == 0 else '/proc/x.mcap'
    code, out, err = run(capsys, 'bag', 'record', '-o', target, '-a')
    assert code == 1 and target in err


def test_usage_errors(tmp_path, capsys):
    code, out, err = run(capsys, 'bag', 'record', '-o', str(tmp_path / 'a.mcap'))
    assert code == 2 and '-a' in err
    with pytest.raises(SystemExit) as e:
        cli.main(['bag', 'play', 'x.mcap', '--rate', '0'])
    assert e.value.code == 2
    with pytest.raises(SystemExit):
        cli.main(['bag', 'play', 'x.mcap', '--remap', 'nonsense'])
    assert run(capsys, 'bag')[0] == 2


def test_player_pure_helpers():
    assert player.parse_remaps(['odom:=/auv1/odom']) == {'/odom': '/auv1/odom'}
    with pytest.raises(ValueError):
        player.parse_remaps(['odom'])
    assert player.plan([10, 20, 30], 10, offset_s=0, rate=2.0) == [0, 5, 10]
    assert player.plan([10, 1_000_000_010], 10, offset_s=0.5) == [None, 500_000_000]
    from auv_msgs_py import qos
    assert player.qos_from_metadata(qos.rosbag2_qos_yaml([qos.SETPOINT])) == \
        ('reliable', 'transient_local', 1)
    assert player.qos_from_metadata('') == ('reliable', 'volatile', 10)
    two = qos.rosbag2_qos_yaml([qos.SETPOINT, qos.STATE])
    assert player.qos_from_metadata(two) == ('reliable', 'volatile', 10)
    legacy = '- history: 1\n  depth: 5\n  reliability: 2\n  durability: 2\n'
    assert player.qos_from_metadata(legacy) == ('best_effort', 'volatile', 5)


def test_recorder_pure_helpers():
    from auv_bringup_scripts import recorder as R
    cfg = R.RecorderConfig(output='x.mcap', topics=['odom'], all_topics=False)
    avail = {'/odom': ['nav_msgs/msg/Odometry'], '/rosout': ['rcl_interfaces/msg/Log'],
             '/auv1/odom': ['nav_msgs/msg/Odometry']}
    assert R.select_topics(avail, cfg) == {'/odom': 'nav_msgs/msg/Odometry'}
    assert R.select_topics(avail, cfg, '/auv1') == {'/auv1/odom': 'nav_msgs/msg/Odometry'}
    cfg = R.RecorderConfig(output='x.mcap', all_topics=True, exclude='^/auv1')
    assert R.select_topics(avail, cfg) == {'/odom': 'nav_msgs/msg/Odometry'}
    cfg = R.RecorderConfig(output='x.mcap', regex='odom$')
    assert set(R.select_topics(avail, cfg)) == {'/odom', '/auv1/odom'}
    assert R.match_qos([('reliable', 'transient_local')]) == ('reliable', 'transient_local')
    assert R.match_qos([('reliable', 'transient_local'), ('best_effort', 'volatile')]) == \
        ('best_effort', 'volatile')
    assert R.offered_specs('/auv1/setpoint/depth', [('reliable', 'transient_local')])[0].depth == 1

"""The pure parts of ``auv param|topic|node``: message filling/printing, parameter values and
files, rate statistics, argument validation (no node, no DDS)."""
import math

import pytest
import yaml
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, ParameterValue
from std_msgs.msg import Float64, UInt8

from auv_bringup_scripts import cli, msgtypes
from auv_bringup_scripts.launch import param_check
from auv_bringup_scripts.verbs import param, topic


# ------------------------------------------------------------------------------ msgtypes

def test_message_class_resolves_both_spellings_and_names_what_is_wrong():
    assert msgtypes.message_class('std_msgs/msg/Float64') is Float64
    assert msgtypes.message_class('nav_msgs/Odometry') is Odometry
    for bad, why in (('std_msgs/msg/Nope', "has no message 'Nope'"),
                     ('no_such_pkg/msg/X', "package 'no_such_pkg' is not installed"),
                     ('Float64', 'expected pkg/msg/Type')):
        with pytest.raises(LookupError, match=why):
            msgtypes.message_class(bad)


def test_fill_message_sets_nested_fields_and_converts_ints_to_floats():
    m = msgtypes.fill_message(Odometry(), {
        'header': {'frame_id': 'world_ned'}, 'pose': {'pose': {'position': {'z': 3}}}})
    assert m.header.frame_id == 'world_ned'
    assert m.pose.pose.position.z == 3.0 and isinstance(m.pose.pose.position.z, float)
    assert m.pose.pose.orientation.w == 1.0  # untouched fields keep their defaults
    stamped = msgtypes.fill_message(Odometry(), {'header': {'stamp': 'now'}})
    assert stamped.header.stamp.sec > 1_600_000_000


@pytest.mark.parametrize('cls, values, why', [
    (Float64, {'dat': 1.0}, "Float64 has no field 'dat'"),
    (Float64, {'data': 'deep'}, "data: expected a number, got 'deep'"),
    (Float64, {'data': True}, 'data: expected a number, got True'),
    (UInt8, {'data': 256}, 'outside the uint8 range'),
    (Odometry, {'pose': {'covariance': [0.0] * 35}}, 'pose.covariance: expected exactly 36'),
    (Odometry, {'pose': {'pose': 3}}, 'pose.pose: expected a mapping'),
    (Odometry, {'child_frame_id': 5}, 'child_frame_id: expected a string'),
])
def test_fill_message_refuses_what_the_message_cannot_hold(cls, values, why):
    with pytest.raises(ValueError, match=why):
        msgtypes.fill_message(cls(), values)


def test_message_to_yaml_is_ros2_topic_echo_layout():
    m = msgtypes.fill_message(Odometry(), {'header': {'frame_id': 'w'},
                                           'pose': {'pose': {'position': {'x': 1.5}}}})
    text = msgtypes.message_to_yaml(m, truncate_length=2)
    assert text.startswith('header:\n  stamp:\n    sec: 0\n    nanosec: 0\n  frame_id: w\n'
                           "child_frame_id: ''\npose:\n  pose:\n    position:\n      x: 1.5\n")
    assert '  covariance:\n  - 0.0\n  - 0.0\n  - \'...\'\n' in text
    assert yaml.safe_load(msgtypes.message_to_yaml(m))['pose']['covariance'] == [0.0] * 36
    assert msgtypes.message_to_yaml(Float64(data=10.0)) == 'data: 10.0\n'


def test_select_field_walks_the_path_and_names_the_missing_part():
    m = Odometry()
    m.pose.pose.position.z = 4.0
    assert msgtypes.select_field(m, 'pose.pose.position.z') == 4.0
    with pytest.raises(ValueError, match="pose.pose has no field 'covariance'"):
        msgtypes.select_field(m, 'pose.pose.covariance')


# ------------------------------------------------------------------------------ param

def test_values_are_read_as_yaml_and_converted_to_the_declared_type():
    double, string = 3, 4
    assert param.parse_value('0.4') == 0.4 and param.parse_value('3') == 3
    assert param.parse_value('[1, 2.5]') == [1, 2.5] and param.parse_value('{a: 1}') == '{a: 1}'
    assert param.coerce(3, double) == 3.0 and isinstance(param.coerce(3, double), float)
    assert math.isnan(param.coerce(param.parse_value('nan'), double))
    assert param.coerce(param.parse_value('-inf'), double) == -math.inf
    assert param.coerce(param.parse_value('12'), string, text='12') == '12'
    assert param.coerce(True, double) is True  # a wrong type goes through: the node refuses it
    assert param.coerce('abc', double) == 'abc'
    msg = param.parameter_msg('omega_c', param.coerce(1, double), double)
    assert (msg.name, msg.value.type, msg.value.double_value) == ('omega_c', double, 1.0)


def test_a_dynamically_typed_parameter_keeps_the_type_it_was_read_with():
    """A design gain (auto or a number) currently holding auto is declared STRING: 0.4 still
    goes as a double, and auto as the string whatever the current type (auv param set/load)."""
    double, string = 3, 4
    assert param.coerce(param.parse_value('0.4'), string, text='0.4', dynamic=True) == 0.4
    assert param.coerce(param.parse_value('auto'), double, text='auto', dynamic=True) == 'auto'
    assert math.isnan(param.coerce(param.parse_value('nan'), string, text='nan', dynamic=True))
    msg = param.parameter_msg('omega_c', param.coerce('auto', double, dynamic=True), double)
    assert (msg.value.type, msg.value.string_value) == (string, 'auto')


def test_get_and_describe_print_like_ros2_param():
    assert param.format_get(ParameterValue(type=3, double_value=0.3)) == 'Double value is: 0.3'
    assert param.format_get(ParameterValue(type=4, string_value='adrc')) == \
        'String value is: adrc'
    assert param.format_get(ParameterValue(type=3, double_value=0.3), hide_type=True) == '0.3'
    d = ParameterDescriptor(name='dt', type=3, description='step [s]', read_only=True,
                            floating_point_range=[FloatingPointRange(from_value=1e-4,
                                                                     to_value=0.05)])
    assert param.format_descriptor(d).splitlines() == [
        'Parameter name: dt', '  Type: double', '  Description: step [s]', '  Constraints:',
        '    Read only: true', '    Min value: 0.0001', '    Max value: 0.05']


def _loaded(tmp_path, text, full_name, use_wildcard=True):
    """What ``auv param load`` takes from a file holding ``text``: {name: (value, line)}."""
    f = tmp_path / 'params.yaml'
    f.write_text(text)
    return param_check.node_parameters(param_check.read_parameter_file(str(f)), full_name,
                                       use_wildcard)


def test_dump_text_loads_back_with_nesting_wildcards_and_lines(tmp_path):
    values = {'omega_c': 0.35, 'pid.kp_theta': 2.0, 'pid.tz': 5.0, 'controller': 'adrc'}
    text = param.dump_text('/auv1/depth_controller', values)
    assert text.startswith('/auv1/depth_controller:\n  ros__parameters:\n    controller: adrc\n')
    assert '    pid:\n      kp_theta: 2.0\n      tz: 5.0\n' in text
    got = _loaded(tmp_path, text, '/auv1/depth_controller')
    assert {k: v for k, (v, _) in got.items()} == values
    # every value knows its line, nested ones included (errors say file:line)
    assert got['controller'][1] == 3 and got['pid.tz'][1] == text.splitlines().index(
        '      tz: 5.0') + 1
    # a gain left at auto dumps as the plain string and loads back as it
    auto = param.dump_text('/d', {'omega_c': 'auto', 'pid.kd_theta': 0.0})
    assert '    omega_c: auto\n' in auto
    assert {k: v for k, (v, _) in _loaded(tmp_path, auto, '/d').items()} == {
        'omega_c': 'auto', 'pid.kd_theta': 0.0}
    data = yaml.safe_load(text)
    data['/**'] = {'ros__parameters': {'omega_c': 9.0, 'state_timeout': 1.0}}
    data['/*/depth_controller'] = {'ros__parameters': {'u0': 1.0, 'max_depth': 1e2}}
    both = yaml.safe_dump(data).replace('100.0', '1e2')     # rcl reads 1e2 as a double
    got = _loaded(tmp_path, both, '/auv1/depth_controller')
    assert got['omega_c'][0] == 0.35 and got['state_timeout'][0] == 1.0 and got['u0'][0] == 1.0
    assert got['max_depth'][0] == 100.0
    assert 'state_timeout' not in _loaded(tmp_path, both, '/auv1/depth_controller',
                                          use_wildcard=False)
    assert _loaded(tmp_path, both, '/plant', use_wildcard=False) == {}
    with pytest.raises(param_check.ParameterFileError, match='not a ROS parameter section'):
        _loaded(tmp_path, 'plant:\n  dt: 1\n', '/plant')
    with pytest.raises(param_check.ParameterFileError, match=r'params.yaml:3: invalid YAML'):
        _loaded(tmp_path, 'plant:\n  ros__parameters: {dt: [1\n', '/plant')


# ------------------------------------------------------------------------------ topic

def test_rate_stats_are_ros2_topic_hz_statistics():
    rs = topic.RateStats(window=3)
    assert rs.stats() is None
    for t in (0.0, 0.1, 0.3, 0.4, 0.5):  # intervals 0.1 0.2 0.1 0.1; the window keeps 3
        rs.add(t)
    rate, lo, hi, std, n = rs.stats()
    mean = (0.2 + 0.1 + 0.1) / 3
    assert n == 3 and rate == pytest.approx(1 / mean)
    assert (lo, hi) == (pytest.approx(0.1), pytest.approx(0.2))
    assert std == pytest.approx(math.sqrt(((0.2 - mean) ** 2 + 2 * (0.1 - mean) ** 2) / 3))
    assert topic.format_rate((100.0, 0.009, 0.011, 0.0003, 500)) == \
        'average rate: 100.000\n\tmin: 0.009s max: 0.011s std dev: 0.00030s window: 500'


@pytest.mark.parametrize('argv, why', [
    (['param', 'get', '/n', 'p', '--domain-id', '300'], 'ROS domain ids are 0..232'),
    (['param', 'get', '/n'], 'required: PARAM'),
    (['param', 'list', '--spin-time', '-1'], 'must be a finite number >= 0'),
    (['topic', 'hz', '/odom', '--window', '0'], 'must be >= 1'),
    (['topic', 'pub', '/x', 'std_msgs/msg/Float64', '--once', '--times', '3'],
     'not allowed with argument'),
    (['topic', 'echo', '/odom', '--ns', 'bad ns'], 'is not a ROS namespace'),
    (['node', 'info'], 'required: NODE'),
    (['node'], 'required: {list,info}'),
])
def test_bad_arguments_exit_2_before_any_node(argv, why, capsys):
    with pytest.raises(SystemExit) as e:
        cli.build_parser().parse_args(argv)
    assert e.value.code == 2
    assert why in capsys.readouterr().err

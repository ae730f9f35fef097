"""system.yaml -> [ProcessSpec]: the pure half of ``auv bringup`` (no processes, no rclpy)."""
import os
import subprocess
import sys
import textwrap

import pytest

from auv_bringup_scripts import cli
from auv_bringup_scripts.launch import processes
from auv_bringup_scripts.launch.processes import (build_specs, default_system_file, load_system,
                                                  SystemFileError)
from auv_bringup_scripts.yaml_lines import load_yaml_with_lines


def fake_resolver(package, executable):
    known = {'auv_model': {'plant'}, 'pkg': {'node_a', 'node_b'},
             'auv_adrc_controller': {'speed_controller', 'depth_controller', 'heading_controller'},
             'auv_bringup_scripts': {'recorder', 'mission_player', 'vehicle_container'}}
    if package not in known:
        raise LookupError(f'package {package!r} not found')
    if executable not in known[package]:
        raise LookupError(f'package {package!r} has no executable {executable!r}; it has: '
                          + ', '.join(sorted(known[package])))
    return [f'/bin/{executable}']


def specs_of(text, tmp_path=None, **kw):
    src = str(tmp_path / 'system.yaml') if tmp_path is not None else 'system.yaml'
    data = load_yaml_with_lines(textwrap.dedent(text), src, error=SystemFileError)
    return build_specs(data, src, resolver=fake_resolver, share_dir=lambda p: f'/share/{p}', **kw)


def errors_of(text, **kw):
    with pytest.raises(SystemFileError) as exc:
        specs_of(text, **kw)
    return exc.value


TWO_NODES = '''\
defaults:
  respawn_delay: 0.5
  max_respawns: 2
nodes:
  first:
    package: pkg
    executable: node_a
    ready_topic: odom
    required: true
    parameters: {rate: 50.0, enabled_flag: true, label: abc, count: 3, gains: [1.0, 2.0]}
    remaps: {odom: odom_raw}
    env: {FOO: bar}
  second:
    package: pkg
    executable: node_b
    respawn: false
    log_level: warn
'''


def test_default_system_file_describes_the_vehicle():
    path = processes.default_system_file()
    assert os.path.isfile(path)
    specs = build_specs(processes.load_system(path), path, resolver=fake_resolver)
    assert [s.name for s in specs] == ['plant', 'speed_controller', 'depth_controller',
                                       'heading_controller']
    plant = specs[0]
    assert plant.argv[:2] == ('/bin/plant', '--ros-args')
    assert ('-r', '__node:=plant') == plant.argv[2:4]
    assert plant.ready_topic == 'odom' and plant.ready_topic_fqn == '/odom'
    assert all(s.required and s.respawn and s.max_respawns == 3 for s in specs)
    assert all(s.ready_topic == 'actuators/cmd' for s in specs[1:])
    # a controller is ready when *its own* joint shows up on the shared actuators/cmd topic
    assert [s.ready_match for s in specs] == [(), (('name', 'propeller'),),
                                              (('name', 'stern_plane'),), (('name', 'rudder'),)]
    # the shipped parameter file of each node is passed with --params-file
    assert [os.path.basename(s.params_file) for s in specs] == [
        'plant.yaml', 'speed_controller.yaml', 'depth_controller.yaml', 'heading_controller.yaml']
    for s in specs:
        for f in s.params_files:
            assert os.path.isfile(f)
            assert ('--params-file', f) == s.argv[s.argv.index(f) - 1:s.argv.index(f) + 1]


def test_specs_carry_argv_policy_and_environment():
    first, second = specs_of(TWO_NODES)
    assert first.argv == ('/bin/node_a', '--ros-args', '-r', '__node:=first',
                          '-p', 'rate:=50.0', '-p', 'enabled_flag:=true', '-p', 'label:=abc',
                          '-p', 'count:=3', '-p', 'gains:=[1.0, 2.0]', '-r', 'odom:=odom_raw')
    assert first.env == {'FOO': 'bar'}
    assert (first.required, first.respawn, first.respawn_delay, first.max_respawns) == \
        (True, True, 0.5, 2)
    assert second.respawn is False and second.required is False
    assert second.argv[-2:] == ('--log-level', 'warn')
    assert first.fqn == '/first' and first.params_file is None


def test_namespace_and_vehicles():
    specs = specs_of(TWO_NODES, namespace='/auv7')
    assert ('-r', '__ns:=/auv7') == specs[0].argv[4:6]
    assert specs[0].ready_topic_fqn == '/auv7/odom' and specs[0].fqn == '/auv7/first'

    text = TWO_NODES.replace('    required: true\n', '    required: true\n'
                             '    initial_position: true\n')
    text += 'vehicles:\n  spacing: {north: 5.0, east: 20.0}\n'
    specs = specs_of(text, vehicles=3)
    assert [s.name for s in specs] == ['auv1/first', 'auv1/second', 'auv2/first', 'auv2/second',
                                       'auv3/first', 'auv3/second']
    firsts = [s for s in specs if s.node_name == 'first']
    assert [s.namespace for s in firsts] == ['/auv1', '/auv2', '/auv3']
    positions = []
    for s in firsts:
        argv = ' '.join(s.argv)
        positions.append(tuple(float(argv.split(f'{k}:=')[1].split()[0])
                               for k in ('initial_north', 'initial_east', 'initial_depth')))
    # vehicle i (0-based) starts at i * spacing
    assert positions == [(0.0, 0.0, 0.0), (5.0, 20.0, 0.0), (10.0, 40.0, 0.0)]
    assert 'initial_north' not in ' '.join(specs[1].argv)  # only initial_position nodes


def test_record_and_mission_wrap_the_nodes(tmp_path):
    specs = specs_of(TWO_NODES, record='out.mcap', mission='m.yaml', exit_when_done=True,
                     namespace='/auv1')
    rec, mis = specs[0], specs[-1]
    assert rec.kind == 'recorder' and rec.name == 'recorder'
    assert rec.argv[:4] == ('/bin/recorder', '-o', os.path.abspath('out.mcap'), '-a')
    assert rec.respawn is False and rec.stop_timeout == 10.0
    assert mis.kind == 'mission' and mis.shutdown_on_exit
    assert mis.argv[:3] == ('/bin/mission_player', os.path.abspath('m.yaml'), '--exit-when-done')
    assert '__ns:=/auv1' in mis.argv
    topics_only = specs_of(TWO_NODES + 'recorder:\n  topics: [odom, /clock]\n', record='o.mcap',
                           vehicles=2)[0]
    assert topics_only.argv[3:6] == ('/auv1/odom', '/auv2/odom', '/clock')


def test_params_files_resolve_share_dirs_and_relative_paths(tmp_path):
    (tmp_path / 'p.yaml').write_text('/**:\n  ros__parameters:\n    a: 1.0\n')
    (tmp_path / 'not_ros.yaml').write_text('a: 1\n')
    text = f'''\
    nodes:
      n:
        package: pkg
        executable: node_a
        params_files:
          - p.yaml
          - {{path: missing.yaml, optional: true}}
          - {tmp_path}/p.yaml
    '''
    (spec,) = specs_of(text, tmp_path)
    assert spec.params_files == (str(tmp_path / 'p.yaml'),) * 2
    assert spec.argv.count('--params-file') == 2
    err = errors_of(text.replace('optional: true', 'optional: false'), tmp_path=tmp_path)
    assert err.errors[0][:2] == (7, 'nodes.n.params_files[1]') and 'not found' in str(err)
    err = errors_of(text.replace('- p.yaml', '- not_ros.yaml'), tmp_path=tmp_path)
    assert 'not_ros.yaml:1: a: not a ROS parameter section' in str(err) and err.errors[0][0] == 6


@pytest.mark.parametrize('text, line, key, words', [
    ('nodes:\n  a:\n    package: pkg\n    executable: node_a\n    respawn_dely: 1\n',
     5, 'nodes.a.respawn_dely', 'unknown key'),
    ('nodes:\n  a:\n    package: pkg\n    executable: node_a\n    max_respawns: -1\n',
     5, 'nodes.a.max_respawns', 'integer >= 0'),
    ('nodes:\n  a:\n    package: pkg\n    executable: node_a\n    respawn: maybe\n',
     5, 'nodes.a.respawn', 'true or false'),
    ('nodes:\n  a:\n    package: pkg\n    executable: nope\n',
     4, 'nodes.a.executable', 'it has: node_a, node_b'),
    ('nodes:\n  a:\n    executable: node_a\n', 3, 'nodes.a.package', 'missing'),
    ('defaults:\n  ready_timeout: .nan\nnodes:\n  a: {package: pkg, executable: node_a}\n',
     2, 'defaults.ready_timeout', 'finite'),
    ('nodes:\n  a:\n    package: pkg\n    executable: node_a\n    env: {ROS_DOMAIN_ID: 3}\n',
     5, 'nodes.a.env.ROS_DOMAIN_ID', '--domain-id'),
    ('nodes:\n  a:\n    package: pkg\n    executable: node_a\n    remaps: {__ns: /x}\n',
     5, 'nodes.a.remaps.__ns', 'namespace'),
    ('nodes:\n  a:\n    package: pkg\n    executable: node_a\n    parameters:\n      x: .inf\n',
     6, 'nodes.a.parameters.x', 'finite'),
    ('namespace: not a namespace\nnodes:\n  a: {package: pkg, executable: node_a}\n',
     1, 'namespace', 'valid name'),
    ('nodes: []\n', 1, 'nodes', 'non-empty mapping'),
    ('version: 1\n', 1, 'nodes', 'missing'),
])
def test_errors_name_the_key_and_the_line(text, line, key, words):
    err = errors_of(text)
    assert (err.errors[0][0], err.errors[0][1]) == (line, key), err.errors
    assert words in err.errors[0][2]
    assert f'system.yaml:{line}: {key}: ' in str(err)


def test_yaml_syntax_errors_and_duplicate_keys_have_lines():
    err = errors_of('nodes:\n  a:\n    package: pkg\n    package: pkg\n')
    assert err.errors[0][0] == 4 and 'duplicate key' in err.errors[0][2]
    err = errors_of('nodes:\n  a: [unclosed\n')
    assert err.errors[0][0] >= 2 and 'invalid YAML' in err.errors[0][2]


def test_every_error_is_reported_at_once():
    err = errors_of('nodes:\n  a:\n    package: pkg\n    executable: nope\n    bogus: 1\n'
                    '  b:\n    package: pkg\n    executable: node_b\n    respawn_delay: x\n')
    assert [e[0] for e in err.errors] == [4, 5, 9]


def test_format_param():
    assert processes.format_param(1.0) == '1.0'
    assert processes.format_param(False) == 'false'
    assert processes.format_param('10') == "'10'"  # a numeric-looking string stays a string
    assert processes.format_param([1, 2]) == '[1, 2]'


def test_bringup_with_a_bad_file_exits_2_and_starts_nothing(tmp_path, capsys, monkeypatch):
    from auv_bringup_scripts.launch import orchestrate

    def no_start(*a, **k):
        raise AssertionError('the orchestrator must not be created for a bad file')
    monkeypatch.setattr(orchestrate, 'Orchestrator', no_start)
    bad = tmp_path / 'bad.yaml'
    bad.write_text('nodes:\n  plant:\n    package: auv_model\n    executable: plant\n'
                   '    respawn_delay: soon\n')
    assert cli.main(['bringup', str(bad)]) == 2
    err = capsys.readouterr().err
    assert f'{bad}:5: nodes.plant.respawn_delay: must be a finite number' in err
    assert 'Traceback' not in err
    mission = tmp_path / 'm.yaml'
    mission.write_text('steps:\n  - set: {depth: 500}\n')
    assert cli.main(['bringup', '--mission', str(mission)]) == 2
    assert f'{mission}:2: steps[0].set.depth' in capsys.readouterr().err
    assert cli.main(['bringup', str(tmp_path / 'missing.yaml')]) == 2
    assert 'cannot read the system file' in capsys.readouterr().err
    existing = tmp_path / 'run.mcap'
    existing.write_bytes(b'')
    assert cli.main(['bringup', '--record', str(existing)]) == 2
    assert 'pass --overwrite' in capsys.readouterr().err
    assert cli.main(['bringup', '--exit-when-done']) == 2
    assert 'needs --mission' in capsys.readouterr().err


def test_bringup_dry_run_prints_the_plan(capsys):
    assert cli.main(['bringup', '--dry-run', '--vehicles', '2']) == 0
    out = capsys.readouterr().out
    assert 'auv2/plant:' in out and '__ns:=/auv2' in out and 'initial_east:=20.0' in out


# ----------------------------------------------------------------- auv run / package lookup

AUV = os.path.join(os.path.dirname(sys.executable), 'auv')


def test_installed_packages_and_share_dirs():
    from auv_bringup_scripts import paths
    pkgs = paths.ros_packages()
    assert 'plant' in pkgs['auv_model']
    assert {'speed_controller', 'depth_controller', 'heading_controller'} <= set(
        pkgs['auv_adrc_controller'])
    argv = paths.find_executable('auv_model', 'plant')
    assert os.path.basename(argv[-1]) == 'plant' or 'auv_model.nodes.plant' in argv[-1]
    share = paths.share_dir('auv_bringup_scripts')
    assert os.path.isfile(os.path.join(share, 'package.xml'))
    assert os.path.isfile(os.path.join(share, 'config', 'system.yaml'))
    with pytest.raises(LookupError):
        paths.share_dir('no_such_package_here')


@pytest.mark.parametrize('argv, words', [
    (['auv_modl', 'plant'], "package 'auv_modl' not found; installed ROS packages with "
                            'executables: auv_adrc_controller'),
    (['auv_model', 'plnt'], "package 'auv_model' has no executable 'plnt'; it has: plant"),
])
def test_run_with_a_wrong_name_lists_what_exists(argv, words):
    r = subprocess.run([AUV, 'run', *argv], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2
    assert words in r.stdout + r.stderr


def test_run_execs_the_entry_point_with_its_arguments():
    r = subprocess.run([AUV, 'run', 'auv_bringup_scripts', 'auv', 'run', '--list'],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stderr
    assert 'auv_model: plant' in r.stdout
    # --ros-args and everything after it reach the executable unchanged
    r = subprocess.run([AUV, 'run', 'auv_bringup_scripts', 'auv', 'setpoint', 'depth', '-1',
                        '--ros-args', '-r', '__ns:=/x'], capture_output=True, text=True,
                       timeout=30)
    assert r.returncode == 2 and 'outside the allowed range' in r.stderr


def test_exit_reasons_and_prefixes():
    import io

    from auv_bringup_scripts.launch.orchestrate import describe_exit, Orchestrator
    assert describe_exit(-9) == 'killed by SIGKILL (-9)'
    assert describe_exit(3) == 'exit code 3'
    specs = specs_of(TWO_NODES)
    plain = Orchestrator(specs, out=io.StringIO(), monitor=False)
    assert plain.color is False  # not a TTY
    plain.log('hello')
    assert plain.out.getvalue() == '[bringup] hello\n'
    coloured = Orchestrator(specs, out=io.StringIO(), color=True, monitor=False)
    assert coloured._prefix('first', 0) == '\033[36m[first]  \033[0m'
    assert coloured._prefix('second', 1) != coloured._prefix('first', 0)


def test_command_line_overrides_and_sim_time():
    first, second, mission = specs_of(
        TWO_NODES, overrides=[('first', 'rate', 20.0), ('*', 'verbose', True)], sim_time=True,
        mission='m.yaml')
    argv = ' '.join(first.argv)
    assert '-p rate:=20.0' in argv and '-p rate:=50.0' not in argv  # the override wins
    assert '-p use_sim_time:=true' in argv and '-p verbose:=true' in argv
    assert '-p use_sim_time:=true' in ' '.join(second.argv)
    assert '-p use_sim_time:=true' in ' '.join(mission.argv)
    err = errors_of(TWO_NODES, overrides=[('thrid', 'x', 1)])
    assert "--set thrid.x: no node 'thrid'" in str(err)


def test_set_option_parsing(capsys):
    from auv_bringup_scripts import cli
    args = cli.build_parser().parse_args(['bringup', '--set', 'plant.lockstep:=true',
                                          '--set', '*.gains:=[1, 2]', '--set', 'a.s:=text',
                                          '--set', 'b.r=1e2', '--set', 'c.e:=a=b'])
    assert args.overrides == [('plant', 'lockstep', True), ('*', 'gains', [1, 2]),
                              ('a', 's', 'text'), ('b', 'r', 100.0), ('c', 'e', 'a=b')]
    with pytest.raises(SystemExit) as exc:
        cli.build_parser().parse_args(['bringup', '--set', 'plant'])
    assert exc.value.code == 2 and 'NODE.PARAM:=VALUE' in capsys.readouterr().err


VEHICLE = '''\
nodes:
  plant: {package: auv_model, executable: plant, parameters: {publish_rate: 50.0}}
  depth_controller:
    package: auv_adrc_controller
    executable: depth_controller
  other: {package: pkg, executable: node_a}
'''


@pytest.mark.parametrize('overrides, words', [
    ([('depth_controller', 'omega_cc', 0.3)],
     '--set depth_controller.omega_cc: not a parameter of depth_controller (did you mean '
     'omega_c?)'),
    ([('depth_controller', 'omega_c', 'nan')], '--set depth_controller.omega_c: nan is not finite'),
    ([('depth_controller', 'omega_c', -1.0)],
     '--set depth_controller.omega_c: -1 is outside the allowed range [0.001, 100] rad/s'),
    ([('depth_controller', 'b0_pitch', 1.6)],    # the stern plane's effect has the other sign
     '--set depth_controller.b0_pitch: 1.6 is outside the allowed range [-100, -1e-06] '
     '(rad/s^2)/rad'),
    ([('depth_controller', 'td', 'bogus')], 'td must be one of'),
    ([('plant', 'dt', 1)], '--set plant.dt: 1 is outside the allowed range [0.0001, 0.05] s'),
    ([('plant', 'lockstep', 'yes please')], 'must be true or false'),
    ([('plant', 'lockstep_joints', ['elevator'])], "unknown joints ['elevator']"),
    ([('*', 'omega_cc', 1.0)], '--set *.omega_cc: no node of this system declares it'),
    ([('depth_controller', 'omega_c', 'fast')],
     "--set depth_controller.omega_c: expected auto or a finite number [rad/s], got 'fast'"),
    ([('depth_controller', 'pid.kd_theta', True)],
     '--set depth_controller.pid.kd_theta: expected auto or a finite number [s], got True'),
])
def test_set_is_checked_against_the_declared_parameters(overrides, words):
    assert words in str(errors_of(VEHICLE, overrides=overrides))


def test_valid_parameters_and_unknown_nodes_pass_the_check():
    specs = specs_of(VEHICLE, overrides=[('depth_controller', 'omega_c', 0.3),
                                         ('depth_controller', 'omega_o', 'auto'),
                                         ('depth_controller', 'pid.kd_theta', 0.0),
                                         ('depth_controller', 'td', 'fhan'),
                                         ('plant', 'dt', 0.01), ('*', 'state_timeout', 1),
                                         ('other', 'anything', 'goes'),
                                         ('*', 'use_sim_time', True)])
    assert '-p omega_c:=0.3' in ' '.join(specs[1].argv)
    assert '-p omega_o:=auto' in ' '.join(specs[1].argv)
    assert '-p pid.kd_theta:=0.0' in ' '.join(specs[1].argv)
    assert '-p anything:=goes' in ' '.join(specs[2].argv)  # a node we know nothing about
    err = errors_of(VEHICLE.replace('publish_rate: 50.0', 'publish_rat: 50.0'))
    assert 'nodes.plant.parameters.publish_rat: not a parameter of plant (did you mean ' \
        'publish_rate?)' in str(err)


def test_ready_match_validation_and_matching():
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    from auv_bringup_scripts.launch.orchestrate import _field_matches
    text = ('nodes:\n  a:\n    package: pkg\n    executable: node_a\n'
            '    ready_topic: actuators/cmd\n    ready_match: {name: rudder}\n')
    (spec,) = specs_of(text)
    assert spec.ready_match == (('name', 'rudder'),)
    err = errors_of(text.replace('{name: rudder}', '{name: [a, b]}'))
    assert err.errors[0][:2] == (6, 'nodes.a.ready_match.name')
    err = errors_of(text.replace('    ready_topic: actuators/cmd\n', ''))
    assert err.errors[0][:2] == (5, 'nodes.a.ready_match') and 'ready_topic' in str(err)
    assert _field_matches(JointState(name=['rudder']), 'name', 'rudder')
    assert not _field_matches(JointState(name=['stern_plane']), 'name', 'rudder')
    assert _field_matches(JointState(), 'header.frame_id', '')
    assert _field_matches(Float64(data=2.0), 'data', 2.0)
    assert not _field_matches(Float64(data=2.0), 'nope', 2.0)


def test_compose_puts_each_vehicles_plant_and_controllers_in_one_container():
    path = processes.default_system_file()
    system = processes.load_system(path)
    plain = build_specs(system, path, resolver=fake_resolver, vehicles=2, record='r.mcap',
                        overrides=[('depth_controller', 'u0', 1.4)])
    composed = build_specs(system, path, resolver=fake_resolver, vehicles=2, record='r.mcap',
                           overrides=[('depth_controller', 'u0', 1.4)], compose=True)
    assert [s.name for s in composed] == ['recorder', 'auv1/vehicle', 'auv2/vehicle']
    nodes = [s for s in plain if s.kind == 'node']
    members = [m for s in composed if s.kind == 'container' for m in s.members]
    assert members == nodes          # same names, namespaces, arguments, ready topics
    c = composed[1]
    assert c.argv[0] == '/bin/vehicle_container' and c.namespace == '/auv1'
    for m in c.members:              # each node keeps exactly the --ros-args of its own process
        i = c.argv.index(m.node_args[0], c.argv.index(f'{m.package}/{m.executable}'))
        assert c.argv[i:i + len(m.node_args)] == m.node_args
    assert [t.fqn for t in c.targets] == ['/auv1/plant', '/auv1/speed_controller',
                                          '/auv1/depth_controller', '/auv1/heading_controller']
    # the system-file key does the same; --no-compose wins over it
    keyed = dict(system, compose=True)
    assert [s.name for s in build_specs(keyed, path, resolver=fake_resolver)] == ['vehicle']
    assert len(build_specs(keyed, path, resolver=fake_resolver, compose=False)) == 4
    err = errors_of('compose: maybe\nnodes: {a: {package: pkg, executable: node_a}}\n')
    assert 'compose' in str(err)


def test_container_arguments_are_split_per_node():
    from auv_bringup_scripts.nodes.vehicle_container import split_groups
    assert split_groups(['--node', 'auv_model/plant', '--ros-args', '-p', 'a:=1',
                         '--node', 'auv_adrc_controller/depth_controller']) == [
        ('auv_model/plant', ['--ros-args', '-p', 'a:=1']),
        ('auv_adrc_controller/depth_controller', [])]
    for bad in ([], ['--node'], ['x'], ['--node', 'pkg/nope']):
        with pytest.raises(ValueError):
            split_groups(bad)


def test_parameter_files_are_checked_with_their_lines(tmp_path):
    """A typo or a bad value in a node's parameter file names the file and its line (issue 12)."""
    (tmp_path / 'ctl.yaml').write_text(
        '/**:\n  ros__parameters:\n    use_sim_time: false\n    publish_rate: 50.0\n'
        '/auv2/depth_controller:\n  ros__parameters:\n    pid:\n      kd_thta: 1.0\n'
        '/elsewhere/depth_controller:\n  ros__parameters:\n    bogus: 1\n'
        '/*/depth_controller:\n  ros__parameters:\n    omega_o_pitch: 0.0\n')
    text = '''\
    nodes:
      depth_controller:
        package: auv_adrc_controller
        executable: depth_controller
        params_files: [ctl.yaml]
    '''
    err = errors_of(text, tmp_path=tmp_path, vehicles=2)
    f = tmp_path / 'ctl.yaml'
    assert [e[:2] for e in err.errors] == [(5, 'nodes.depth_controller.params_files[0]')] * 2
    # /** may hold other nodes' parameters (publish_rate is the plant's); /elsewhere is not
    # this system's; the namespaced and the one-token wildcard sections are
    assert str(err).splitlines() == [
        f'{tmp_path}/system.yaml:5: nodes.depth_controller.params_files[0]: {f}:8: '
        'pid.kd_thta: not a parameter of /auv2/depth_controller (did you mean pid.kd_theta?)',
        f'{tmp_path}/system.yaml:5: nodes.depth_controller.params_files[0]: {f}:14: '
        'omega_o_pitch: 0 is outside the allowed range [0.001, 100] rad/s']
    # one vehicle (/depth_controller): only the /** section applies, and it is fine
    (f.with_name('one.yaml')).write_text(f.read_text().replace('/*/depth_controller', '/x/y'))
    (spec,) = specs_of(text.replace('ctl.yaml', 'one.yaml'), tmp_path)
    assert spec.params_files == (str(tmp_path / 'one.yaml'),)
    # a value the loop refuses in combination names the file's line too
    f.write_text('depth_controller:\n  ros__parameters:\n    omega_c: 3.0\n    omega_o: 2.0\n')
    err = errors_of(text, tmp_path=tmp_path)
    assert str(err) == (f'{tmp_path}/system.yaml:5: nodes.depth_controller.params_files[0]: '
                        f'{f}:4: omega_o: omega_o (2.0) must exceed omega_c (3.0)')


def test_system_file_reference_is_the_generated_text():
    """docs/system_file.md is the tables of launch/system_file.py, so no key's default, range or
    meaning can go stale there (regenerate with ``python -m
    auv_bringup_scripts.launch.system_file > docs/system_file.md``)."""
    import pathlib
    from auv_bringup_scripts.launch import system_file
    root = pathlib.Path(__file__).resolve().parents[3]
    assert (root / 'docs' / 'system_file.md').read_text() == system_file.reference()


def test_every_key_of_the_shipped_system_file_is_a_table_row():
    from auv_bringup_scripts.launch import system_file as sf
    system = load_system(default_system_file())
    assert set(system) <= sf.names(sf.TOP)
    assert set(system['defaults']) <= sf.names(sf.POLICY)
    for node in system['nodes'].values():
        assert set(node) <= sf.names(sf.NODE)
    for section, table in (('recorder', sf.RECORDER), ('mission_player', sf.MISSION_PLAYER),
                           ('foxglove', sf.FOXGLOVE)):
        shipped = dict(system[section])
        assert set(shipped) <= sf.names(table)
        # the shipped values of these sections are the tables' defaults
        assert shipped == {k: v for k, v in {r.name: r.default for r in table}.items()
                           if k in shipped}, section
    assert processes.DEFAULTS == {'respawn': True, 'respawn_delay': 1.0, 'max_respawns': 3,
                                  'required': False, 'ready_timeout': 30.0, 'env': {},
                                  'stop_timeout': 5.0}


def test_a_policy_value_outside_its_row_is_refused_with_its_line():
    text = ('defaults:\n  respawn_delay: -1\n  max_respawns: 1.5\n  log_level: loud\n'
            'nodes:\n  plant: {package: auv_model, executable: plant, ready_timeout: -2}\n')
    with pytest.raises(SystemFileError) as exc:
        build_specs(load_yaml_with_lines(text, 'sys.yaml'), 'sys.yaml',
                    resolver=lambda p, e: ['x'])
    errors = {key: (line, msg) for line, key, msg in exc.value.errors}
    assert errors['defaults.respawn_delay'] == (2, 'must be a finite number >= 0.0, got -1')
    assert errors['defaults.max_respawns'] == (3, 'must be an integer >= 0, got 1.5')
    assert errors['defaults.log_level'][0] == 4
    assert 'debug, info, warn, error, fatal' in errors['defaults.log_level'][1]
    assert errors['nodes.plant.ready_timeout'][0] == 6


def test_auv_compose_sets_the_default_of_a_file_without_the_key(tmp_path):
    """The environment is the CLI's business (verbs/bringup.compose_default), passed to
    build_specs as compose_if_unset; the flag and the file's key both win over it."""
    from auv_bringup_scripts.verbs import bringup
    keyed = tmp_path / 'keyed.yaml'
    keyed.write_text(open(processes.default_system_file()).read() + 'compose: false\n')

    def names(argv, value):
        args = cli.build_parser().parse_args(['bringup', *argv])
        return [s.name for s in bringup.plan(args, environ={'AUV_COMPOSE': value})]
    assert names([], '1') == ['vehicle']
    assert names([], 'ON') == ['vehicle']
    assert len(names(['--no-compose'], '1')) == 4                     # the flag wins
    assert len(names([str(keyed)], 'yes')) == 4                       # the file wins
    assert len(names([], 'off')) == 4 and len(names([], '')) == 4     # the default: per node
    with pytest.raises(SystemFileError) as exc:
        names([], 'sometimes')
    assert "AUV_COMPOSE='sometimes': must be 1/true/yes/on or 0/false/no/off" in str(exc.value)

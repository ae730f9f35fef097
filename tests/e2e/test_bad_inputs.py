"""Bad-input catalogue (issue 8, item 4): one table-driven test over every input surface.

Surfaces and what each case must end with:

* **topics** of a running vehicle (setpoints, actuator commands, odom): a log line naming the
  refused value, every node still running;
* **parameters at run time** (``set_parameters``): refused with a reason (substring), old value kept;
* **parameters at start** (``--ros-args -p`` / ``--params-file``), **CLI arguments** of every
  ``auv`` verb, **YAML files** (system, mission, scenario, vehicle, ROS params) and **MCAP files**
  (empty, truncated, garbage, foreign types): a clear message, a clean non-zero exit code, no
  Python traceback;
* **nothing lost**: a recorder runs through all node-level cases; afterwards it reports every
  received message written, and its /odom has no gap (the plant never stalled).

The node-level cases share one vehicle (plant + three controllers + recorder) started once inside
the test; the process cases run a few at a time beside it. The test prints how many cases it tried.
"""
import concurrent.futures
import json
import math
import os
import re
import sys
import time

from nav_msgs.msg import Odometry
import pytest
from sensor_msgs.msg import JointState

from auv_bringup_scripts.launch.procutil import allocate_domain, isolated_env, release_domain
from auv_msgs_py import convert, topics
from tests.e2e.util import AUV, CONTROLLERS, exe, run_cli, wait_for
from tests.support.probe import Probe

# ~230 command lines and a vehicle: minutes on a 2-core machine that other jobs keep busy
pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(900)]

BATCH = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'cli_batch.py')
#: Node start-up cases that also run as real processes (one per kind of failure).
REAL_PROCESS_SAMPLE = {'plant -p dt:=abc (type)', 'plant --params-file malformed',
                       'depth_controller -p td:=bogus', 'speed_controller -p state_timeout:=-1',
                       'vehicle file (plant): veh_malformed'}

NAN, INF = math.nan, math.inf


# ------------------------------------------------------------------------------ the files

def write_files(d, valid_mcap):
    """Every bad file of the catalogue, in directory ``d``; returns {name: path}."""
    files = {
        # system files (auv bringup)
        'sys_unknown_key': 'nodes:\n  plant: {command: [x], bogus: 1}\n',
        'sys_wrong_type': 'defaults: {respawn: maybe}\nnodes:\n  plant: {command: [x]}\n',
        'sys_non_finite': 'defaults: {respawn_delay: .nan}\nnodes:\n  plant: {command: [x]}\n',
        'sys_malformed': 'nodes:\n  plant: [\n',
        'sys_empty': '',
        'sys_nodes_list': 'nodes: [plant]\n',
        # missions
        'mis_nan': 'steps:\n  - set: {depth: .nan}\n',
        'mis_unknown_step': 'steps:\n  - jump: 3\n',
        'mis_empty_steps': 'mission:\n  steps: []\n',
        'mis_malformed': 'steps: [\n',
        'mis_wrong_type': 'steps:\n  - set: {depth: 3}\n  - wait: depth\n    timeout: soon\n',
        'mis_empty': '',
        # scenarios (auv sim)
        'scn_nan': 'scenario:\n  name: x\n  duration: .nan\n  setpoints: []\n',
        'scn_unknown_key': 'scenario:\n  name: x\n  duration: 10\n  bogus_key: 1\n',
        'scn_malformed': 'scenario: [1, 2\n',
        'scn_empty': '',
        'scn_wrong_type': 'scenario:\n  duration: ten\n',
        'scn_setpoint_range': 'scenario:\n  duration: 5\n  setpoints:\n    - {t: 0, depth: 500}\n',
        'scn_inf_initial': 'scenario:\n  duration: 5\n  initial: {speed: .inf}\n',
        # vehicle parameter files (plant / controllers vehicle_params_file)
        'veh_inf': 'fin_max: .inf\n',
        'veh_wrong_type': 'fin_max: fast\n',
        'veh_unknown_key': 'mass: 30.0\n',
        'veh_malformed': '[1, 2\n',
        'veh_empty': '',
        # ROS parameter files (--params-file)
        'par_malformed': '/**:\n  ros__parameters:\n    dt: [\n',
        # MCAP files
        'mcap_empty': b'',
        'mcap_garbage': bytes((i * 131 + 7) % 256 for i in range(5000)),
        'mcap_bad_body': b'\x89MCAP0\r\n' + bytes((i * 37 + 11) % 256 for i in range(3000)),
    }
    paths = {}
    for name, text in files.items():
        ext = '.mcap' if name.startswith('mcap') else '.yaml'
        p = os.path.join(d, name + ext)
        with open(p, 'wb') as f:
            f.write(text if isinstance(text, bytes) else text.encode())
        paths[name] = p
    with open(valid_mcap, 'rb') as f:
        data = f.read()
    paths['mcap_truncated'] = os.path.join(d, 'mcap_truncated.mcap')
    with open(paths['mcap_truncated'], 'wb') as f:
        f.write(data[:len(data) * 2 // 3])
    from mcap.writer import Writer
    for name, profile, schema, enc, menc, topic in (
            ('mcap_foreign_json', '', 'Thing', 'jsonschema', 'json', '/thing'),
            ('mcap_foreign_ros', 'ros2', 'foreign_msgs/msg/Thing', 'ros2msg', 'cdr', '/odom')):
        paths[name] = os.path.join(d, name + '.mcap')
        with open(paths[name], 'wb') as f:
            w = Writer(f)
            w.start(profile=profile, library='bad-input catalogue')
            sid = w.register_schema(name=schema, encoding=enc, data=b'float64 x')
            cid = w.register_channel(topic=topic, message_encoding=menc, schema_id=sid)
            for i in range(10):
                w.add_message(channel_id=cid, log_time=i * 10**8, publish_time=i * 10**8,
                              data=b'\x00\x01\x00\x00' + bytes(8))
            w.finish()
    paths['missing'] = os.path.join(d, 'does_not_exist.yaml')
    paths['missing_mcap'] = os.path.join(d, 'does_not_exist.mcap')
    paths.update(write_issue11_files(d, valid_mcap))
    return paths


def write_issue11_files(d, valid_mcap):
    """The files of issue 11 part 3: damaged MCAPs, mixed time bases, careless YAML."""
    from mcap.reader import make_reader

    from auv_bringup_scripts.bag.reader import BagReader
    from auv_bringup_scripts.bag.writer import BagWriter
    texts = {
        'scn_heading_rad': 'scenario:\n  duration: 5\n  setpoints:\n    - {t: 0, heading: 180.0}\n',
        'scn_depth_1e9': 'scenario:\n  duration: 5\n  setpoints:\n    - {t: 0, depth: 1e9}\n',
        'scn_depth_1e1': 'scenario:\n  duration: 1\n  setpoints:\n    - {t: 0, depth: 1e1}\n',
        'scn_negative_duration': 'scenario:\n  duration: -5\n',
        'scn_huge': 'scenario:\n  duration: 1e6\n  dt: 1e-4\n  period: 1e-4\n',
        'scn_string': 'just a string\n',
        'scn_unicode_name': 'scenario:\n  name: tauchgang_\u00fc\u2193\n  duration: 1\n',
        'scn_three_problems': 'scenario:\n  duration: 5\n  initial: {depht: 3}\n  noise:\n'
                              '    depth: -1\n  setpoints:\n    - {t: 0, speed: fast}\n',
        'scn_plant_range': 'scenario:\n  duration: 5\n  current: {down: 2.0}\n',
        'mis_hodl': 'steps:\n  - set: {depth: 3}\n  - hodl: 5\n',
        'sys_typo_key': 'nodes:\n  plant: {command: [x], respwn: true}\n',
        'sys_param_typo': 'nodes:\n  depth_controller:\n    package: auv_adrc_controller\n'
                          '    executable: depth_controller\n    parameters: {omega_cc: 0.3}\n',
        'sys_param_nan': 'nodes:\n  plant:\n    package: auv_model\n    executable: plant\n'
                         '    parameters: {dt: .nan}\n',
        # a controller's parameter file with a typo and a value outside its range, listed by a
        # system file (a relative path is relative to the system file)
        'ctl_params': '/depth_controller:\n  ros__parameters:\n    omega_c: 0.3\n'
                      '    omega_cc: 0.3\n/**:\n  ros__parameters:\n    omega_o: 500.0\n',
        'sys_params_file': 'nodes:\n  depth_controller:\n    package: auv_adrc_controller\n'
                           '    executable: depth_controller\n'
                           '    params_files: [ctl_params.yaml]\n',
        'ctl_not_params': '- just\n- a list\n',
        'sys_not_params_file': 'nodes:\n  depth_controller:\n    package: auv_adrc_controller\n'
                               '    executable: depth_controller\n'
                               '    params_files: [ctl_not_params.yaml]\n',
    }
    paths = {}
    for name, text in texts.items():
        paths[name] = os.path.join(d, name + '.yaml')
        with open(paths[name], 'w', encoding='utf-8') as f:
            f.write(text)
    paths['binary_yaml'] = os.path.join(d, 'binary.yaml')
    with open(paths['binary_yaml'], 'wb') as f:
        f.write(b'\xff\xfe\x00scenario: 1\n')
    paths['a_dir'] = os.path.join(d, 'a_directory')
    os.mkdir(paths['a_dir'])
    paths['unicode_missing'] = os.path.join(d, 'f\u00e4hrte_\u2603.mcap')
    # read-only folder: permissions bind everyone but root; root cannot create files in sysfs
    if os.geteuid() == 0:
        paths['read_only_dir'] = '/sys'
    else:
        paths['read_only_dir'] = os.path.join(d, 'read_only')
        os.mkdir(paths['read_only_dir'], 0o555)
    # existing good files a failed command must leave alone
    with open(valid_mcap, 'rb') as f:
        data = f.read()
    for name in ('keep.mcap', 'keep_repair.mcap'):
        paths[name] = os.path.join(d, name)
        with open(paths[name], 'wb') as f:
            f.write(data)
    paths['keep.png'] = os.path.join(d, 'keep.png')
    with open(paths['keep.png'], 'wb') as f:
        f.write(b'\x89PNG not really')
    # bit flips in one chunk of a copy chunked by size (the recorder and auv sim close chunks
    # by wall time, so their layout differs from run to run)
    reader = BagReader(valid_mcap)
    chunked = os.path.join(d, 'chunked.mcap')
    with BagWriter(chunked, chunk_size=100_000, chunk_flush_s=1e9) as w:
        for name, ts in reader.summary().topics.items():
            w.add_topic(name, ts.type, qos_yaml=ts.qos_yaml,
                        schema=(ts.schema_encoding, ts.schema_data))
        for m in reader.messages():
            w.write(m.topic, m.data, m.log_time, m.publish_time)
    with open(chunked, 'rb') as f:
        data = f.read()
        f.seek(0)
        chunks = sorted(make_reader(f).get_summary().chunk_indexes,
                        key=lambda c: c.chunk_start_offset)
    assert len(chunks) >= 3, f'{len(chunks)} chunks: too few for a salvage case'
    big = chunks[1]
    paths['bitflip_offset'] = str(big.chunk_start_offset)

    def flip(blob, start, n):
        blob[start:start + n] = bytes(b ^ 0xFF for b in blob[start:start + n])
        return blob
    # a Chunk record: opcode, length, start/end time, uncompressed size and CRC, compression
    # name (4-byte length + 'zstd'), records length; the zstd frame starts 53 bytes in
    magic = flip(bytearray(data), big.chunk_start_offset + 53, 4)
    middle = flip(bytearray(data), big.chunk_start_offset + big.chunk_length // 2, 8)
    header = flip(bytearray(data), big.chunk_start_offset + 41, 1)  # the 'z' of 'zstd'
    for name, blob in (('mcap_bitflip', magic), ('mcap_bitflip_middle', middle),
                       ('mcap_bad_chunk_header', header),
                       # no footer: the scan path, which must skip the chunk too
                       ('mcap_bitflip_truncated', magic[:len(magic) - 100])):
        paths[name] = os.path.join(d, name + '.mcap')
        with open(paths[name], 'wb') as f:
            f.write(blob)
    # mixed time bases: the stamps of the sim run, log times 54 years later (a wall clock)
    paths['mcap_mixed_time'] = os.path.join(d, 'mcap_mixed_time.mcap')
    with BagWriter(paths['mcap_mixed_time']) as w:
        for name, ts in reader.summary().topics.items():
            w.add_topic(name, ts.type, qos_yaml=ts.qos_yaml,
                        schema=(ts.schema_encoding, ts.schema_data))
        for m in reader.messages():
            w.write(m.topic, m.data, m.log_time + 1_700_000_000 * 10**9)
    return paths


def issue11_cases(f, d):
    """Issue 11 part 3: every bad input gets a message, never a traceback."""
    out = lambda name: os.path.join(d, name)  # noqa: E731
    ro = f['read_only_dir']
    corrupt = 'is corrupt (zstd: '
    repair_hint = '`auv bag repair '
    return [
        # damaged MCAP files (bit flips), through every verb that reads one
        ('bag info: bit flip in a chunk', [AUV, 'bag', 'info', f['mcap_bitflip']], 1,
         (f'{f["mcap_bitflip"]}: chunk at offset {f["bitflip_offset"]} {corrupt}',
          'Status:            DAMAGED - 1 corrupt chunk(s) skipped, ', repair_hint)),
        ('bag info: bit flip mid-chunk (zstd or CRC)', [AUV, 'bag', 'info',
                                                        f['mcap_bitflip_middle']], 1,
         f'chunk at offset {f["bitflip_offset"]} is corrupt ('),
        ('report: bit flip mid-chunk', [AUV, 'report', f['mcap_bitflip_middle'], '-o',
                                        out('flip_mid.png')], 1, 'no report written'),
        ('bag play: bit flip', [AUV, 'bag', 'play', f['mcap_bitflip']], 1, corrupt),
        ('report: bit flip', [AUV, 'report', f['mcap_bitflip'], '-o', out('flip.png')], 1,
         (corrupt, 'no report written', repair_hint)),
        ('bag repair: bit flip salvages the rest', [AUV, 'bag', 'repair', f['mcap_bitflip'], '-o',
                                                   out('flip_fixed.mcap')], 0,
         'auv bag repair: dropped: ' + f['mcap_bitflip']),
        ('bag info: bit flip + truncated', [AUV, 'bag', 'info', f['mcap_bitflip_truncated']], 1,
         'DAMAGED - 1 corrupt chunk(s) skipped'),
        ('bag repair: bit flip + truncated', [AUV, 'bag', 'repair', f['mcap_bitflip_truncated'],
                                             '-o', out('flip_trunc_fixed.mcap')], 0,
         'dropped: everything after the cut'),
        ('bag info: torn chunk header', [AUV, 'bag', 'info', f['mcap_bad_chunk_header']], 1,
         'is corrupt (unreadable chunk header: UnicodeDecodeError'),
        ('report: torn chunk header', [AUV, 'report', f['mcap_bad_chunk_header'], '-o',
                                       out('hdr.png')], 1, 'no report written'),
        # bag repair of an unreadable file: non-zero, and an existing good file is kept
        ('bag repair: unreadable file onto an existing one', [AUV, 'bag', 'repair',
                                                             f['mcap_bad_body'], '-o',
                                                             f['keep_repair.mcap'],
                                                             '--overwrite'], 1,
         'no readable message to copy'),
        ('bag repair: garbage file', [AUV, 'bag', 'repair', f['mcap_garbage'], '-o',
                                      out('garbage_fixed.mcap')], 1, 'not an MCAP file'),
        ('bag repair: output exists', [AUV, 'bag', 'repair', f['mcap_bitflip'], '-o',
                                       f['keep.mcap']], 1, 'file exists; pass --overwrite'),
        ('bag repair: output is a directory', [AUV, 'bag', 'repair', f['mcap_bitflip'], '-o',
                                               f['a_dir']], 1, 'is a directory'),
        ('bag repair: output not .mcap', [AUV, 'bag', 'repair', f['mcap_bitflip'], '-o',
                                          out('fixed.txt')], 1, 'must end in .mcap'),
        ('bag repair: read-only folder', [AUV, 'bag', 'repair', f['mcap_bitflip'], '-o',
                                          os.path.join(ro, 'fixed.mcap')], 1, 'is not writable'),
        ('bag repair: missing folder', [AUV, 'bag', 'repair', f['mcap_bitflip'], '-o',
                                        out('no/such/fixed.mcap')], 1, 'does not exist'),
        # mixed time bases
        ('report: mixed time bases', [AUV, 'report', f['mcap_mixed_time'], '-o', out('mix.png')],
         1, ('mixed time bases', 'auv bag record --use-sim-time')),
        ('bag record: --use-sim-time exists', [AUV, 'bag', 'record', '--help'], 0,
         '--use-sim-time'),
        # auv sim -o / --plot: refused before the run
        ('sim: -o into a read-only folder', [AUV, 'sim', 'dive_10m', '--duration', '1', '-o',
                                             os.path.join(ro, 'x.mcap')], 2,
         'is not writable', 'IAE'),
        ('sim: --plot into a read-only folder', [AUV, 'sim', 'dive_10m', '--duration', '1',
                                                 '--plot', os.path.join(ro, 'x.png')], 2,
         'is not writable', 'IAE'),
        ('sim: -o into a missing folder', [AUV, 'sim', 'dive_10m', '--duration', '1', '-o',
                                           out('no/such/x.mcap')], 2, 'does not exist', 'IAE'),
        ('sim: --plot into a missing folder', [AUV, 'sim', 'dive_10m', '--duration', '1',
                                               '--plot', out('no/such/x.png')], 2,
         'does not exist', 'IAE'),
        ('sim: --plot onto an existing file', [AUV, 'sim', 'dive_10m', '--duration', '1',
                                               '--plot', f['keep.png']], 2, 'file exists', 'IAE'),
        ('sim: -o is a directory', [AUV, 'sim', 'dive_10m', '--duration', '1', '-o', f['a_dir']],
         2, 'is a directory', 'IAE'),
        # negative numbers and -inf / -nan are values
        ('setpoint: heading -nan', [AUV, 'setpoint', 'heading', '-nan'], 2, 'is not finite'),
        ('setpoint: depth -1e6', [AUV, 'setpoint', 'depth', '-1e6'], 2,
         'setpoint/depth: -1000000.0 is outside the allowed range [0, 100] m'),
        ('setpoint: depth -Infinity', [AUV, 'setpoint', 'depth', '-Infinity'], 2,
         'setpoint/depth: -inf is not finite'),
        ('setpoint: --tol -inf', [AUV, 'setpoint', 'depth', '5', '--tol', '-inf'], 2,
         'argument --tol: must be a finite number > 0, got -inf'),
        ('setpoint: --timeout -1e3', [AUV, 'setpoint', 'depth', '5', '--timeout', '-1e3'], 2,
         'argument --timeout: must be a finite number > 0, got -1e3'),
        ('setpoint: empty value', [AUV, 'setpoint', 'depth', ''], 2, "'' is not a number"),
        ('setpoint: hex value', [AUV, 'setpoint', 'speed', '0x1'], 2, "'0x1' is not a number"),
        ('setpoint: --ns unicode', [AUV, 'setpoint', 'depth', '5', '--ns', '/\u00e4uv'], 2,
         'is not a ROS namespace'),
        ('bag play: --start-offset -1e3', [AUV, 'bag', 'play', f['mcap_truncated'],
                                           '--start-offset', '-1e3'], 2,
         'must be a finite number >= 0, got -1e3'),
        ('bag play: --rate -inf', [AUV, 'bag', 'play', f['mcap_truncated'], '--rate', '-inf'], 2,
         'must be a finite number > 0, got -inf'),
        ('bringup: --domain-id -1', [AUV, 'bringup', '--domain-id', '-1'], 2,
         'ROS domain ids are 0..232, got -1'),
        ('bringup: --domain-id 233', [AUV, 'bringup', '--domain-id', '233'], 2,
         'ROS domain ids are 0..232, got 233'),
        ('bringup: --domain-id text', [AUV, 'bringup', '--domain-id', 'abc'], 2,
         "'abc' is not an integer"),
        ('setpoint: ROS_DOMAIN_ID=abc in the environment', ['/usr/bin/env', 'ROS_DOMAIN_ID=abc',
                                                            AUV, 'setpoint', 'depth', '5'], 2,
         "auv setpoint: the environment has ROS_DOMAIN_ID='abc': 'abc' is not an integer"),
        ('bag record: ROS_DOMAIN_ID=300 in the environment', ['/usr/bin/env', 'ROS_DOMAIN_ID=300',
                                                             AUV, 'bag', 'record', '-a', '-o',
                                                             out('dom.mcap')], 2,
         'ROS domain ids are 0..232, got 300'),
        # --set checked against the declared parameters, dry run and real run
        ('bringup --dry-run: --set typo', [AUV, 'bringup', '--set',
                                           'depth_controller.omega_cc:=0.3', '--dry-run'], 2,
         'not a parameter of depth_controller (did you mean omega_c?)'),
        ('bringup: --set typo (real run)', [AUV, 'bringup', '--set',
                                            'depth_controller.omega_cc:=0.3'], 2,
         'not a parameter of depth_controller (did you mean omega_c?)'),
        ('bringup --dry-run: --set omega_c nan', [AUV, 'bringup', '--set',
                                                  'depth_controller.omega_c:=nan', '--dry-run'],
         2, '--set depth_controller.omega_c: nan is not finite'),
        ('bringup: --set omega_c nan (real run)', [AUV, 'bringup', '--set',
                                                   'depth_controller.omega_c:=nan'], 2,
         '--set depth_controller.omega_c: nan is not finite'),
        ('bringup --dry-run: --set omega_c -1', [AUV, 'bringup', '--set',
                                                 'depth_controller.omega_c:=-1', '--dry-run'], 2,
         '--set depth_controller.omega_c: -1 is outside the allowed range [0.001, 100] rad/s'),
        ('bringup --dry-run: --set b0 of the wrong sign',
         [AUV, 'bringup', '--set', 'heading_controller.b0:=1.6', '--dry-run'], 2,
         '--set heading_controller.b0: 1.6 is outside the allowed range [-100, -1e-06] '
         '(rad/s^2)/rad'),
        ('sim: --set a gain out of range', [AUV, 'sim', 'dive_10m', '--set',
                                            'depth.omega_o:=1000'], 2,
         'omega_o: 1000 is outside the allowed range [0.001, 100] rad/s'),
        ('bringup --dry-run: --set td unknown', [AUV, 'bringup', '--set',
                                                 'depth_controller.td:=bogus', '--dry-run'], 2,
         'td must be one of'),
        ('bringup --dry-run: --set plant.dt out of range', [AUV, 'bringup', '--set',
                                                            'plant.dt:=1', '--dry-run'], 2,
         '--set plant.dt: 1 is outside the allowed range [0.0001, 0.05] s'),
        ('bringup --dry-run: --set bool as text', [AUV, 'bringup', '--set',
                                                   'plant.lockstep:=maybe', '--dry-run'], 2,
         "--set plant.lockstep: must be true or false, got 'maybe'"),
        ('bringup --dry-run: --set integer as float', [AUV, 'bringup', '--set',
                                                       'plant.seed:=1.5', '--dry-run'], 2,
         '--set plant.seed: expected an integer, got 1.5'),
        ('bringup --dry-run: --set unknown joint', [AUV, 'bringup', '--set',
                                                    'plant.lockstep_joints:=[elevator]',
                                                    '--dry-run'], 2,
         "--set plant.lockstep_joints: unknown joints ['elevator']"),
        ('bringup --dry-run: --set missing vehicle file', [AUV, 'bringup', '--set',
                                                           f'plant.vehicle_params_file:='
                                                           f'{f["missing"]}', '--dry-run'], 2,
         '--set plant.vehicle_params_file: ' + f['missing'] + ': No such file'),
        ('bringup --dry-run: --set *.typo', [AUV, 'bringup', '--set', '*.omega_cc:=1',
                                             '--dry-run'], 2,
         '--set *.omega_cc: no node of this system declares it'),
        ('bringup --dry-run: --set loop name as node', [AUV, 'bringup', '--set',
                                                        'depth.omega_c:=0.3', '--dry-run'], 2,
         "no node 'depth' in this system (did you mean depth_controller?)"),
        ('bringup --dry-run: --set empty value', [AUV, 'bringup', '--set', 'plant.dt:=',
                                                  '--dry-run'], 2,
         "--set plant.dt: expected a number [s], got ''"),
        ('bringup --dry-run: --set with = and 1e2', [AUV, 'bringup', '--set',
                                                     'plant.publish_rate=1e2', '--dry-run'], 0,
         '-p publish_rate:=100.0'),
        ('bringup --dry-run: --vehicles 100000', [AUV, 'bringup', '--vehicles', '100000',
                                                  '--dry-run'], 2, 'at most 25 vehicles'),
        ('sim: --set node.param:=value accepted', [AUV, 'sim', 'dive_10m', '--duration', '1',
                                                   '--set', 'depth_controller.omega_c:=0.3'], 0,
         'scenario dive_10m: 1.0 s simulated'),
        ('sim: --set loop.param:=value accepted', [AUV, 'sim', 'dive_10m', '--duration', '1',
                                                   '--set', 'depth.omega_c:=0.3'], 0,
         'scenario dive_10m: 1.0 s simulated'),
        ('sim: --set typo', [AUV, 'sim', 'dive_10m', '--set', 'depth.omega_cc=0.3'], 2,
         'omega_cc is not a parameter of the depth loop (did you mean omega_c?)'),
        ('sim: --set loop typo', [AUV, 'sim', 'dive_10m', '--set', 'dept.omega_c:=0.3'], 2,
         "'dept' is not a loop; expected LOOP.PARAM:=VALUE with LOOP speed|depth|heading "
         '(did you mean depth?)'),
        ('sim: --set nan', [AUV, 'sim', 'dive_10m', '--set', 'depth.omega_c:=nan'], 2,
         'omega_c: nan is not finite'),
        ('sim: --set a mapping', [AUV, 'sim', 'dive_10m', '--set', 'depth.omega_c:={a: 1}'], 2,
         'the value must be a number, bool, string or list'),
        # scenario files
        ('scenario: heading in radians out of range', [AUV, 'sim', f['scn_heading_rad']], 2,
         'outside the allowed setpoint range [-6.283, 6.283] rad (heading is in radians; write '
         'heading_deg for degrees)'),
        ('scenario: depth 1e9 is a number', [AUV, 'sim', f['scn_depth_1e9']], 2,
         'depth: 1000000000.0 is outside the allowed setpoint range [0, 100] m'),
        ('scenario: depth 1e1 is a number', [AUV, 'sim', f['scn_depth_1e1']], 0, 'simulated in'),
        ('scenario: negative duration', [AUV, 'sim', f['scn_negative_duration']], 2,
         'scenario.duration: -5 is outside the allowed range [0.01, 1e+06]'),
        ('scenario: does not fit in memory', [AUV, 'sim', f['scn_huge']], 2,
         'GiB for its time series'),
        ('scenario: not UTF-8', [AUV, 'sim', f['binary_yaml']], 2, 'not a UTF-8 text file'),
        ('scenario: a plain string', [AUV, 'sim', f['scn_string']], 2,
         'expected a top-level "scenario:" mapping'),
        ('scenario: a directory', [AUV, 'sim', f['a_dir']], 2, 'Is a directory'),
        ('scenario: every problem at once, each with its line',
         [AUV, 'sim', f['scn_three_problems']], 2,
         f"{f['scn_three_problems']}:3: scenario.initial.depht: unknown key (did you mean depth?)"
         f"; allowed: depth, east, heading_deg, north, speed\n{f['scn_three_problems']}:5: "
         'scenario.noise.depth: -1 is outside the allowed range [0, 10]\n'
         f"{f['scn_three_problems']}:7: scenario.setpoints[0].speed: expected a number, got "
         "'fast'"),
        ('scenario: the current takes the plant parameter range', [AUV, 'sim',
                                                                  f['scn_plant_range']], 2,
         ':3: scenario.current.down: 2 is outside the allowed range [-1, 1]'),
        ('scenario: unicode name runs', [AUV, 'sim', f['scn_unicode_name']], 0,
         'scenario tauchgang_\u00fc\u2193: 1.0 s simulated'),
        ('scenario: unknown shipped name', [AUV, 'sim', 'dive10m'], 2,
         'not a shipped scenario (did you mean dive_10m?)'),
        ('sim: --duration 1e9', [AUV, 'sim', 'dive_10m', '--duration', '1e9'], 2,
         'at most 1e+06'),
        ('sim: --duration -inf', [AUV, 'sim', 'dive_10m', '--duration', '-inf'], 2,
         '--duration must be a positive number of seconds'),
        ('sim: --monte-carlo 0', [AUV, 'sim', 'dive_10m', '--monte-carlo', '0'], 2,
         'must be >= 1, got 0'),
        # mission and system files
        ('mission file: unknown step key', [AUV, 'bringup', '--mission', f['mis_hodl'],
                                            '--dry-run'], 2,
         "unknown key 'hodl' (did you mean hold?)"),
        ('mission file: not UTF-8', [AUV, 'bringup', '--mission', f['binary_yaml'], '--dry-run'],
         2, 'not a UTF-8 text file'),
        ('mission file: a directory', [AUV, 'bringup', '--mission', f['a_dir'], '--dry-run'], 2,
         'cannot read the mission file: Is a directory'),
        ('system file: key typo', [AUV, 'bringup', f['sys_typo_key'], '--dry-run'], 2,
         'nodes.plant.respwn: unknown key (did you mean respawn?)'),
        ('system file: parameter typo', [AUV, 'bringup', f['sys_param_typo'], '--dry-run'], 2,
         'nodes.depth_controller.parameters.omega_cc: not a parameter of depth_controller '
         '(did you mean omega_c?)'),
        ('system file: parameter nan', [AUV, 'bringup', f['sys_param_nan'], '--dry-run'], 2,
         'sys_param_nan.yaml:5: nodes.plant.parameters.dt'),
        ('parameter file: a typo, with its line', [AUV, 'bringup', f['sys_params_file'],
                                                   '--dry-run'], 2,
         'sys_params_file.yaml:5: nodes.depth_controller.params_files[0]: '
         f"{f['ctl_params']}:4: omega_cc: not a parameter of /depth_controller "
         '(did you mean omega_c?)'),
        ('parameter file: a gain out of range in a wildcard section',
         [AUV, 'bringup', f['sys_params_file'], '--dry-run'], 2,
         f"{f['ctl_params']}:7: omega_o: 500 is outside the allowed range [0.001, 100] rad/s"),
        ('parameter file: not the ROS layout', [AUV, 'bringup', f['sys_not_params_file'],
                                                '--dry-run'], 2,
         f"{f['ctl_not_params']}: not a ROS parameter file (expected \"<node or /**>: "
         'ros__parameters: ...")'),
        ('system file: not UTF-8', [AUV, 'bringup', f['binary_yaml'], '--dry-run'], 2,
         'not a UTF-8 text file'),
        ('system file: a directory', [AUV, 'bringup', f['a_dir'], '--dry-run'], 2,
         'cannot read the system file: Is a directory'),
        # outputs and inputs that are not what they should be
        ('bag info: a directory', [AUV, 'bag', 'info', f['a_dir']], 1, 'is a directory'),
        ('bag info: unicode name, missing', [AUV, 'bag', 'info', f['unicode_missing']], 1,
         'no such file'),
        ('bag info: empty name', [AUV, 'bag', 'info', ''], 1, 'no such file'),
        ('bag record: -o existing file', [AUV, 'bag', 'record', '-o', f['keep.mcap'], '-a'], 1,
         'file exists; pass --overwrite'),
        ('bag record: -o read-only folder', [AUV, 'bag', 'record', '-o',
                                             os.path.join(ro, 'r.mcap'), '-a'], 1,
         'not writable'),
        ('bag record: -o not .mcap', [AUV, 'bag', 'record', '-o', out('r.txt'), '-a'], 1,
         'must end in .mcap'),
        ('report: -o existing file', [AUV, 'report', f['mcap_truncated'], '-o', f['keep.png']], 1,
         'file exists; pass --overwrite'),
        ('report: -o read-only folder', [AUV, 'report', f['mcap_truncated'], '-o',
                                         os.path.join(ro, 'r.png')], 1, 'is not writable'),
        ('report: -o a directory', [AUV, 'report', f['mcap_truncated'], '-o', f['a_dir']], 1,
         'is a directory'),
        ('report: --csv a directory', [AUV, 'report', f['mcap_truncated'], '-o', out('c.png'),
                                       '--csv', f['a_dir']], 1, 'is a directory'),
        ('report: --ns not in the bag', [AUV, 'report', f['mcap_truncated'], '-o', out('n.png'),
                                         '--ns', '/auv9'], 1,
         'no odom/ground_truth topic in namespace /auv9'),
        ('report: a directory', [AUV, 'report', f['a_dir'], '-o', out('dir.png')], 1,
         'is a directory'),
        ('bag play: --topics not in the bag', [AUV, 'bag', 'play', f['mcap_truncated'],
                                               '--topics', '/nope'], 1, 'none of --topics is in'),
        ('bag play: --start-offset past the end', [AUV, 'bag', 'play', f['mcap_truncated'],
                                                   '--start-offset', '1e9'], 1,
         'is past the end of the bag'),
    ]


#: Cases that must run as real processes: if the check they test were missing, the command
#: would start a vehicle and run until killed (the batch would hang, not fail).
REAL_RUN = {'bringup: --set typo (real run)', 'bringup: --set omega_c nan (real run)',
            # and the ones that need their own environment
            'setpoint: ROS_DOMAIN_ID=abc in the environment',
            'bag record: ROS_DOMAIN_ID=300 in the environment'}

#: ``auv`` command lines whose stdout reader goes away at once (``| head -1``): exit 141, quiet.
def pipe_cases(f):
    return [('closed pipe: bag info', [AUV, 'bag', 'info', f['mcap_truncated']]),
            ('closed pipe: sim --list', [AUV, 'sim', '--list']),
            ('closed pipe: bringup --dry-run', [AUV, 'bringup', '--dry-run']),
            ('closed pipe: --help', [AUV, 'bag', 'record', '--help'])]


def run_pipe_case(argv, env, cwd):
    """Run with a stdout pipe whose read end is already closed; (exit code, stderr)."""
    import subprocess
    r, w = os.pipe()
    os.close(r)
    try:
        p = subprocess.run(argv, env=env, stdin=subprocess.DEVNULL, stdout=w,
                           stderr=subprocess.PIPE, timeout=60, cwd=cwd)
    finally:
        os.close(w)
    return p.returncode, p.stderr.decode(errors='replace')


# ------------------------------------------------------------------------ process cases

def process_cases(f, d):
    """``(label, argv, expected exit code, substring of the output)``: clean exits, no traceback."""
    P, C = exe('plant'), exe('depth_controller')
    out = lambda name: os.path.join(d, name)  # noqa: E731
    cases = [
        # auv (no verb / unknown verb)
        ('auv: unknown verb', [AUV, 'frobnicate'], 2, "invalid choice: 'frobnicate'"),
        # auv run
        ('run: unknown package', [AUV, 'run', 'nopkg', 'noexe'], 2, "package 'nopkg' not found"),
        ('run: unknown executable', [AUV, 'run', 'auv_model', 'nothere'], 2,
         "has no executable 'nothere'"),
        ('run: missing executable', [AUV, 'run', 'auv_model'], 2, 'give a package and an executable'),
        ('run: node with NaN parameter', [AUV, 'run', 'auv_model', 'plant', '--ros-args', '-p',
                                          'dt:=.nan'], 2, 'plant: dt: nan is not finite'),
        # auv bringup (arguments; files below)
        ('bringup: missing system file', [AUV, 'bringup', f['missing']], 2,
         'cannot read the system file: No such file or directory'),
        ('bringup: --vehicles 0', [AUV, 'bringup', '--vehicles', '0'], 2, 'must be >= 1, got 0'),
        ('bringup: --vehicles nan', [AUV, 'bringup', '--vehicles', 'nan'], 2, "'nan' is not an integer"),
        ('bringup: --domain-id 999', [AUV, 'bringup', '--domain-id', '999'], 2,
         'ROS domain ids are 0..232, got 999'),
        ('bringup: --ready-timeout nan', [AUV, 'bringup', '--ready-timeout', 'nan'], 2,
         'must be a finite number > 0, got nan'),
        ('bringup: --ready-timeout -1', [AUV, 'bringup', '--ready-timeout', '-1'], 2,
         'must be a finite number > 0, got -1'),
        ('bringup: --set malformed', [AUV, 'bringup', '--set', 'garbage'], 2,
         "'garbage' is not NODE.PARAM:=VALUE"),
        ('bringup: --ns malformed', [AUV, 'bringup', '--ns', 'bad ns', '--dry-run'], 2,
         'is not a ROS namespace'),
        ('bringup: missing mission', [AUV, 'bringup', '--mission', f['missing'], '--dry-run'], 2,
         'cannot read the mission file'),
        ('bringup: --exit-when-done without mission', [AUV, 'bringup', '--exit-when-done',
                                                       '--dry-run'], 2, 'needs --mission'),
        ('bringup: --log-level unknown', [AUV, 'bringup', '--log-level', 'loud'], 2,
         "invalid choice: 'loud'"),
        # auv setpoint
        ('setpoint: depth nan', [AUV, 'setpoint', 'depth', 'nan'], 2, 'nan is not finite'),
        ('setpoint: depth inf', [AUV, 'setpoint', 'depth', 'inf'], 2, 'inf is not finite'),
        ('setpoint: depth -5', [AUV, 'setpoint', 'depth', '-5'], 2, 'outside the allowed range'),
        ('setpoint: depth 1e6', [AUV, 'setpoint', 'depth', '1e6'], 2, 'outside the allowed range'),
        ('setpoint: speed -1', [AUV, 'setpoint', 'speed', '-1'], 2,
         'setpoint/speed: -1.0 is outside the allowed range [0, 2.5] m/s'),
        ('setpoint: heading -inf (looks like an option)', [AUV, 'setpoint', 'heading', '-inf'], 2,
         'setpoint/heading: -inf is not finite'),
        ('setpoint: heading -- -inf', [AUV, 'setpoint', 'heading', '--', '-inf'], 2,
         'is not finite'),
        ('setpoint: depth not a number', [AUV, 'setpoint', 'depth', 'deep'], 2, 'deep'),
        ('setpoint: unknown quantity', [AUV, 'setpoint', 'altitude', '3'], 2, 'altitude'),
        ('setpoint: missing value', [AUV, 'setpoint', 'depth'], 2,
         'the following arguments are required: VALUE'),
        ('setpoint: --ramp -1', [AUV, 'setpoint', 'depth', '5', '--ramp', '-1'], 2,
         'argument --ramp: must be a finite number > 0, got -1'),
        ('setpoint: --timeout nan', [AUV, 'setpoint', 'depth', '5', '--wait', '--timeout', 'nan'],
         2, 'argument --timeout: must be a finite number > 0, got nan'),
        ('setpoint: --ns malformed', [AUV, 'setpoint', 'depth', '5', '--ns', '/1auv'], 2,
         'is not a ROS namespace'),
        # auv bag record / play / info / repair
        ('bag: no sub-verb', [AUV, 'bag'], 2, 'record'),
        ('bag record: no output', [AUV, 'bag', 'record', '-a'], 2,
         'the following arguments are required: -o/--output'),
        ('bag record: no topics', [AUV, 'bag', 'record', '-o', out('r1.mcap')], 2,
         'name topics to record, or pass -a/--all or --regex'),
        ('bag record: missing directory', [AUV, 'bag', 'record', '-o',
                                           os.path.join(d, 'no', 'dir', 'x.mcap'), '-a'], 1,
         'does not exist'),
        ('bag record: bad regex', [AUV, 'bag', 'record', '-o', out('r2.mcap'), '-e', '('], 2,
         'bad regular expression'),
        ('bag record: --max-size 0', [AUV, 'bag', 'record', '-o', out('r3.mcap'), '-a',
                                      '--max-size', '0'], 2, 'size must be >= 1 byte'),
        ('bag record: --max-duration nan', [AUV, 'bag', 'record', '-o', out('r4.mcap'), '-a',
                                            '--max-duration', 'nan'], 2,
         'argument --max-duration: must be'),
        ('bag record: --flush-period -1', [AUV, 'bag', 'record', '-o', out('r5.mcap'), '-a',
                                           '--flush-period', '-1'], 2,
         'argument --flush-period: must be'),
        ('bag record: private topic', [AUV, 'bag', 'record', '-o', out('r6.mcap'), '~odom'], 2,
         'private topic names are not supported'),
        ('bag play: --rate nan', [AUV, 'bag', 'play', f['mcap_truncated'], '--rate', 'nan'], 2,
         'must be a finite number > 0, got nan'),
        ('bag play: --rate -1', [AUV, 'bag', 'play', f['mcap_truncated'], '--rate', '-1'], 2,
         'must be a finite number > 0, got -1'),
        ('bag play: --start-offset -5', [AUV, 'bag', 'play', f['mcap_truncated'],
                                         '--start-offset', '-5'], 2,
         'must be a finite number >= 0, got -5'),
        ('bag play: --topics without names', [AUV, 'bag', 'play', f['mcap_truncated'],
                                              '--topics'], 2, 'expected at least one argument'),
        ('bag info: no path', [AUV, 'bag', 'info'], 2, 'the following arguments are required: path'),
        ('bag repair: same output', [AUV, 'bag', 'repair', f['mcap_truncated'], '-o',
                                     f['mcap_truncated']], 2, 'output must differ from the input'),
        # auv report
        ('report: --band nan', [AUV, 'report', f['mcap_truncated'], '--band', 'nan', '-o',
                                out('b.png')], 2, '--band must be between 0 and 100'),
        ('report: --band -1', [AUV, 'report', f['mcap_truncated'], '--band', '-1', '-o',
                               out('b.png')], 2, '--band must be between 0 and 100'),
        ('report: output directory missing', [AUV, 'report', f['mcap_truncated'], '-o',
                                              os.path.join(d, 'no', 'r.png')], 1,
         "directory '" + os.path.join(d, 'no') + "' does not exist"),
        ('report: yaml instead of mcap', [AUV, 'report', f['scn_nan'], '-o', out('y.png')], 1,
         'not an MCAP file (bad magic bytes)'),
        # auv sim (arguments)
        ('sim: no scenario', [AUV, 'sim'], 2, 'a scenario file is required'),
        ('sim: --duration nan', [AUV, 'sim', 'dive_10m', '--duration', 'nan'], 2,
         '--duration must be a positive number of seconds'),
        ('sim: --duration -1', [AUV, 'sim', 'dive_10m', '--duration', '-1'], 2,
         '--duration must be a positive number of seconds'),
        ('sim: --monte-carlo -3', [AUV, 'sim', 'dive_10m', '--monte-carlo', '-3'], 2,
         'argument --monte-carlo: '),
        ('sim: --set malformed', [AUV, 'sim', 'dive_10m', '--set', 'bogus'], 2,
         "'bogus' is not NODE.PARAM:=VALUE"),
        ('sim: --set NaN gain', [AUV, 'sim', 'dive_10m', '--duration', '1', '--set',
                                 'depth.omega_c=.nan'], 2, 'omega_c'),
        ('sim: --set unknown variant', [AUV, 'sim', 'dive_10m', '--duration', '1', '--set',
                                        'depth.td=bogus'], 2, "td must be one of"),
        ('sim: --set unknown parameter', [AUV, 'sim', 'dive_10m', '--duration', '1', '--set',
                                          'depth.nosuch=1'], 2,
         'nosuch is not a parameter of the depth loop'),
        ('sim: --controller unknown', [AUV, 'sim', 'dive_10m', '--controller', 'lqr'], 2,
         "invalid choice: 'lqr'"),
        ('sim: output exists', [AUV, 'sim', 'dive_10m', '--duration', '1', '-o',
                                f['mcap_truncated']], 2, 'file exists; pass --overwrite'),
        # parameters at start (--ros-args -p / --params-file)
        ('plant -p dt:=-1.0 (range)', [P, '--ros-args', '-p', 'dt:=-1.0'], 2,
         'dt: -1 is outside the allowed range [0.0001, 0.05] s'),
        ('plant -p dt:=abc (type)', [P, '--ros-args', '-p', 'dt:=abc'], 2,
         "dt: Trying to set parameter 'dt' to 'abc'"),
        ('plant -p publish_rate:=.inf', [P, '--ros-args', '-p', 'publish_rate:=.inf'], 2,
         'publish_rate: inf is not finite'),
        ('plant -p initial_depth:=-3', [P, '--ros-args', '-p', 'initial_depth:=-3.0'], 2,
         'initial_depth: -3 is outside the allowed range [0, 1000] m'),
        ('plant -p lockstep_joints:=[elevator]', [P, '--ros-args', '-p',
                                                  'lockstep_joints:=[elevator]'], 2,
         "lockstep_joints: unknown joints ['elevator']"),
        ('depth_controller -p td:=bogus', [C, '--ros-args', '-p', 'td:=bogus'], 2,
         "td must be one of ('linear', 'fhan', 'improved'), got 'bogus'"),
        ('depth_controller -p omega_c:=.nan', [C, '--ros-args', '-p', 'omega_c:=.nan'], 2,
         'omega_c: nan is not finite'),
        ('depth_controller -p omega_c:=fast (type)', [C, '--ros-args', '-p', 'omega_c:=fast'], 2,
         "omega_c: expected auto or a finite number [rad/s], got 'fast'"),
        ('speed_controller -p state_timeout:=-1', [exe('speed_controller'), '--ros-args', '-p',
                                                   'state_timeout:=-1.0'], 2,
         'state_timeout: -1 is outside the allowed range [0.01, 60] s'),
        ('heading_controller -p u0:=9.0', [exe('heading_controller'), '--ros-args', '-p',
                                           'u0:=9.0'], 2,
         'u0: 9 is outside the allowed range [0.3, 2.5] m/s'),
        ('depth_controller -p omega_c:=150.0 (range)', [C, '--ros-args', '-p', 'omega_c:=150.0'],
         2, 'omega_c: 150 is outside the allowed range [0.001, 100] rad/s'),
        ('heading_controller -p b0:=1.6 (sign)', [exe('heading_controller'), '--ros-args', '-p',
                                                  'b0:=1.6'], 2,
         'b0: 1.6 is outside the allowed range [-100, -1e-06] (rad/s^2)/rad'),
        ('plant --params-file malformed', [P, '--ros-args', '--params-file', f['par_malformed']],
         2, "Couldn't parse params file"),
        ('depth_controller --params-file missing', [C, '--ros-args', '--params-file',
                                                    f['missing']], 2, 'Error opening YAML file'),
    ]
    # system files
    for key, sub in (('sys_unknown_key', 'nodes.plant.bogus: unknown key'),
                     ('sys_wrong_type', "defaults.respawn: must be true or false, got 'maybe'"),
                     ('sys_non_finite', 'respawn_delay'),
                     ('sys_malformed', 'invalid YAML'),
                     ('sys_empty', 'the system file must be a mapping with a "nodes" key'),
                     ('sys_nodes_list', 'nodes')):
        cases.append((f'system file: {key}', [AUV, 'bringup', f[key], '--dry-run'], 2, sub))
    # missions
    for key, sub in (('mis_nan', 'steps[0].set.depth: setpoint/depth: nan is not finite'),
                     ('mis_unknown_step',
                      'steps[0]: a step has exactly one of set, wait, hold, plant'),
                     ('mis_empty_steps', 'mission.steps: must be a non-empty list of steps'),
                     ('mis_malformed', 'YAML'),
                     ('mis_wrong_type', 'timeout'),
                     ('mis_empty', 'mission')):
        cases.append((f'mission file: {key}', [AUV, 'bringup', '--mission', f[key], '--dry-run'],
                      2, sub))
    # scenarios
    for key, sub in (('scn_nan', 'scenario.duration: nan is not finite'),
                     ('scn_unknown_key', ':4: scenario.bogus_key: unknown key; allowed: '),
                     ('scn_malformed', 'invalid YAML'),
                     ('scn_empty', 'expected a top-level "scenario:" mapping'),
                     ('scn_wrong_type', "scenario.duration: expected a number, got 'ten'"),
                     ('scn_setpoint_range', 'outside the allowed setpoint range'),
                     ('scn_inf_initial', 'inf is not finite'),
                     ('missing', 'No such file or directory')):
        cases.append((f'scenario file: {key}', [AUV, 'sim', f[key]], 2, sub))
    # vehicle parameter files, read by the plant and by the controllers' design
    for key, sub in (('veh_inf', 'fin_max: must be finite, got inf'),
                     ('veh_wrong_type', "fin_max: must be a real number, got str 'fast'"),
                     ('veh_unknown_key', 'mass: unknown REMUS 100 parameter'),
                     ('veh_malformed', 'not valid YAML'),
                     ('veh_empty', 'top level must be a mapping'),
                     ('missing', 'No such file or directory')):
        cases.append((f'vehicle file (plant): {key}',
                       [P, '--ros-args', '-p', f'vehicle_params_file:={f[key]}'], 2, sub))
    cases.append(('vehicle file (depth_controller): veh_malformed',
                  [C, '--ros-args', '-p', f'vehicle_params_file:={f["veh_malformed"]}'], 2,
                  'not valid YAML'))
    # MCAP files, through every verb that reads one
    not_mcap = 'not an MCAP file (bad magic bytes)'
    for key, info, report, play, repair in (
            ('mcap_empty', (1, not_mcap), (1, not_mcap), (1, not_mcap), (1, not_mcap)),
            ('mcap_garbage', (1, not_mcap), (1, not_mcap), (1, not_mcap), (1, not_mcap)),
            ('missing_mcap', (1, 'no such file'), (1, 'no such file'), (1, 'no such file'),
             (1, 'no such file')),
            # a truncated file still holds a readable part: report and play use it, and say so
            ('mcap_truncated', (1, 'Status:            TRUNCATED'),
             (0, 'is truncated'), (0, 'is truncated'), (0, 'wrote ')),
            ('mcap_bad_body', (1, 'Status:            TRUNCATED - unreadable record'),
             (1, 'no odom/ground_truth topic'), (1, 'nothing to play'),
             (1, 'no readable message to copy (unreadable record')),
            ('mcap_foreign_json', (0, 'Topic: /thing'), (1, 'no odom/ground_truth topic'),
             (1, 'message type Thing is not installed'), (1, 'log_time must be > 0')),
            ('mcap_foreign_ros', (0, 'foreign_msgs/msg/Thing'), (1, 'no odom/ground_truth topic'),
             (1, 'message type foreign_msgs/msg/Thing is not installed'),
             (1, 'log_time must be > 0'))):
        cases += [
            (f'bag info: {key}', [AUV, 'bag', 'info', f[key]], *info),
            (f'report: {key}', [AUV, 'report', f[key], '-o', out(f'{key}.png')], *report),
            (f'bag play: {key}', [AUV, 'bag', 'play', f[key]], *play),
            (f'bag repair: {key}', [AUV, 'bag', 'repair', f[key], '-o', out(f'{key}.fixed.mcap')],
             *repair)]
    return cases + issue11_cases(f, d)


def _verdict(case, got, text):
    label, argv, code, sub, *forbid = case
    problems = []
    if got != code:
        problems.append(f'exit code {got}, expected {code}')
    for s in (sub,) if isinstance(sub, str) else sub:  # one substring or a tuple of them
        if s not in text:
            problems.append(f'{s!r} not in the output')
    for bad in forbid:  # e.g. the metrics of a run that should have been refused before it ran
        if bad in text:
            problems.append(f'{bad!r} in the output')
    if 'Traceback' in text:
        problems.append('Python traceback')
    if not problems:
        return None
    return (f'{label}: {"; ".join(problems)}\n    $ {" ".join(argv)}\n    '
            + text.strip()[-600:].replace('\n', '\n    '))


def run_process_cases(cases, env, cwd):
    """Run the cases; returns the list of failure descriptions.

    Most go through ``cli_batch.py``: one interpreter runs each command line the way its console
    script would (entry point, ``SystemExit`` = exit code, anything else = a traceback). ``auv run``
    (it execs the node) and a sample of every kind of node start-up failure run as real
    processes, three at a time, so the batch cannot hide a difference.
    """
    def batchable(case):
        argv = case[1]
        if case[0] in REAL_RUN:
            return False
        return (argv[0] == AUV and argv[1] != 'run') or (
            argv[0] != AUV and case[0] not in REAL_PROCESS_SAMPLE)
    batched = [c for c in cases if batchable(c)]
    separate = [c for c in cases if not batchable(c)]
    failures = []

    def one(case):
        try:
            got, text = run_cli(case[1], env, timeout=180, cwd=cwd)  # a guard against hangs
        except Exception as exc:  # noqa: B902 - a hung CLI is a failure of its case
            return f'{case[0]}: {exc!r}'
        return _verdict(case, got, text)

    with concurrent.futures.ThreadPoolExecutor(max_workers=3) as pool:
        pending = pool.map(one, separate)
        spec, out = os.path.join(cwd, 'cli_cases.json'), os.path.join(cwd, 'cli_results.json')
        with open(spec, 'w') as f:
            json.dump([[c[0], os.path.basename(c[1][0]), c[1][1:]] for c in batched], f)
        code, text = run_cli([sys.executable, BATCH, spec, out], env, timeout=600, cwd=cwd)
        assert code == 0, text
        with open(out) as f:
            results = json.load(f)
        failures += [r for r in (_verdict(c, *results[c[0]]) for c in batched) if r]
        failures += [r for r in pending if r]
    return failures


# ---------------------------------------------------------------------------- node cases

def joints(names, position=(), velocity=()):
    return JointState(name=list(names), position=[float(x) for x in position],
                      velocity=[float(x) for x in velocity])


def topic_cases():
    """``(label, kind, payload, node whose log answers, substring)``."""
    cases = []
    for v, sub in ((NAN, 'setpoint/depth: nan is not finite'), (INF, 'setpoint/depth: inf is not finite'),
                   (-INF, 'setpoint/depth: -inf is not finite'),
                   (-1.0, 'setpoint/depth: -1.0 is outside the allowed range'),
                   (1e6, 'setpoint/depth: 1000000.0 is outside the allowed range [0, 100] m')):
        cases.append((f'setpoint/depth {v}', 'setpoint', ('depth', v), 'depth_controller', sub))
    for v, sub in ((NAN, 'setpoint/speed: nan is not finite'),
                   (-0.5, 'setpoint/speed: -0.5 is outside the allowed range'),
                   (5.0, 'setpoint/speed: 5.0 is outside the allowed range [0, '),
                   (INF, 'setpoint/speed: inf is not finite')):
        cases.append((f'setpoint/speed {v}', 'setpoint', ('speed', v), 'speed_controller', sub))
    for v, sub in ((NAN, 'setpoint/heading: nan is not finite'),
                   (-INF, 'setpoint/heading: -inf is not finite'),
                   (1e9, 'setpoint/heading: 1000000000.0 is outside the allowed range')):
        cases.append((f'setpoint/heading {v}', 'setpoint', ('heading', v), 'heading_controller',
                      sub))
    drop = 'actuators/cmd dropped: '
    for label, msg, sub in (
            ('cmd stern_plane NaN', joints(['stern_plane'], [NAN]), 'stern_plane position: nan'),
            ('cmd rudder +inf', joints(['rudder'], [INF]), 'rudder position: inf'),
            ('cmd propeller -inf', joints(['propeller'], velocity=[-INF]),
             'propeller velocity: -inf'),
            ('cmd wrong joint name', joints(['elevator'], [0.1]), "name: 'elevator' is not one of"),
            ('cmd empty JointState', joints([]), 'name: [] is empty'),
            ('cmd joint without value', joints(['rudder']),
             "position: [] is empty, but joint 'rudder' needs its position"),
            ('cmd huge array', joints(['stern_plane'], [0.0] * 200_000),
             'position: 200000 is of the wrong length'),
            ('cmd repeated joint', joints(['rudder', 'rudder'], [0.0, 0.0]), "name: ['rudder', 'rudder'] is repeating a joint"),
            ('cmd huge name list', joints([f'j{i}' for i in range(20_000)]),
             "name: 'j0' is not one of stern_plane, rudder, propeller")):
        cases.append((label, 'cmd', msg, 'plant', drop + sub))
    for label, msg, sub in (
            ('cmd stern_plane out of range', joints(['stern_plane'], [10.0]),
             'actuators/cmd stern_plane=10 outside the actuator limits, saturated'),
            ('cmd propeller out of range', joints(['propeller'], velocity=[1e9]),
             'actuators/cmd propeller=1e+09 outside the actuator limits, saturated')):
        cases.append((label, 'cmd', msg, 'plant', sub))
    bad_odom = convert.build_odometry([0.0, 0.0, 1.0], [1.0, 0, 0, 0], [1.5, 0, 0, 0, 0, 0], 1)
    bad_odom.pose.pose.position.z = NAN
    cases.append(('odom with NaN depth', 'odom', bad_odom, 'depth_controller', 'odom dropped'))
    return cases


def param_cases():
    """``(label, node, {name: value}, substring of the refusal reason)``."""
    return [
        ('depth omega_c NaN', '/depth_controller', {'omega_c': NAN}, 'omega_c: nan is not finite'),
        ('depth omega_c 150.0 (range)', '/depth_controller', {'omega_c': 150.0},
         'omega_c: 150 is outside the allowed range [0.001, 100] rad/s'),
        ('depth omega_c 150 (range, an integer)', '/depth_controller', {'omega_c': 150},
         'omega_c: 150 is outside the allowed range [0.001, 100] rad/s'),
        ('depth omega_c -1 (out of range)', '/depth_controller', {'omega_c': -1.0}, 'omega_c'),
        ('depth omega_c wrong type', '/depth_controller', {'omega_c': 'fast'},
         "omega_c: expected auto or a finite number [rad/s], got 'fast'"),
        ('depth omega_c a bool', '/depth_controller', {'omega_c': True},
         'omega_c: expected auto or a finite number [rad/s], got True'),
        ('depth td unknown variant', '/depth_controller', {'td': 'bogus'}, 'td must be one of'),
        ('depth controller unknown variant', '/depth_controller', {'controller': 'lqr'},
         'controller'),
        ('depth eso unknown variant', '/depth_controller', {'eso': 'quantum'}, 'eso'),
        ('depth structure unknown variant', '/depth_controller', {'structure': 'spiral'},
         'structure'),
        ('speed state_timeout -1 (range)', '/speed_controller', {'state_timeout': -1.0},
         'out of range'),
        ('speed state_timeout inf', '/speed_controller', {'state_timeout': INF}, 'out of range'),
        ('speed u0 9 (range)', '/speed_controller', {'u0': 9.0}, 'out of range'),
        ('heading max_depth 1e9 (range)', '/heading_controller', {'max_depth': 1e9},
         'out of range'),
        ('heading unknown parameter', '/heading_controller', {'no_such_param': 1.0},
         'undeclared parameter'),
        ('plant cmd_timeout NaN', '/plant', {'cmd_timeout': NAN}, 'out of range'),
        ('plant cmd_timeout -1 (range)', '/plant', {'cmd_timeout': -1.0}, 'out of range'),
        ('plant dt (read-only)', '/plant', {'dt': 0.01}, 'read-only'),
        ('plant lockstep_timeout wrong type', '/plant', {'lockstep_timeout': 'soon'}, 'type'),
    ]


def file_hashes(d, skip=()):
    """``{path: sha256}`` of every file under ``d`` (a failed command must change none)."""
    import hashlib
    out = {}
    for root, _dirs, names in os.walk(d):
        for n in names:
            p = os.path.join(root, n)
            if p not in skip:
                with open(p, 'rb') as fh:
                    out[p] = hashlib.sha256(fh.read()).hexdigest()
    return out


def processes_with_env(entry):
    """Pids of live processes whose environment holds ``entry`` (``NAME=value``); a token the
    cases' environment carries finds every process they started, orphans included."""
    want = entry.encode()
    pids = []
    for entry in os.listdir('/proc'):
        if not entry.isdigit() or int(entry) == os.getpid():
            continue
        try:
            with open(f'/proc/{entry}/environ', 'rb') as fh:
                env = fh.read().split(b'\0')
            with open(f'/proc/{entry}/stat', 'rb') as fh:
                zombie = fh.read().rsplit(b')', 1)[-1].split()[0] == b'Z'
        except OSError:  # gone, or not ours to read
            continue
        if want in env and not zombie:
            pids.append(int(entry))
    return pids


def wait_log(procs, name, sub, since, timeout, resend=None):
    """Wait for ``sub`` in the part of ``name``'s log after offset ``since``; call ``resend``
    every 0.4 s meanwhile (warnings are throttled to one a second per call site)."""
    deadline = time.monotonic() + timeout
    next_send = time.monotonic() + 0.4
    while time.monotonic() < deadline:
        if sub in procs.log(name)[since:]:
            return True
        if resend is not None and time.monotonic() >= next_send:
            resend()
            next_send = time.monotonic() + 0.4
        time.sleep(0.05)
    return sub in procs.log(name)[since:]


def test_bad_input_catalogue(procs, ros_domain, tmp_path):
    d = str(tmp_path)
    # the process cases run on a domain of their own: a bag play of a readable bad file must not
    # replay old odom into the vehicle of the node cases
    cli_domain = allocate_domain()
    token = f'AUV_BAD_INPUT_CATALOGUE={os.getpid()}.{time.time_ns()}'
    env = isolated_env(cli_domain, extra=dict([token.split('=', 1)]))
    failures = []
    n = 0
    t0 = time.monotonic()

    # -- the shared vehicle + a recorder, started once --------------------------------------
    rec_path = os.path.join(d, 'catalogue.mcap')
    procs.start('recorder', [AUV, 'bag', 'record', '-o', rec_path, 'odom', 'actuators/state'])
    for c in CONTROLLERS:
        procs.start(c, [exe(c)])
    procs.start('plant', [exe('plant'), '--ros-args', '-p', 'initial_speed:=1.5',
                          '-p', 'publish_rate:=50.0'])
    probe = Probe(ros_domain)
    try:
        probe.subscribe(topics.ODOM, Odometry)
        for kind, v in (('speed', 1.5), ('depth', 2.0), ('heading', 0.0)):
            probe.publish_setpoint(kind, v)

        # -- process cases (CLIs, start-time parameters, files) while the vehicle comes up ------
        valid = os.path.join(d, 'valid.mcap')
        code, text = run_cli([AUV, 'sim', 'dive_10m', '--duration', '3', '-o', valid], env)
        assert code == 0, text
        files = write_files(d, valid)
        cases = process_cases(files, d)
        n += len(cases)
        # the vehicle's own logs grow while it comes up (later on a busy machine): not the cases'
        live = {rec_path, *(p.log_path for p in procs.procs.values())}
        before = file_hashes(d, skip=live)
        try:
            failures += run_process_cases(cases, env, cwd=d)
            for label, argv in pipe_cases(files):
                n += 1
                code, err = run_pipe_case(argv, env, d)
                if code not in (0, 141) or err.strip():  # argparse's --help ignores EPIPE: 0
                    failures.append(f'{label}: exit {code} (expected 141, nothing on stderr):'
                                    f'\n    {err.strip()[-600:]}')
            # nothing left behind: every process of the cases carries the token
            left = processes_with_env(token)
            deadline = time.monotonic() + 5.0
            while left and time.monotonic() < deadline:
                time.sleep(0.2)
                left = processes_with_env(token)
            if left:
                failures.append(f'processes left behind by the CLI cases: {left}')
        finally:
            release_domain(cli_domain)
        after = file_hashes(d, skip=live)
        for p, h in before.items():
            if after.get(p) != h:
                failures.append(f'{p} was {"changed" if p in after else "removed"} by a case '
                                '(a failed command must leave existing files alone)')
        print(f'process cases: {len(cases)} in {time.monotonic() - t0:.1f} s')

        # -- node cases on the running vehicle --------------------------------------------------
        assert probe.wait_for(lambda: len(probe.received(topics.ODOM)) > 20, 60), \
            procs.log('plant')
        wait_for(procs, 'recorder', r'subscribed to /odom')
        for label, kind, payload, node, sub in topic_cases():
            n += 1
            since = len(procs.log(node))
            if kind == 'setpoint':
                send = lambda p=payload: probe.publish_setpoint(*p)  # noqa: E731
            elif kind == 'cmd':
                send = lambda m=payload: probe.publish(topics.ACTUATORS_CMD, JointState, m)  # noqa: E731,E501
            else:
                send = lambda m=payload: probe.publish(topics.ODOM, Odometry, m)  # noqa: E731
            send()
            if not wait_log(procs, node, sub, since, 6.0,
                            resend=None if kind == 'setpoint' else send):
                failures.append(f'{label}: {sub!r} not in the {node} log:\n    '
                                + procs.log(node)[since:][-600:].replace('\n', '\n    '))
        for label, node, values, sub in param_cases():
            n += 1
            before = probe.get_parameters(node, [k for k in values if k != 'no_such_param']) \
                if 'no_such_param' not in values else None
            try:
                res = probe.set_parameters(node, values)
            except TimeoutError as exc:
                failures.append(f'{label}: {exc}')
                continue
            if res[0][0] or sub not in res[0][1]:
                failures.append(f'{label}: expected a refusal containing {sub!r}, got {res}')
            if before is not None:
                after = probe.get_parameters(node, list(values))
                if after != before:
                    failures.append(f'{label}: value changed from {before} to {after}')
        # the valid inputs still work after all that
        since = len(procs.log('depth_controller'))
        probe.publish_setpoint('depth', 2.5)
        if not wait_log(procs, 'depth_controller', 'new depth setpoint 2.5', since, 5.0):
            failures.append('a valid depth setpoint after the bad ones was not taken')
        res = probe.set_parameters('/depth_controller', {'omega_c': 0.3})
        if res != [(True, '')]:
            failures.append(f'a valid omega_c after the bad ones was refused: {res}')
        n_odom = len(probe.received(topics.ODOM))
        if not probe.wait_for(lambda: len(probe.received(topics.ODOM)) > n_odom + 20, 5):
            failures.append('odom stopped flowing')
        for name in ('plant', *CONTROLLERS, 'recorder'):
            if procs.procs[name].poll() is not None:
                failures.append(f'{name} ended: ' + procs.log(name)[-1500:])
    finally:
        probe.close()

    # -- nothing lost: the recorder wrote all it received, and /odom has no gap ----------------
    assert procs.stop('recorder', sigint_timeout=15.0) == 0, procs.log('recorder')
    rec_log = procs.log('recorder')
    if 'NOT WRITTEN' in rec_log or not re.search(r'/odom\s+received\s+(\d+)\s+written\s+\1',
                                                 rec_log):
        failures.append('recorder lost messages:\n' + rec_log[-1500:])
    from auv_bringup_scripts.bag.reader import BagReader
    stamps = [m.log_time for m in BagReader(rec_path).messages(topics=['/odom'])]
    gaps = [(b - a) * 1e-9 for a, b in zip(stamps, stamps[1:])]
    if len(stamps) < 100 or max(gaps) > 0.5:
        failures.append(f'/odom in the recording: {len(stamps)} messages, largest gap '
                        f'{max(gaps or [0]):.2f} s (plant stalled or recorder lost data)')
    for name in ('plant', *CONTROLLERS):
        assert procs.procs[name].poll() is None, procs.log(name)[-2000:]
    print(f'bad-input catalogue: {n} cases in {time.monotonic() - t0:.1f} s, '
          f'{len(failures)} failed')
    assert not failures, f'{len(failures)} of {n} bad-input cases failed:\n' + '\n'.join(failures)

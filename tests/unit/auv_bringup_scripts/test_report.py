"""report: a synthetic run (known first-order responses) -> metrics, PNG, CSV, CLI errors."""
import csv
import math

import numpy as np
import pytest

from auv_bringup_scripts import cli, report
from auv_bringup_scripts.bag.writer import BagWriter
from auv_msgs_py import convert, frames, topics

T0 = 1_700_000_000_000_000_000


def synth_run(path, ns='', with_debug=True, T=60.0, dt=0.05, log_offset_ns=0, tau_depth=5.0):
    """Depth 0 -> 10 m (tau ``tau_depth``, default 5 s), speed 0 -> 1.5 m/s (tau 2 s), heading 0 -> 0.5 rad (tau 4 s);
    stern plane saturated for the first 3 s. ``log_offset_ns``: the recorder's clock minus the
    publishers' (header stamps stay; every log time moves)."""
    fin_max, _ = report.fin_limits()
    name = topics.vehicle_topics(ns)
    with _offset_writer(BagWriter(path), log_offset_ns) as w:
        for rel in (topics.ODOM_GROUND_TRUTH, topics.ODOM, topics.ACTUATORS_STATE,
                    topics.SETPOINT_DEPTH, topics.SETPOINT_SPEED, topics.SETPOINT_HEADING,
                    topics.debug_topic('depth')):
            w.add_topic(name[rel], topics.TOPIC_TYPES[rel])
        w.write_message(name[topics.SETPOINT_DEPTH], convert.build_setpoint('depth', 10.0), T0)
        w.write_message(name[topics.SETPOINT_SPEED], convert.build_setpoint('speed', 1.5), T0)
        w.write_message(name[topics.SETPOINT_HEADING], convert.build_setpoint('heading', 0.5), T0)
        for k in range(int(T / dt)):
            t = k * dt
            tn = T0 + int(t * 1e9) + 1
            z = 10 * (1 - math.exp(-t / tau_depth))
            u = 1.5 * (1 - math.exp(-t / 2))
            psi = 0.5 * (1 - math.exp(-t / 4))
            q = frames.euler_to_quaternion(0.0, 0.02, psi)
            od = convert.build_odometry([t, 0, z], q, [u, 0, 0, 0, 0, 0], tn)
            w.write_message(name[topics.ODOM_GROUND_TRUTH], od, tn)
            w.write_message(name[topics.ODOM], od, tn)
            ds = fin_max if t < 3 else 0.1 * math.exp(-t)
            js = convert.build_joint_state({'stern_plane': ds, 'rudder': 0.01,
                                            'propeller': 100.0}, tn)
            w.write_message(name[topics.ACTUATORS_STATE], js, tn)
            if with_debug:
                dbg = convert.build_debug(('td_x1', 'td_x2', 'eso_z1', 'eso_z2', 'eso_z3', 'u0',
                                           'u'), [0, 0, 0, 0, -0.3 * math.exp(-t), 0, 0])
                w.write_message(name[topics.debug_topic('depth')], dbg, tn)
    return path


class _offset_writer:
    def __init__(self, w, offset):
        self.w, self.offset = w, offset

    def __enter__(self):
        self.w.__enter__()
        return self

    def __exit__(self, *exc):
        return self.w.__exit__(*exc)

    def add_topic(self, *a, **kw):
        return self.w.add_topic(*a, **kw)

    def write_message(self, topic, msg, t_ns):
        self.w.write_message(topic, msg, t_ns + self.offset)


def test_mixed_time_bases_are_refused_and_explained(tmp_path, capsys):
    # log times 54 years after the stamps: a wall-clock recorder beside publishers on /clock
    p = synth_run(str(tmp_path / 'mixed.mcap'), T=5.0, log_offset_ns=T0)
    with pytest.raises(report.ReportError, match='mixed time bases'):
        report.load_run(p)
    assert cli.main(['report', p, '-o', str(tmp_path / 'mixed.png')]) == 1
    err = capsys.readouterr().err
    assert 'auv bag record --use-sim-time' in err and 'Traceback' not in err
    assert not (tmp_path / 'mixed.png').exists()
    # a busy recorder logs a few seconds late: one clock, accepted
    late = synth_run(str(tmp_path / 'late.mcap'), T=5.0, log_offset_ns=3 * 10**9)
    assert len(report.load_run(late).gt['t']) == 100


def test_metrics_of_synthetic_run(tmp_path):
    p = synth_run(str(tmp_path / 'run.mcap'))
    run = report.load_run(p)
    assert run.disturbance is not None and run.disturbance_name == 'eso_z3'
    m = report.compute_metrics(run)
    assert m['depth']['iae'] == pytest.approx(10 * 5, rel=0.02)
    assert m['depth']['overshoot_pct'] == 0.0
    assert m['depth']['settling_s'] == pytest.approx(-5 * math.log(0.02), abs=0.1)
    assert m['speed']['iae'] == pytest.approx(1.5 * 2, rel=0.03)
    assert m['heading']['iae'] == pytest.approx(0.5 * 4, rel=0.03)
    assert m['stern_plane']['saturated_s'] == pytest.approx(3.0, abs=0.06)
    assert m['stern_plane']['total_variation'] > 0
    assert m['rudder']['saturated_s'] == 0.0
    text = report.format_metrics(m)
    assert 'depth [m]' in text and 'stern_plane' in text


def test_cli_writes_png_csv_json(tmp_path, capsys):
    p = synth_run(str(tmp_path / 'run.mcap'), ns='/auv1', with_debug=False)
    png, csvp, js = tmp_path / 'r.png', tmp_path / 'r.csv', tmp_path / 'r.json'
    assert cli.main(['report', p, '-o', str(png), '--csv', str(csvp), '--json', str(js)]) == 0
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n' and png.stat().st_size > 20_000
    rows = list(csv.DictReader(open(csvp)))
    assert len(rows) == 1200
    assert float(rows[-1]['depth_setpoint_m']) == 10.0
    assert abs(float(rows[-1]['depth_m']) - 10.0) < 0.01
    assert 'stern_plane_state_rad' in rows[0]
    import json
    assert json.load(open(js))['depth']['overshoot_pct'] == 0.0
    # existing outputs are not replaced silently
    assert cli.main(['report', p, '-o', str(png)]) == 1
    assert 'exists' in capsys.readouterr().err


def test_cli_errors_without_traceback(tmp_path, capsys):
    empty = str(tmp_path / 'empty.mcap')
    with BagWriter(empty) as w:
        w.add_topic('/odom', 'nav_msgs/msg/Odometry')
    assert cli.main(['report', empty, '-o', str(tmp_path / 'x.png')]) == 1
    err = capsys.readouterr().err
    assert 'odom/ground_truth' in err and 'Traceback' not in err
    assert cli.main(['report', str(tmp_path / 'missing.mcap')]) == 1
    assert 'no such file' in capsys.readouterr().err


def test_disturbance_label():
    assert report.disturbance_label(['td_x1', 'eso_z3', 'u']) == 1
    assert report.disturbance_label(['a', 'Disturbance_est']) == 1
    assert report.disturbance_label(['a', 'b']) is None


def test_sim_and_report_agree_on_every_metric_name(tmp_path):
    """One metrics module, one meaning per name: ``auv sim``'s metrics of a run and ``auv
    report``'s metrics of its recording give the same numbers, actuator saturation included
    (saturated_pct = the applied actuator at its limit, cmd_saturated_pct = the commands)."""
    from auv_bringup_scripts import sim
    scn = sim.scenario_from_dict({'duration': 12.0, 'initial': {'depth': 2.0, 'speed': 1.0},
                                  'setpoints': [{'t': 0.0, 'speed': 2.5, 'depth': 4.0,
                                                 'heading_deg': 20.0}]})
    path = str(tmp_path / 'sat.mcap')
    res = sim.run(scn, record=path, backend='python')
    ms = res.metrics()
    mr = report.compute_metrics(report.load_run(path))
    prop = frames.JOINT_PROPELLER
    # the shaft command saturates at once, the shaft itself only after its ~1 s spin-up
    assert ms[prop]['cmd_saturated_pct'] > ms[prop]['saturated_pct'] + 3.0
    for j in frames.ALL_JOINTS:
        for key in ('saturated_pct', 'cmd_saturated_pct', 'total_variation'):
            assert mr[j][key] == pytest.approx(ms[j][key], rel=1e-9, abs=1e-9), (j, key)
    for kind in ('depth', 'speed', 'heading'):
        for key in ('iae', 'overshoot_pct', 'rms_error'):
            assert mr[kind][key] == pytest.approx(ms[kind][key], rel=1e-6, abs=1e-9), (kind, key)


def test_report_overlays_runs_with_legend_and_metrics_per_run(tmp_path, capsys):
    """Two runs (depth tau 5 s and 2 s) in one figure: each named in the legend of every
    overlaid panel, a metrics table row per run, JSON keyed by label, stdout a table per run."""
    import json
    a = synth_run(str(tmp_path / 'adrc.mcap'), T=20.0, tau_depth=2.0)
    b = synth_run(str(tmp_path / 'pid.mcap'), T=20.0, tau_depth=5.0)
    png, js = tmp_path / 'cmp.png', tmp_path / 'cmp.json'
    assert cli.main(['report', a, b, '--label', 'ADRC', '--label', 'PID', '-o', str(png),
                     '--json', str(js)]) == 0
    out = capsys.readouterr().out
    assert f'== ADRC ({a}) ==' in out and f'== PID ({b}) ==' in out
    doc = json.load(open(js))
    assert doc['ADRC']['depth']['iae'] == pytest.approx(10 * 2, rel=0.03)
    assert doc['PID']['depth']['iae'] == pytest.approx(10 * 5, rel=0.03)
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    items = [(label, r, report.compute_metrics(r))
             for label, r in zip(('ADRC', 'PID'), map(report.load_run, (a, b)))]
    fig = report.report_figure(items)
    depth_ax = fig.axes[0]
    assert [t.get_text() for t in depth_ax.get_legend().get_texts()] == \
        ['ADRC', 'PID', 'setpoint']  # same setpoints: drawn once
    lines = {ln.get_label(): ln for ln in depth_ax.get_lines()}
    assert lines['ADRC'].get_color() != lines['PID'].get_color()
    rows = report.multi_metrics_rows([(label, m) for label, _r, m in items])
    depth_rows = [r for r in rows if r[1] == 'depth [m]']
    assert [r[0] for r in depth_rows] == ['ADRC', 'PID']
    assert float(depth_rows[0][2]) < float(depth_rows[1][2])
    # default legend names: the file names
    assert report.run_labels([a, b]) == ['adrc', 'pid']
    assert report.run_labels(['x/r.mcap', 'y/r.mcap']) == ['x/r.mcap', 'y/r.mcap']


def test_report_several_runs_refuses_bad_labels_and_csv(tmp_path, capsys):
    a = synth_run(str(tmp_path / 'a.mcap'), T=2.0)
    b = synth_run(str(tmp_path / 'b.mcap'), T=2.0)
    assert cli.main(['report', a, b, '--label', 'only', '-o', str(tmp_path / 'x.png')]) == 2
    assert '1 --label for 2 files' in capsys.readouterr().err
    assert cli.main(['report', a, b, '--csv', str(tmp_path / 'x.csv'),
                     '-o', str(tmp_path / 'x.png')]) == 2
    assert '--csv exports one run' in capsys.readouterr().err
    assert not (tmp_path / 'x.png').exists()
    # one missing file among several: named, nothing written
    assert cli.main(['report', a, str(tmp_path / 'nope.mcap'), '-o', str(tmp_path / 'x.png')]) == 1
    assert 'nope.mcap' in capsys.readouterr().err
    assert not (tmp_path / 'x.png').exists()


def test_report_figure_has_a_north_east_track_panel(tmp_path):
    """The track panel draws east (y) across and north (x) up, per run; the panel beside it
    depth against the horizontal distance travelled."""
    p = synth_run(str(tmp_path / 'run.mcap'), T=10.0)  # north x = t, east y = 0
    run = report.load_run(p)
    fig = report.report_figure([(None, run, report.compute_metrics(run))])
    ax = next(a for a in fig.axes if a.get_title().startswith('track (north/east'))
    line = ax.get_lines()[0]
    assert np.array_equal(line.get_xdata(), run.gt['y'])
    assert np.array_equal(line.get_ydata(), run.gt['x'])
    assert ax.get_xlabel() == 'east y [m]' and ax.get_ylabel() == 'north x [m]'
    dist = report.track_distance(run)
    assert dist[-1] == pytest.approx(run.gt['x'][-1] - run.gt['x'][0])


def test_per_step_metrics_of_each_setpoint_change(tmp_path, capsys):
    """Two depth steps (0 -> 10 m, tau 5 s; 10 -> 4 m at 40 s, tau 2 s): each gets its own rise,
    overshoot, settling and IAE; the CLI prints them and writes them as CSV."""
    from auv_adrc_controller import metrics as M
    t = np.arange(0, 80, 0.01)
    ref = np.where(t < 40, 10.0, 4.0)
    y = np.where(t < 40, 10 * (1 - np.exp(-t / 5)), 0.0)
    y40 = 10 * (1 - math.exp(-40 / 5))
    y = np.where(t >= 40, 4 + (y40 - 4) * np.exp(-(t - 40) / 2), y)
    s1, s2 = M.per_step_metrics(t, y, ref)
    assert (s1['t_step'], s1['ref'], s2['t_step'], s2['ref']) == (0.0, 10.0, 40.0, 4.0)
    assert s1['iae'] == pytest.approx(50, rel=0.01)
    assert s2['iae'] == pytest.approx((y40 - 4) * 2, rel=0.01)
    assert s1['rise_s'] == pytest.approx(5 * math.log(9), abs=0.02)
    assert s2['rise_s'] == pytest.approx(2 * math.log(9), abs=0.05)
    assert s2['settling_s'] == pytest.approx(-2 * math.log(0.02 * 6 / (y40 - 4)), abs=0.02)
    assert M.tracking_metrics(t, y, ref)['t_step'] == 0.0  # the larger step stays the headline
    p = synth_run(str(tmp_path / 'run.mcap'), T=30.0)
    steps_csv = tmp_path / 'steps.csv'
    assert cli.main(['report', p, '-o', str(tmp_path / 'r.png'),
                     '--steps-csv', str(steps_csv)]) == 0
    out = capsys.readouterr().out
    assert 'per-step metrics (each setpoint change):' in out
    rows = list(csv.DictReader(open(steps_csv)))
    assert sorted(r['loop'] for r in rows) == ['depth', 'heading', 'speed']
    depth = next(r for r in rows if r['loop'] == 'depth')
    assert float(depth['to']) == 10.0 and float(depth['iae']) == pytest.approx(50, rel=0.02)
    assert float(depth['settling_s']) == pytest.approx(-5 * math.log(0.02), abs=0.1)


def test_two_vehicle_bag_reports_every_vehicle(tmp_path, capsys):
    """A bag holding /auv1 and /auv2 reports both (a section and a legend entry each), not the
    first one found; --ns keeps one."""
    import json
    p = str(tmp_path / 'fleet.mcap')
    a = synth_run(str(tmp_path / 'a.mcap'), ns='/auv1', T=5.0, tau_depth=2.0)
    b = synth_run(str(tmp_path / 'b.mcap'), ns='/auv2', T=5.0, tau_depth=5.0)
    from auv_bringup_scripts.bag.reader import BagReader, iter_messages  # noqa: F401
    with BagWriter(p) as w:
        for src in (a, b):
            r = BagReader(src)
            for name, ts in r.summary().topics.items():
                w.add_topic(name, ts.type)
        for src in (a, b):
            for m in BagReader(src).messages():
                w.write(m.topic, m.data, m.log_time)
    js = tmp_path / 'f.json'
    assert cli.main(['report', p, '-o', str(tmp_path / 'f.png'), '--json', str(js)]) == 0
    out = capsys.readouterr().out
    assert '== fleet /auv1 (' in out and '== fleet /auv2 (' in out
    doc = json.load(open(js))
    assert doc['fleet /auv1']['depth']['iae'] < doc['fleet /auv2']['depth']['iae']
    assert cli.main(['report', p, '--ns', '/auv2', '-o', str(tmp_path / 'g.png'),
                     '--json', str(tmp_path / 'g.json')]) == 0
    assert '== ' not in capsys.readouterr().out
    assert json.load(open(tmp_path / 'g.json'))['depth']['iae'] == \
        pytest.approx(doc['fleet /auv2']['depth']['iae'])

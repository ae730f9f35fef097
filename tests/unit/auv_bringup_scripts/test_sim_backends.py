"""``auv sim``'s two backends agree: the readable classes step by step (``backend='python'``, the
LoopRuntime / PlantRuntime path of the ROS nodes) and the compiled closed loop
(``backend='compiled'``), for every controller variant and every shipped scenario, with sensor
noise and a Gauss-Markov current drawn from the same random stream, to 1e-9 on every recorded
signal.

To stay affordable on two cores each shipped scenario is cut to its first :data:`DURATION`
seconds (the python backend runs ~30x real time); noise (where the scenario has none) and a
Gauss-Markov current are added to each.
"""
import glob
import os

import numpy as np
import pytest

from auv_bringup_scripts import cli, sim
from auv_bringup_scripts.verbs import sim as sim_verb

TOL = 1e-9
DURATION = 25.0
#: Every controller variant of auv_adrc_controller.loops.make_loop (same on the three loops).
VARIANTS = {
    'adrc_improved': dict(controller='adrc', td='improved'),
    'adrc_fhan': dict(controller='adrc', td='fhan'),
    'ladrc': dict(controller='adrc', td='linear'),
    'adrc_neso': dict(controller='adrc', eso='nonlinear'),
    'adrc_rate': dict(controller='adrc', eso='rate_aided'),
    'adrc_rate_fhan_nlsef': dict(controller='adrc', td='fhan', eso='rate_aided', law='nlsef'),
    'adrc_nlsef': dict(controller='adrc', law='nlsef'),
    'adrc_neso_nlsef': dict(controller='adrc', td='fhan', eso='nonlinear', law='nlsef'),
    'pid': dict(controller='pid'),
}
NOISE = {'position': 0.5, 'depth': 0.02, 'attitude': 0.002, 'rate': 0.002, 'velocity': 0.01}
GM = {'gm_sigma': 0.05, 'gm_tau': 20.0}
SHIPPED = sorted(glob.glob(os.path.join(sim_verb.scenario_dir(), '*.yaml')))


def noisy(path):
    """The shipped scenario ``path``, first DURATION s, with sensor noise and a G-M current."""
    scn = sim.load_scenario(path)
    return sim.Scenario(**{**scn.__dict__, 'duration': min(scn.duration, DURATION),
                           'noise': scn.noise or NOISE, 'current': {**scn.current, **GM},
                           'seed': scn.seed or 11})


def test_every_shipped_scenario_is_covered():
    names = {os.path.basename(p)[:-5] for p in SHIPPED}
    assert {'dive_10m', 'disturbed_step_10m', 'mission_demo'} <= names


def assert_agree(scn, ov):
    diff, a, b = sim.compare(scn, ov)
    assert a.stable and b.stable
    bad = {k: v for k, v in diff.items() if not v <= TOL}
    assert not bad, f'python and compiled differ (> {TOL:g}): {bad}'
    # the comparison is of a manoeuvre, not of two idle runs
    assert np.ptp(a.position[:, 2]) > 0.5 and np.ptp(a.command['depth']) > 0.01
    return a, b


@pytest.mark.parametrize('path', SHIPPED, ids=lambda p: os.path.basename(p)[:-5])
@pytest.mark.parametrize('variant', sorted(VARIANTS))
def test_backends_agree_with_noise_and_current(variant, path):
    assert_agree(noisy(path), {k: dict(VARIANTS[variant]) for k in sim.LOOPS})


def test_single_depth_loop_backends_agree():
    ov = {'depth': {'structure': 'single', 'omega_c': 0.2, 'omega_o': 1.0}}
    assert_agree(noisy(os.path.join(sim_verb.scenario_dir(), 'dive_10m.yaml')), ov)


@pytest.mark.parametrize('variant', ['adrc_improved', 'pid'])
def test_backends_agree_across_the_heading_wrap(variant):
    """Noisy yaw around +-180 deg: both backends see the same wrapped measurement."""
    scn = sim.scenario_from_dict({
        'duration': 20.0, 'initial': {'depth': 3.0, 'speed': 1.5, 'heading_deg': 179.9},
        'noise': NOISE, 'current': {'north': 0.1, **GM}, 'seed': 5,
        'setpoints': [{'t': 0.0, 'depth': 6.0, 'speed': 1.5, 'heading_deg': -175.0},
                      {'t': 8.0, 'heading_deg': 175.0}]})
    a, _ = assert_agree(scn, {k: dict(VARIANTS[variant]) for k in sim.LOOPS})
    assert a.euler[:, 2].max() > 3.0 and a.euler[:, 2].min() < -3.0   # it crossed the wrap


@pytest.mark.parametrize('variant', ['adrc_improved', 'adrc_rate', 'pid'])
def test_backends_agree_through_the_surface_rule(variant):
    """A noisy climb from 2 m to the surface (setpoint 0): both cascades switch to level pitch
    at the same sample (``surface_depth``), then a dive leaves the surface again."""
    scn = sim.scenario_from_dict({
        'duration': 40.0, 'initial': {'depth': 2.0, 'speed': 1.5},
        'noise': NOISE, 'current': {'north': 0.1, **GM}, 'seed': 3,
        'setpoints': [{'t': 0.0, 'depth': 0.0, 'speed': 1.5, 'heading_deg': 0.0},
                      {'t': 30.0, 'depth': 2.0}]})
    a, _ = assert_agree(scn, {k: dict(VARIANTS[variant]) for k in sim.LOOPS})
    assert a.position[:, 2].min() < 0.3      # the rule was in play


def test_noise_and_current_reach_the_compiled_loop():
    """The compiled backend really uses the drawn noise and current (and the seed)."""
    base = noisy(os.path.join(sim_verb.scenario_dir(), 'dive_10m.yaml'))
    runs = {name: sim.run(sim.Scenario(**{**base.__dict__, **kw}), backend='compiled')
            for name, kw in (('both', {}), ('calm', {'noise': {}, 'current': {}}),
                             ('no_gm', {'current': {}}), ('seed', {'seed': base.seed + 1}))}
    both = runs['both']
    for name in ('calm', 'no_gm', 'seed'):
        assert np.abs(both.command['depth'] - runs[name].command['depth']).max() > 1e-3, name
    assert np.abs(both.position - runs['no_gm'].position).max() > 0.05


def test_compiled_backend_refuses_what_it_cannot_run():
    scn = sim.scenario_from_dict({'duration': 1.0})
    with pytest.raises(sim.BackendError, match='MCAP'):
        sim.run(scn, record='never.mcap', backend='compiled')   # refused before any file
    slow = sim.scenario_from_dict({'duration': 1.0, 'period': 0.05, 'state_timeout': 0.02})
    with pytest.raises(sim.BackendError, match='state_timeout'):
        sim.run(slow, backend='compiled')
    assert sim.run(slow, backend='auto').stable      # auto falls back to python
    with pytest.raises(ValueError, match='backend'):
        sim.run(scn, backend='fast')


def test_cli_check_backends(capsys, tmp_path):
    path = os.path.join(sim_verb.scenario_dir(), 'disturbed_step_10m.yaml')
    assert cli.main(['sim', path, '--duration', '3', '--check-backends']) == 0
    out = capsys.readouterr().out
    assert 'agree' in out and 'command.depth' in out
    out_file = tmp_path / 'never.mcap'
    assert cli.main(['sim', path, '--duration', '2', '--backend', 'compiled', '-o',
                     str(out_file)]) == 2
    assert 'backend compiled' in capsys.readouterr().err
    assert not out_file.exists()


def test_cli_check_backends_fails_above_tolerance(capsys, monkeypatch):
    """--check-backends exits 1 when a signal differs by more than 1e-9."""
    from auv_bringup_scripts.sim import runner
    real = runner.run   # what sim.compare runs

    def skewed(scn, **kw):
        res = real(scn, **kw)
        if kw.get('backend') == 'compiled':
            res.command['speed'] = res.command['speed'] + 2e-9
        return res
    monkeypatch.setattr(runner, 'run', skewed)
    path = os.path.join(sim_verb.scenario_dir(), 'dive_10m.yaml')
    assert cli.main(['sim', path, '--duration', '2', '--check-backends']) == 1
    assert 'command.speed' in capsys.readouterr().out

"""The README's first minutes with every tuned family: start at rest at the surface, set the speed,
then dive (headless, the shipped cores and the committed gains).

A family tuned only on runs at cruise speed can be unstable where ``auv bringup`` starts: at rest
at the surface, where the fins' authority (b0 ~ u^2) is a fraction of the design's. Seen with gains
tuned with a pitch observer at 1.1x its controller bandwidth: the vehicle pitched +-15 deg at the
surface and never got above 0.8 m/s.
"""
import numpy as np
import pytest

from auv_adrc_controller.runtime import FAMILIES
from auv_bringup_scripts import sim
from auv_bringup_scripts.sim import tuning


#: Measured: the PID baseline, whose fin gains are designed at 1.5 m/s and not scheduled with
#: speed, limit-cycles at the surface while the vehicle gets under way (pitch +-16 deg, speed
#: 0.3-1.36 m/s, stern plane saturated both ways) until the dive; ADRC's observer takes the low
#: fin authority as disturbance. Kept as a strict xfail: a fixed PID makes it fail loudly.
PID_SURFACE = pytest.mark.xfail(strict=True, reason='PID limit-cycles at the surface under way')


@pytest.mark.parametrize('family', [pytest.param(f, marks=PID_SURFACE) if f == 'pid' else f
                                    for f in sorted(FAMILIES)])
def test_every_family_gets_under_way_from_rest_and_dives(family):
    variants = FAMILIES[family]
    scn = sim.scenario_from_dict({
        'name': f'from_rest_{family}', 'duration': 150.0, 'initial': {'speed': 0.0},
        'setpoints': [{'t': 0.0, 'speed': 1.5, 'heading_deg': 0.0},   # depth: held at 0
                      {'t': 60.0, 'depth': 5.0}],
        'controllers': {kind: dict(variants) for kind in ('speed', 'depth', 'heading')}})
    r = sim.run(scn, backend='compiled')
    assert r.stable
    u, depth, pitch = r.nu[:, 0], r.position[:, 2], np.degrees(r.euler[:, 1])
    surface = r.t < 60.0
    under_way = (r.t > 40.0) & surface
    assert np.all(np.abs(u[under_way] - 1.5) < 0.15), (u[under_way].min(), u[under_way].max())
    assert np.max(np.abs(pitch[surface])) < 10.0, np.max(np.abs(pitch[surface]))
    dived = r.t > 120.0
    assert np.all(np.abs(depth[dived] - 5.0) < 0.5), (depth[dived].min(), depth[dived].max())
    assert np.all(np.abs(u[dived] - 1.5) < 0.15)


SEEDS = range(10)


def noisy_start(variants, seed, **depth):
    """The everyday start with the sensor noise on (the tuning's start check, seed ``seed``;
    these seeds are not the tuning's); whether it kept the vehicle level (pitch within 10 deg)
    at the surface, got it to 1.5 m/s and dived to 5 m (:func:`tuning.starts_level`)."""
    scn = sim.scenario_from_dict({
        **tuning.START_SCENARIO, 'seed': seed,
        'controllers': {'speed': dict(variants), 'heading': dict(variants),
                        'depth': {**variants, **depth}}})
    return tuning.starts_level(sim.run(scn, backend='compiled'))


@pytest.mark.parametrize('family', sorted(f for f in FAMILIES if f != 'pid'))
def test_with_sensor_noise_every_adrc_family_starts_level_on_every_seed(family):
    """The surface rule (``loops`` module docstring, ``surface_depth``): the noise the plant's
    sensors add does not pitch the vehicle up at the surface, on any of the seeds."""
    failed = [s for s in SEEDS if not noisy_start(FAMILIES[family], s)]
    assert not failed, f'{family}: seeds {failed} pitched up at the surface or did not dive'


def test_without_the_surface_rule_noise_pitches_the_vehicle_up_at_the_surface():
    """What the rule is for (and that the check above can fail): the same starts with
    ``surface_depth = 0``, depth regulated at the waterline, lose some seeds."""
    failed = [s for s in SEEDS if not noisy_start(FAMILIES['adrc_improved'], s,
                                                  surface_depth=0.0)]
    assert failed, 'every seed passed without the surface rule'

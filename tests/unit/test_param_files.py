"""The ROS parameter files shipped in each package's config/ list exactly the parameters the node
declares, with the declared defaults, in ``/**: ros__parameters:`` layout."""
import pathlib

import pytest
import yaml

from auv_adrc_controller.nodes.loop_base import COMMON_PARAMETERS
from auv_adrc_controller.runtime import loop_parameters
from auv_bringup_scripts import param_files
from auv_model.nodes.plant import PARAMETERS

ROOT = pathlib.Path(__file__).resolve().parents[2]
CASES = [('auv_model/config/plant.yaml', PARAMETERS)] + [
    (f'auv_adrc_controller/config/{k}_controller.yaml', COMMON_PARAMETERS + loop_parameters(k))
    for k in ('speed', 'depth', 'heading')]


@pytest.mark.parametrize('path,specs', CASES, ids=[c[0] for c in CASES])
def test_param_file_matches_declarations(path, specs):
    doc = yaml.safe_load((ROOT / path).read_text())
    params = doc['/**']['ros__parameters']
    assert {s[0]: s[1] for s in specs} == params


@pytest.mark.parametrize('path', list(param_files.SHIPPED))
def test_param_file_is_the_generated_text(path):
    """Comments included: each is its descriptor's description, so none can go stale
    (regenerate with ``python -m auv_bringup_scripts.param_files``)."""
    assert (ROOT / path).read_text() == param_files.shipped(path)


@pytest.mark.parametrize('kind', ['speed', 'depth', 'heading'])
def test_controller_files_write_auto_for_every_design_value(kind):
    """The shipped files say ``auto``, and rcl/PyYAML read it back as the string."""
    from auv_adrc_controller.loops import default_design
    from auv_msgs_py.param_table import flatten
    path = f'auv_adrc_controller/config/{kind}_controller.yaml'
    params = yaml.safe_load((ROOT / path).read_text())['/**']['ros__parameters']
    numeric = [k for k, v in flatten(default_design(kind)).items()
               if k not in ('a', 'u_trim') and not isinstance(v, str)]
    assert numeric and {k: params[k] for k in numeric} == {k: 'auto' for k in numeric}

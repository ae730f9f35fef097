"""How ``auv bringup`` runs the shipped vehicle in this test run: process-per-node, or composed
with ``AUV_COMPOSE=1`` (issue 15: every node, bringup, fault and two-host test passes in both;
``make test-compose`` runs the ones that depend on it that way).

Only the shipped plant and controllers are composed; the test fixtures' ``command:`` nodes, the
recorder and the Foxglove bridge stay processes of their own in either mode.
"""
import pytest

from auv_bringup_scripts.verbs.bringup import compose_default

#: Whether a bringup without ``--compose``/``--no-compose`` composes its vehicles.
COMPOSED = compose_default()
#: The shipped vehicle's nodes: a plant and three controllers.
VEHICLE_NODES = 4

#: A test that signals one node's process. Composed, the vehicle is one process and such faults
#: are the whole vehicle's: ``tests/e2e/test_faults_composed.py`` tests them there.
per_node = pytest.mark.skipif(COMPOSED, reason="AUV_COMPOSE=1: this test signals one node's "
                              "process; a composed vehicle's faults are "
                              'tests/e2e/test_faults_composed.py')


def processes(vehicles=1, others=0):
    """How many processes bringup starts for ``vehicles`` shipped vehicles and ``others``
    processes of their own (recorder, bridge): its "all N processes ready" line says N."""
    return vehicles * (1 if COMPOSED else VEHICLE_NODES) + others

"""Fixtures of the integration tests (real nodes over DDS in the test's own ROS domain)."""
import pytest

from tests.support.probe import Probe


@pytest.fixture
def probe(ros_domain):
    """A :class:`~tests.support.probe.Probe` in the test's domain, closed after the test."""
    p = Probe(ros_domain)
    yield p
    p.close()

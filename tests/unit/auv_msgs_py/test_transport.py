"""When the loopback profile of ``auv_msgs_py.transport`` is set, and when it is left alone."""
import os
import xml.etree.ElementTree as ET

import pytest

from auv_msgs_py import transport

P = transport.PROFILE_VARIABLE


@pytest.mark.parametrize('env, expected', [
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}, True),
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'localhost', 'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp'},
     True),
    ({'ROS_LOCALHOST_ONLY': '1'}, True),                      # the older variable, no range
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET', 'ROS_LOCALHOST_ONLY': '1'}, False),
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}, False),    # two hosts: Fast DDS' defaults
    ({}, False),                                             # default range: SUBNET
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST', 'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'},
     False),
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST', P: '/home/me/my_profile.xml'}, False),
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST', P: ''}, False),  # the user's: none
])
def test_set_only_where_it_changes_nothing_but_the_transport(env, expected):
    env = dict(env)
    before = env.get(P)
    assert transport.use_loopback(env) is expected
    assert env.get(P) == (transport.PROFILE if expected else before)


def test_a_subnet_child_of_a_localhost_parent_loses_the_profile():
    env = {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    assert transport.use_loopback(env)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'SUBNET'
    assert not transport.use_loopback(env)
    assert P not in env
    assert transport.use_loopback({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
                                   P: transport.PROFILE})  # idempotent


def test_the_shipped_profile_is_installed_and_says_loopback_udp():
    assert os.path.isfile(transport.PROFILE)
    ns = {'f': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}
    root = ET.parse(transport.PROFILE).getroot()
    part = root.find('f:participant', ns)
    assert part.get('is_default_profile') == 'true'
    addresses = [a.text for a in part.iterfind(
        'f:rtps/f:defaultUnicastLocatorList/f:locator/f:udpv4/f:address', ns)]
    assert addresses == ['127.0.0.1']

"""Message-info callbacks on both rclpy executors (real DDS in the test's own domain).

rclpy 7.1.6's EventsExecutor calls a ``(msg, info)`` callback with the tuple as one argument;
``shell.with_message_info`` is what lets the controllers' setpoint subscriptions (which tell the
two subscriptions' copies of a sample apart by its DDS identity) and the recorder (which logs the
rmw receive and source times) run on it. The bare-callback case documents the upstream bug: if a
later rclpy fixes it, that test fails and the workaround can go.
"""
import time

import pytest
import rclpy
from std_msgs.msg import Float64

from auv_msgs_py.nodes import shell

pytestmark = pytest.mark.ros


def _deliver(domain, kind, callback, received, count=3, timeout=10.0):
    """
    Publish Float64 samples to a subscription with ``callback``, spun by ``make_executor(kind)``,
    until ``received`` holds ``count``. Returns the executor's class name and whether
    :func:`shell.takes_message_info` held the node back from the EventsExecutor.
    """
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    try:
        node = rclpy.create_node('executor_probe', context=ctx)
        node.create_subscription(Float64, 'x', callback, 10)
        pub = node.create_publisher(Float64, 'x', 10)
        executor = shell.make_executor(kind, ctx, [node], 'test')
        executor.add_node(node)
        deadline = time.monotonic() + timeout
        k = 0
        while time.monotonic() < deadline and len(received) < count:
            k += 1
            pub.publish(Float64(data=float(k)))
            executor.spin_once(timeout_sec=0.05)
        executor.shutdown()
        return type(executor).__name__, shell.takes_message_info(node)
    finally:
        rclpy.try_shutdown(context=ctx)


@pytest.mark.parametrize('kind, executor', [('auto', 'EventsExecutor'),
                                            ('events', 'EventsExecutor'),
                                            ('single', 'SingleThreadedExecutor')])
def test_a_wrapped_message_info_callback_gets_message_and_info(ros_domain, kind, executor):
    received = []

    def on_sample(msg, info):
        received.append((msg.data, info['publication_sequence_number'], info['source_timestamp']))
    ran, held_back = _deliver(ros_domain, kind, shell.with_message_info(on_sample), received)
    assert (ran, held_back) == (executor, False)
    assert len(received) >= 3
    values = [r[0] for r in received]
    seqs = [r[1] for r in received]
    assert values == sorted(values) and seqs == sorted(seqs) and len(set(seqs)) == len(seqs)
    assert all(r[2] > 1.5e18 for r in received)  # a wall-clock source timestamp [ns]


def test_make_executor_keeps_a_bare_message_info_callback_off_the_events_executor(ros_domain):
    received = []

    def on_sample(msg, info):
        received.append(msg.data)
    ran, held_back = _deliver(ros_domain, 'auto', on_sample, received)
    assert (ran, held_back) == ('SingleThreadedExecutor', True)
    assert len(received) >= 3


def test_rclpy_events_executor_still_passes_message_and_info_as_one_tuple(ros_domain):
    """The upstream behaviour the wrapper exists for: a bare (msg, info) callback gets one tuple.

    Forced onto the EventsExecutor (bypassing make_executor's check) with a callback that takes
    anything, so the call itself cannot fail.
    """
    from rclpy.experimental import EventsExecutor
    from rclpy.subscription import Subscription
    calls = []
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ros_domain)
    try:
        node = rclpy.create_node('executor_bug_probe', context=ctx)
        sub = node.create_subscription(Float64, 'y', lambda *a: calls.append(a), 10)
        sub._callback_type = Subscription.CallbackType.WithMessageInfo
        pub = node.create_publisher(Float64, 'y', 10)
        executor = EventsExecutor(context=ctx)
        executor.add_node(node)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and not calls:
            pub.publish(Float64(data=1.0))
            executor.spin_once(timeout_sec=0.05)
        executor.shutdown()
    finally:
        rclpy.try_shutdown(context=ctx)
    assert calls, 'no sample delivered'
    assert len(calls[0]) == 1 and isinstance(calls[0][0], tuple), (
        f'rclpy now calls a message-info callback with {len(calls[0])} arguments: the '
        'with_message_info workaround in auv_msgs_py/nodes/shell.py may be dropped')

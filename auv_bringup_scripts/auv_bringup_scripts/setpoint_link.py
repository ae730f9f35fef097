# Copyright 2026 auv-adrc contributors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""
Confirmed setpoints: publish ``setpoint/<loop>`` and follow what the targeted controller says.

One implementation for ``auv setpoint`` (:mod:`auv_bringup_scripts.verbs.setpoint`, steps and
``--ramp``) and the mission player (:mod:`auv_bringup_scripts.nodes.mission_player`).

A setpoint counts as applied only when the controller node ``<ns>/<loop>_controller`` reports the
value on ``<loop>_controller/active_setpoint`` (std_msgs/Float64, reliable, transient local: the
latched value arrives as soon as the subscription matches). Any other subscriber of
``setpoint/<loop>`` -- a recorder, a viewer -- counts for nothing. The publisher is the contract's
transient-local one, so a controller whose subscription matches only after the publish still gets
the sample, as long as the publishing process lives: callers keep spinning until :meth:`outcome`
is no longer ``pending``.

A controller that refuses a setpoint (out of its own ``max_depth``/``max_speed``, not finite)
reports it at once on ``/diagnostics`` with the reason and the refused sample's DDS source
timestamp (``last_refused_reason``, ``last_refused_source_stamp``). The source timestamp is taken
by this process' DDS writer from this host's clock during ``publish()``, so a refusal is ours
exactly when that stamp lies within the wall-clock interval around our last ``publish()`` call --
no clock comparison between hosts is involved.

If nothing is confirmed within the timeout, :meth:`SetpointLink.explain` says what is missing,
from the ROS graph: no such node in this domain, a node that does not subscribe the topic, or a
node that is up but reports another value.
"""
from dataclasses import dataclass
import time

from auv_msgs_py import qos, topics
from auv_msgs_py.nodes import shell

__all__ = ['Outcome', 'SetpointLink', 'SetpointLinks']


@dataclass(frozen=True)
class Outcome:
    """``state``: pending | confirmed | refused | failed; ``text`` says why for the last two."""

    state: str
    text: str = ''


class SetpointLink:
    """``setpoint/<kind>`` of one vehicle and the controller that must confirm it."""

    def __init__(self, node, kind, fmt):
        from std_msgs.msg import Float64
        self.node = node
        self.kind = kind
        self.fmt = fmt
        self.controller = topics.controller_node(kind, node.get_namespace())
        self._msg = Float64
        self.pub = node.create_publisher(Float64, topics.SETPOINT_TOPICS[kind],
                                         shell.to_qos_profile(qos.SETPOINT))
        self.sub = node.create_subscription(Float64, topics.active_setpoint_topic(kind),
                                            self._on_active,
                                            shell.to_qos_profile(qos.ACTIVE_SETPOINT))
        self.active = None          # the value the controller last reported
        self.value = None           # the value last sent
        self._sent_at = None        # monotonic time of the last send
        self._seen_at = None        # monotonic time the controller was first seen after it
        self._window = None         # (t0, t1) [ns, wall clock] around the last publish()
        self._refusal = None        # reason of the refusal of the last sent value

    @property
    def topic(self):
        """Fully qualified name of the setpoint topic."""
        return self.pub.topic_name

    def send(self, value):
        """Publish ``value`` (already validated, SI) and wait for its confirmation from now on."""
        t0 = time.time_ns()
        self.pub.publish(self._msg(data=float(value)))
        t1 = time.time_ns()
        self._window = (t0, t1)
        self.value = float(value)
        self._sent_at = time.monotonic()
        self._seen_at = None
        self._refusal = None

    def _on_active(self, msg):
        self.active = float(msg.data)

    def on_status(self, values):
        """A /diagnostics status of our controller (``{key: value}``): notes a refusal of ours."""
        try:
            stamp = int(values.get('last_refused_source_stamp') or 0)
        except ValueError:
            return
        if stamp and self._window is not None and self._window[0] <= stamp <= self._window[1]:
            kept = values.get('setpoint', '')   # its active setpoint when it refused ours
            self._refusal = (values.get('last_refused_reason') or 'no reason given',
                             float(kept) if _is_number(kept) else self.active)

    def present(self):
        """True if the controller node is on the graph."""
        return self.controller in _node_names(self.node)

    def outcome(self, timeout):
        """
        Where the last sent value stands; ``failed`` once ``timeout`` s passed without an
        answer (counted from the send, or from the controller's appearance if it came later).
        """
        if self.value is None:
            return Outcome('pending')
        if self.active is not None and self.active == self.value:
            return Outcome('confirmed', f'confirmed by {self.controller}')
        if self._refusal is not None:
            reason, active = self._refusal
            kept = '' if active is None else \
                f'; its active setpoint stays {self.fmt(self.kind, active)}'
            return Outcome('refused', f'refused by {self.controller}: {reason}{kept}')
        now = time.monotonic()
        if self._seen_at is None and self.present():
            self._seen_at = now
        start = max(self._sent_at, self._seen_at or self._sent_at)
        if now - start < timeout:
            return Outcome('pending')
        return Outcome('failed', self.explain(timeout))

    def explain(self, timeout=None):
        """Why the controller has not confirmed: from the graph and what it reported."""
        node = self.node
        domain = node.context.get_domain_id()
        names = _node_names(node)
        if self.controller not in names:
            same = sorted(n for n in names if n.endswith(f'/{self.kind}_controller'))
            if same:
                hint = f' (seen: {", ".join(same)}; wrong --ns?)'
            elif len(names) <= 1:
                hint = ' (no other node in this domain: is the vehicle running, with this ' \
                       'ROS_DOMAIN_ID?)'
            else:
                hint = ''
            return f'no {self.controller} in ROS domain {domain}{hint}'
        within = f' within {timeout:g} s' if timeout is not None else ''
        want = f'{self.kind} = {self.fmt(self.kind, self.value)}' if self.value is not None \
            else f'its {self.kind} setpoint'
        subs = {_fq(i.node_namespace, i.node_name)
                for i in node.get_subscriptions_info_by_topic(self.topic)}
        if self.controller not in subs:
            return f'{self.controller} is up but does not subscribe {self.topic}'
        if self.active is None:
            return (f'{self.controller} is up but did not confirm {want}{within} (it reported '
                    f'no value on {self.sub.topic_name})')
        return (f'{self.controller} is up but did not confirm {want}{within} (it reports '
                f'{self.fmt(self.kind, self.active)})')


class SetpointLinks:
    """
    The links of several loops of one vehicle (the node's namespace), sharing one /diagnostics
    subscription.
    """

    def __init__(self, node, kinds, fmt):
        from diagnostic_msgs.msg import DiagnosticArray
        self.links = {k: SetpointLink(node, k, fmt) for k in kinds}
        self._by_node = {link.controller: link for link in self.links.values()}
        node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self._on_diagnostics,
                                 shell.to_qos_profile(qos.DIAGNOSTICS))

    def __getitem__(self, kind):
        return self.links[kind]

    def _on_diagnostics(self, msg):
        for status in msg.status:
            link = self._by_node.get(status.name)
            if link is not None:
                link.on_status({kv.key: kv.value for kv in status.values})


def _is_number(text):
    try:
        float(text)
    except (TypeError, ValueError):
        return False
    return True


def _fq(namespace, name):
    return f'{namespace.rstrip("/")}/{name}'


def _node_names(node):
    return {_fq(ns, n) for n, ns in node.get_node_names_and_namespaces()}

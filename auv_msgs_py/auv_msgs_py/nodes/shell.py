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
The rclpy side every project node shares: parameters, QoS profiles, executor, ``main``.

* :func:`declare` / :func:`declare_many`: each parameter gets a
  :class:`rcl_interfaces.msg.ParameterDescriptor` with a description that states its unit, a
  ``FloatingPointRange``/``IntegerRange`` that rclpy itself enforces (so ``--ros-args -p dt:=-1``
  and a run-time ``set_parameters`` outside the range are refused with a reason), and
  ``read_only`` for what cannot change after start (vehicle physics, rates); an *auto-or-number*
  row (default ``auto``, :mod:`auv_msgs_py.param_table`) is declared with ``dynamic_typing``.
* :func:`to_qos_profile` / :func:`policy_strings`: a contract :class:`~auv_msgs_py.qos.QosSpec`
  as the rclpy ``QoSProfile`` and back.
* :func:`make_executor`: rclpy's C++ ``EventsExecutor`` where it works, else
  ``SingleThreadedExecutor`` (``AUV_EXECUTOR``, see there).
* :func:`run_node` / :func:`run_nodes`: ``main`` of a node process and of a container of several
  nodes (``auv bringup --compose``), with the teardown bounded by :class:`TeardownWatchdog`.
"""
import inspect
import math
import os
import sys

from auv_msgs_py import transport
from auv_msgs_py.param_table import bound_problem, is_auto_row, unit_of

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rcl_interfaces.msg import SetParametersResult

__all__ = ['declare', 'declare_many', 'refuse', 'accept', 'to_qos_profile', 'policy_strings',
           'make_executor', 'executor_kind', 'with_message_info', 'publish_watched', 'run_node',
           'run_nodes', 'TeardownWatchdog']


def declare(node, name, default, description, low=None, high=None, read_only=False,
            dynamic_typing=False):
    """
    Declare ``name`` on ``node`` with a full descriptor and return its current value.

    ``low``/``high`` give an inclusive range for numeric parameters (``math.inf`` for an open
    side). An auto-or-number parameter (``dynamic_typing``) states its range in the descriptor's
    ``additional_constraints`` instead: a ``floating_point_range`` would hold only its double
    values, with rclpy's words, while the node's own check holds every value with the table's
    (``omega_c: nan is not finite``), at start-up and at run time alike. Strings may list their
    choices in the description.
    """
    desc = ParameterDescriptor(name=name, description=description, read_only=read_only,
                               dynamic_typing=dynamic_typing)
    _coerce_integer_override(node, name, default)
    if isinstance(default, bool):
        pass
    elif dynamic_typing:
        lo, hi = ('-inf' if low is None else f'{low:g}'), ('inf' if high is None else f'{high:g}')
        unit = unit_of(description)
        desc.additional_constraints = f'{default}, or a number in [{lo}, {hi}]{unit}'
    elif isinstance(default, float) and (low is not None or high is not None):
        lo = -1e308 if low is None or low == -math.inf else float(low)
        hi = 1e308 if high is None or high == math.inf else float(high)
        desc.floating_point_range = [FloatingPointRange(from_value=lo, to_value=hi, step=0.0)]
    elif isinstance(default, int) and (low is not None or high is not None):
        lo = -2**62 if low is None else int(low)
        hi = 2**62 if high is None else int(high)
        desc.integer_range = [IntegerRange(from_value=lo, to_value=hi, step=1)]
    _refuse_bad_override(node, (name, default, description, low, high))
    from rclpy.exceptions import ParameterException
    try:
        return node.declare_parameter(name, default, desc).value
    except ParameterException as exc:  # a bad --ros-args -p / params-file value: say why
        raise ValueError(f'{name}: {exc}') from None


def _refuse_bad_override(node, row):
    """
    A ``--ros-args -p`` / parameter-file value outside the row's range (or not finite) refused
    with the table's own words (``omega_c: nan is not finite``, ``omega_c: 150 is outside the
    allowed range [0.001, 100] rad/s``), as ``--set`` and ``--dry-run`` say it, instead of
    rclpy's descriptor message; other values are left to rclpy and the node.
    """
    overrides = getattr(node, '_parameter_overrides', None) or {}
    problem = bound_problem(row, getattr(overrides.get(row[0]), 'value', None))
    if problem:
        raise ValueError(f'{row[0]}: {problem}')


def _coerce_integer_override(node, name, default):
    """Accept ``-p dt:=1`` for a float parameter (rclpy would refuse the INTEGER type)."""
    from rclpy.parameter import Parameter
    overrides = getattr(node, '_parameter_overrides', None)
    if not isinstance(default, float) or isinstance(default, bool) or not overrides:
        return
    given = overrides.get(name)
    if given is not None and given.type_ == Parameter.Type.INTEGER:
        overrides[name] = Parameter(name, Parameter.Type.DOUBLE, float(given.value))


def declare_many(node, specs):
    """
    Declare a list of ``(name, default, description, low, high, read_only)`` tuples; return
    ``{name: value}``.

    A row whose default is ``auto`` (:func:`auv_msgs_py.param_table.is_auto_row`) is declared
    with ``dynamic_typing``: rclpy then takes ``auto``, a double or an integer for it (and any
    other type, which the node's own check refuses with the parameter's name).
    """
    out = {}
    for spec in specs:
        name, default, description, *rest = spec
        low, high, read_only = (list(rest) + [None, None, False])[:3]
        out[name] = declare(node, name, default, description, low, high, bool(read_only),
                            dynamic_typing=is_auto_row(spec))
    return out


def refuse(reason):
    """A failed :class:`SetParametersResult` with ``reason``."""
    return SetParametersResult(successful=False, reason=reason)


def accept():
    """A successful :class:`SetParametersResult`."""
    return SetParametersResult(successful=True)


#: Seconds a node's teardown (destroy_node, rclpy shutdown) may take before the process forces
#: its exit; the environment variable ``AUV_TEARDOWN_TIMEOUT`` overrides it.
TEARDOWN_TIMEOUT = 5.0
#: Extra seconds after which a teardown that holds the GIL is ended from C (faulthandler).
TEARDOWN_GRACE = 2.0


class TeardownWatchdog:
    """
    Bound a node's teardown: once stopping, the process ends within ``timeout`` seconds.

    Fast DDS' participant teardown (``rmw_destroy_node``) was seen spinning at 100 % CPU for
    over ten minutes after SIGINT, deaf to SIGTERM. While the watchdog is armed:

    * a thread prints ``<label>: teardown stuck in <phase> for N s; forcing exit`` and calls
      ``os._exit(code)`` after ``timeout`` s;
    * if the stuck call holds the GIL (no Python thread can run), ``faulthandler`` ends the
      process from its own C thread ``TEARDOWN_GRACE`` s later (exit 1), printing where every
      thread was;
    * SIGINT and SIGTERM are back at their default action, so a second one ends the process at
      once (it is killed by that signal), even from inside C code.
    """

    def __init__(self, label, code, timeout=None):
        import faulthandler
        import signal
        import threading
        if timeout is None:
            try:
                timeout = float(os.environ.get('AUV_TEARDOWN_TIMEOUT', TEARDOWN_TIMEOUT))
            except ValueError:
                timeout = TEARDOWN_TIMEOUT
        self.label, self.code, self.timeout = label, code, max(float(timeout), 0.1)
        self.phase = 'teardown'
        self._done = threading.Event()
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                signal.signal(sig, signal.SIG_DFL)
        self._faulthandler = faulthandler
        faulthandler.dump_traceback_later(self.timeout + TEARDOWN_GRACE, exit=True,
                                          file=sys.__stderr__)

        def watch():
            if self._done.wait(self.timeout):
                return
            sys.__stderr__.write(f'{self.label}: teardown stuck in {self.phase} for '
                                 f'{self.timeout:g} s; forcing exit\n')
            sys.__stderr__.flush()
            os._exit(self.code)
        threading.Thread(target=watch, name='teardown-watchdog', daemon=True).start()

    def cancel(self):
        self._done.set()
        self._faulthandler.cancel_dump_traceback_later()


def to_qos_profile(spec):
    """The ``rclpy.qos.QoSProfile`` of a :class:`~auv_msgs_py.qos.QosSpec`."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=spec.depth,
        reliability=(ReliabilityPolicy.RELIABLE if spec.reliability == 'reliable'
                     else ReliabilityPolicy.BEST_EFFORT),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if spec.durability == 'transient_local'
                    else DurabilityPolicy.VOLATILE))


def policy_strings(qos_profile):
    """``(reliability, durability)`` of an rclpy ``QoSProfile`` as the contract's strings."""
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
    rel = 'best_effort' if qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT else 'reliable'
    dur = ('transient_local' if qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
           else 'volatile')
    return rel, dur


#: Seconds one ``spin_once`` of :func:`run_nodes` waits at most (how soon a shutdown is seen).
SPIN_PERIOD = 0.1
#: ``AUV_EXECUTOR``: ``auto`` (default), ``events`` or ``single``.
EXECUTOR_ENV = 'AUV_EXECUTOR'
EXECUTOR_KINDS = ('auto', 'events', 'single')


def executor_kind(default='auto'):
    """The executor asked for by ``AUV_EXECUTOR`` (``default`` when unset); ValueError if bad."""
    kind = os.environ.get(EXECUTOR_ENV, '').strip().lower() or default
    if kind not in EXECUTOR_KINDS:
        raise ValueError(f'{EXECUTOR_ENV}={kind!r}: must be one of {", ".join(EXECUTOR_KINDS)}')
    return kind


class MessageInfoCallback:
    """
    A ``(msg, info)`` subscription callback that both rclpy executors can call.

    rclpy 7.1.6's EventsExecutor calls a message-info callback with one argument, the
    ``(msg, info)`` tuple that ``take_message`` returned, where the Python executor passes two
    (reproduced here; the C++ ``HandleSubscriptionReady`` calls ``callback(msg_info)``). A plain
    two-argument callback therefore fails at the first message (``TypeError``, or ``SystemError:
    null argument to internal routine`` from a bound method). This adapter presents rclpy with a
    two-argument signature, so rclpy marks the subscription ``WithMessageInfo``, and accepts
    either calling convention, so the same node runs on either executor (and on an rclpy that
    fixes the call).
    """

    __signature__ = inspect.Signature([
        inspect.Parameter('msg', inspect.Parameter.POSITIONAL_ONLY),
        inspect.Parameter('info', inspect.Parameter.POSITIONAL_ONLY)])

    def __init__(self, callback):
        self.callback = callback

    def __call__(self, *args):
        if len(args) == 1:  # EventsExecutor: one (msg, info) tuple
            args = args[0]
        return self.callback(*args)


def with_message_info(callback):
    """``callback(msg, info)`` wrapped for either executor (see :class:`MessageInfoCallback`)."""
    return MessageInfoCallback(callback)


def publish_watched(publisher, build):
    """
    Publish ``build()`` only while ``publisher`` has a matched subscription.

    For the topics only observers read (a controller's debug array; the plant's ground truth,
    ENU odometry and /tf): they are volatile, so a subscriber cannot tell whether a sample was
    built before it matched, and a vehicle nobody watches saves the build and the publish of
    up to six of the ten or so messages of a step.
    """
    if publisher.get_subscription_count():
        publisher.publish(build())


def takes_message_info(node):
    """
    True if a subscription of ``node`` has a bare ``(msg, info)`` callback, one that rclpy 7.1.6's
    EventsExecutor cannot call (see :class:`MessageInfoCallback`; a wrapped one it can).
    """
    from rclpy.subscription import Subscription
    return any(getattr(s, '_callback_type', None) == Subscription.CallbackType.WithMessageInfo
               and not isinstance(s.callback, MessageInfoCallback)
               for s in node.subscriptions)


def make_executor(kind, context, nodes=(), label=None):
    """
    An executor for ``nodes`` on ``context``.

    ``events``: rclpy's C++ EventsExecutor (several times less CPU per message than the Python
    executor); ``single``: SingleThreadedExecutor; ``auto``: events unless a node has a bare
    message-info callback (see :func:`takes_message_info`; the project's own are wrapped with
    :func:`with_message_info`). ``events`` falls back to single, with
    a line on stderr, when the EventsExecutor is missing or cannot serve one of ``nodes``.
    """
    from rclpy.executors import SingleThreadedExecutor
    if kind in ('events', 'auto'):
        blocked = [n.get_fully_qualified_name() for n in nodes if takes_message_info(n)]
        if blocked:
            if kind == 'events':
                print(f'{label or "node"}: EventsExecutor cannot serve message-info callbacks '
                      f'({", ".join(blocked)}); using SingleThreadedExecutor', file=sys.stderr)
        else:
            try:
                from rclpy.experimental import EventsExecutor
                return EventsExecutor(context=context)
            except ImportError as exc:
                print(f'{label or "node"}: EventsExecutor unavailable ({exc}); using '
                      'SingleThreadedExecutor', file=sys.stderr)
    return SingleThreadedExecutor(context=context)


def run_node(make_node, label, args=None):
    """
    ``main`` of every project node: init, build with ``make_node()``, spin, clean shutdown.

    Returns the exit code: 0 after Ctrl-C/SIGTERM (no traceback), 2 when rcl refuses the
    arguments or the node refuses its parameters (``ValueError``: the reason is printed, prefixed
    with ``label``). Other errors propagate, so a crash is a crash (bringup logs and respawns).
    The teardown is bounded by :class:`TeardownWatchdog` (a second signal ends it at once). The
    executor is :func:`make_executor`'s choice for ``AUV_EXECUTOR``.
    """
    return run_nodes([(None, make_node)], label, args)


def run_nodes(makers, label, args=None):
    """
    :func:`run_node` for several nodes in one process on one executor (a container).

    ``makers``: ``[(name, make_node), ...]``; ``name`` (the node's fully qualified name, or None
    for a single node) prefixes a refusal (``label: /auv1/plant: reason``, exit 2), and a node
    whose callback raises is named on stderr (``label: node /auv1/plant failed: ...``) before the
    error propagates (exit 1, the traceback follows), so the supervisor can say which one died.
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException
    try:
        kind = executor_kind()
    except ValueError as err:
        print(f'{label}: {err}', file=sys.stderr)
        return 2
    transport.use_loopback()  # before the participant: see auv_msgs_py.transport
    try:
        rclpy.init(args=args)
    except RuntimeError as err:  # rcl's own argument errors (e.g. an unparsable --params-file)
        print(f'{label}: {err}', file=sys.stderr)
        return 2
    nodes = []
    code = 1  # until the run ends in a way that is not a crash
    building = None
    try:
        for name, make_node in makers:
            building = name
            nodes.append(make_node())
        building = None
        executor = make_executor(kind, rclpy.get_default_context(), nodes, label)
        for node in nodes:
            executor.add_node(node)
        context = rclpy.get_default_context()
        try:
            # spin_once in a loop, not spin(): rclpy 7.1.6's EventsExecutor.spin() fired no
            # timer here and deadlocked a shutdown from the signal handler.
            while context.ok():
                executor.spin_once(timeout_sec=SPIN_PERIOD)
        except (KeyboardInterrupt, ExternalShutdownException, ValueError, RuntimeError):
            raise
        except BaseException as exc:
            if len(makers) > 1:
                who = _failed_node(exc, nodes)
                print(f'{label}: node {who} failed: {type(exc).__name__}: {exc}',
                      file=sys.stderr, flush=True)
            raise
        code = 0
    except (KeyboardInterrupt, ExternalShutdownException):
        code = 0
    except RuntimeError:
        # Ctrl-C can shut the context down while the executor is taking a message; that is a
        # clean shutdown, not an error. Anything else is re-raised.
        if rclpy.ok():
            raise
        code = 0
    except ValueError as err:
        print(f'{label}: {building + ": " if building else ""}{err}', file=sys.stderr)
        code = 2
    finally:
        watchdog = TeardownWatchdog(label, code)
        try:
            for node in reversed(nodes):
                watchdog.phase = 'destroy_node'
                node.destroy_node()
            watchdog.phase = 'rclpy shutdown'
            rclpy.try_shutdown()
        finally:
            watchdog.cancel()
    return code


def _failed_node(exc, nodes):
    """Fully qualified name of the node whose method raised ``exc`` (innermost frame first)."""
    frames = []
    tb = exc.__traceback__
    while tb is not None:
        frames.append(tb.tb_frame)
        tb = tb.tb_next
    ids = {id(n): n for n in nodes}
    for frame in reversed(frames):
        node = ids.get(id(frame.f_locals.get('self')))
        if node is not None:
            return node.get_fully_qualified_name()
    return '(unknown)'

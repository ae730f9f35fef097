"""ROS loop benchmark: latency of plant -> controllers -> plant over DDS, CPU, lockstep speed.

Usage::

    .venv/bin/python benchmarks/ros_loop.py [--duration 60] [--warmup 5] [--out FILE]

Measured in one run, on this machine, with the isolation settings (localhost discovery, a private
ROS_DOMAIN_ID), over the ``--duration`` s after a ``--warmup`` (discovery, numba load, first
setpoints; not counted):

* ``loop_latency_ms`` {median, p99, samples}: the plant's receipt time of each ``actuators/cmd``
  minus the publish time of the ``odom`` whose stamp it answers, with the plant at 100 Hz real
  time. The plant only writes its events (``trace_dir``, :mod:`auv_model.plant_trace`); the
  samples are matched, cut to the measurement window and sorted here after the run, so the
  measured process neither sorts nor keeps a sample history;
* ``cpu_pct`` per node (``/proc/<pid>/stat`` utime + stime over the window, % of one core);
* ``lockstep_steps_per_s``: states per wall second in lockstep mode (as fast as the graph allows),
  from the states the plant published in the window (a figure, no target);
* ``pingpong_latency_ms``: the floor -- a bare rclpy process pair echoing an Odometry as a
  JointState, measured the same way (publish -> answer received);
* ``cpu_pct_graph``: the sum of ``cpu_pct``;
* ``composed`` {loop_latency_ms, cpu_pct_graph, lockstep_steps_per_s}: the same measurements with
  the four nodes in one ``vehicle_container`` process (``auv bringup --compose``);
* ``executor``: ``AUV_EXECUTOR`` the nodes ran with (``--executor``; default auto).

Targets (issue 15; :mod:`targets` rows ``ros_loop.*``, exit code 1 if one fails), in both modes:
loop latency median <= 2x and p99 <= 3x the ping-pong floor of the same run; whole graph <= 50 %
of one core process-per-node, <= 25 % composed; lockstep >= 300 states/s process-per-node,
>= 1000 composed.
"""
import argparse
import json
import math
import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

sys.path.insert(0, HERE)

import targets as T  # noqa: E402
from auv_bringup_scripts.launch.procutil import allocate_domain, isolated_env, release_domain, \
    start_process, stop_process  # noqa: E402
from auv_model import plant_trace  # noqa: E402

BIN = os.path.dirname(sys.executable)
NODES = ('plant', 'speed_controller', 'depth_controller', 'heading_controller')
CLK_TCK = os.sysconf('SC_CLK_TCK')


def cpu_seconds(pid):
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def free_domain():
    dom = allocate_domain()
    return dom, dom


def setpoint_probe(domain):
    """A probe node that latches the setpoints the graph runs at."""
    import rclpy
    from std_msgs.msg import Float64
    from auv_msgs_py import qos, topics
    from auv_msgs_py.nodes import shell
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('bench_probe', context=ctx)
    pubs = {k: node.create_publisher(Float64, name, shell.to_qos_profile(qos.SETPOINT))
            for k, name in topics.SETPOINT_TOPICS.items()}
    for k, v in (('depth', 10.0), ('speed', 1.5), ('heading', 1.57)):
        pubs[k].publish(Float64(data=v))
    return ctx, node


def spin_for(ctx, node, seconds):
    from rclpy.executors import SingleThreadedExecutor
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=0.1)
    ex.remove_node(node)
    ex.shutdown()


def run_graph(duration, warmup, lockstep, logdir, add_on=None, composed=False, executor=None):
    """One measurement; ``add_on(env, logdir)``, if given, starts more of the graph after the nodes
    (e.g. the Foxglove bridge, ``foxglove_loop.py``) and returns the function that stops it.
    ``composed``: the four nodes in one vehicle_container; ``executor``: ``AUV_EXECUTOR``."""
    dom, lock = free_domain()
    env = isolated_env(dom, extra={'AUV_EXECUTOR': executor} if executor else None)
    trace_dir = tempfile.mkdtemp(prefix='trace_', dir=logdir)
    extra = ['-p', 'lockstep:=true', '-p', 'use_sim_time:=true'] if lockstep else []
    ctl_extra = ['-p', 'use_sim_time:=true'] if lockstep else []
    procs = {}
    stop_extra = None
    ctx, node = setpoint_probe(dom)
    try:
        if composed:
            argv = [sys.executable, '-P', '-m', 'auv_bringup_scripts.nodes.vehicle_container']
            for name in NODES[1:]:
                argv += ['--node', f'auv_adrc_controller/{name}', '--ros-args', *ctl_extra]
            argv += ['--node', 'auv_model/plant', '--ros-args', '-p', 'initial_speed:=1.5',
                     '-p', f'trace_dir:={trace_dir}', *extra]
            procs['vehicle'] = start_process(
                argv, env=env, stdout=open(os.path.join(logdir, 'vehicle'), 'wb'),
                stderr=open(os.path.join(logdir, 'vehicle.err'), 'wb'))
        for name in NODES[1:] if not composed else ():
            procs[name] = start_process([os.path.join(BIN, name), '--ros-args', *ctl_extra],
                                        env=env, stdout=open(os.path.join(logdir, name), 'wb'),
                                        stderr=open(os.path.join(logdir, name + '.err'), 'wb'))
        if not composed:
            procs['plant'] = start_process(
                [os.path.join(BIN, 'plant'), '--ros-args', '-p', 'initial_speed:=1.5',
                 '-p', f'trace_dir:={trace_dir}', *extra],
                env=env, stdout=open(os.path.join(logdir, 'plant'), 'wb'),
                stderr=open(os.path.join(logdir, 'plant.err'), 'wb'))
        if add_on is not None:
            stop_extra = add_on(env, logdir)
        spin_for(ctx, node, warmup)  # warm-up: discovery, numba load, first setpoints
        cpu0 = {n: cpu_seconds(p.pid) for n, p in procs.items()}
        t0 = time.monotonic_ns()
        spin_for(ctx, node, duration)
        t1 = time.monotonic_ns()
        wall = (t1 - t0) * 1e-9
        cpu = {n: 100.0 * (cpu_seconds(p.pid) - cpu0[n]) / wall for n, p in procs.items()}
    finally:
        if stop_extra is not None:
            stop_extra()
        for p in reversed(list(procs.values())):
            stop_process(p)
        node.destroy_node()
        import rclpy
        rclpy.try_shutdown(context=ctx)
        release_domain(lock)
    path = plant_trace.trace_path(trace_dir, '/plant')
    if not os.path.exists(path):
        return dict(cpu_pct=cpu, steps_per_s=None,
                    latency_ms=plant_trace.latency_summary_ms([]),
                    error=f'the plant wrote no trace ({path}); see {logdir}/plant.err')
    states, commands = plant_trace.read_trace(path)
    window = plant_trace.states_in(states, t0, t1)
    return dict(cpu_pct=cpu, steps_per_s=len(window) / wall,
                latency_ms=plant_trace.latency_summary_ms(
                    plant_trace.loop_latencies(states, commands, t0, t1)),
                states_in_window=len(window))


def pingpong(duration):
    """Floor: two bare rclpy processes; latency = answer receipt - publish (monotonic)."""
    dom, lock = free_domain()
    env = isolated_env(dom)
    pong = start_process([sys.executable, os.path.join(HERE, 'pingpong.py'), 'pong'], env=env)
    try:
        out = tempfile.NamedTemporaryFile(suffix='.json', delete=False).name
        ping = start_process([sys.executable, os.path.join(HERE, 'pingpong.py'), 'ping',
                              str(duration), out], env=env)
        ping.wait(timeout=duration + 60)
        with open(out) as f:
            return json.load(f)
    finally:
        stop_process(pong)
        release_domain(lock)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--duration', type=float, default=60.0, help='seconds per measurement')
    ap.add_argument('--warmup', type=float, default=5.0,
                    help='seconds before each measurement (not counted)')
    ap.add_argument('--out', help='write the JSON result here')
    ap.add_argument('--executor', choices=('auto', 'events', 'single'), default=None,
                    help='AUV_EXECUTOR of the nodes (default: their default, auto)')
    ap.add_argument('--mode', choices=('both', 'process', 'composed'), default='both',
                    help='measure process-per-node, composed, or both (default)')
    args = ap.parse_args(argv)
    logdir = tempfile.mkdtemp(prefix='ros_loop_')
    floor = pingpong(min(args.duration, 30.0))
    res = {'duration_s': args.duration, 'warmup_s': args.warmup, 'logs': logdir,
           'executor': args.executor or 'auto', 'pingpong_latency_ms': floor,
           'load_average': os.getloadavg()}
    modes = {'process': False, 'composed': True}
    if args.mode != 'both':
        modes = {args.mode: modes[args.mode]}
    res['targets'] = []
    for mode, composed in modes.items():
        rt = run_graph(args.duration, args.warmup, False, logdir, composed=composed,
                       executor=args.executor)
        ls = run_graph(min(args.duration, 30.0), args.warmup, True, logdir, composed=composed,
                       executor=args.executor)
        lat = rt['latency_ms']
        out = {'loop_latency_ms': lat, 'cpu_pct': rt['cpu_pct'],
               'cpu_pct_graph': sum(rt['cpu_pct'].values()),
               'lockstep_steps_per_s': ls['steps_per_s']}
        if composed:
            res['composed'] = out
        else:
            res.update(out)
        why = rt.get('error') or (None if lat['samples'] else
                                  f'no command answered the {rt["states_in_window"]} states '
                                  f'the plant published in the window; see {logdir}')
        pre, what = ('ros_loop.composed.', 'composed, ') if composed else ('ros_loop.', '')
        fm, fp = floor.get('median'), floor.get('p99')
        nofloor = None if fm and fp else 'no ping-pong floor measured'
        res['targets'] += [
            T.target(pre + 'loop_latency_median_ms', f'{what}loop latency plant -> controllers '
                     '-> plant, median <= 2x the ping-pong floor [ms]', lat['median'], '<=',
                     2.0 * fm if fm else math.nan, baseline=fm, reason=why or nofloor),
            T.target(pre + 'loop_latency_p99_ms', f'{what}loop latency plant -> controllers -> '
                     'plant, p99 <= 3x the ping-pong floor [ms]', lat['p99'], '<=',
                     3.0 * fp if fp else math.nan, baseline=fp, reason=why or nofloor),
            T.target(pre + 'cpu_pct_graph', f'{what}CPU of plant + 3 controllers at 100 Hz '
                     '[% of a core]', out['cpu_pct_graph'], '<=', 25.0 if composed else 50.0),
            T.target(pre + 'lockstep_steps_per_s', f'{what}lockstep states per wall second',
                     ls['steps_per_s'], '>=', 1000.0 if composed else 300.0,
                     reason=ls.get('error')),
        ]
        print(f'[{mode}] loop latency: {lat["samples"]} samples in {args.duration:g} s after a '
              f'{args.warmup:g} s warm-up, median {lat["median"]} ms, p99 {lat["p99"]} ms; '
              f'floor (bare rclpy ping-pong) median {floor["median"]:.3f} ms, p99 '
              f'{floor["p99"]:.3f} ms')
        for n, c in rt['cpu_pct'].items():
            print(f'[{mode}] {"cpu " + n + " [%]":<28} {c:>10.1f}')
        sps = ls['steps_per_s']
        print(f'[{mode}] {"lockstep steps/s":<28} {sps if sps is None else round(sps, 1):>10}')
    print(f'load average {res["load_average"]}')
    T.print_targets(res['targets'])
    if args.out:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        with open(args.out, 'w') as f:
            json.dump(res, f, indent=2)
    return T.exit_code(res['targets'])


if __name__ == '__main__':
    sys.exit(main())

"""Does the live Foxglove view cost the control loop anything? Loop latency with and without it.

Usage::

    .venv/bin/python benchmarks/foxglove_loop.py [--duration 20] [--warmup 5] [--out FILE]

The same measurement as ``ros_loop.py`` (plant at 100 Hz real time + three ADRC controllers; the
plant's receipt of each ``actuators/cmd`` minus the publish time of the ``odom`` it answers, from
the plant's own event trace) in four set-ups, one after the other:

* ``none``: no bridge;
* ``idle``: the ``foxglove_bridge`` node running, no client connected;
* ``client``: a WebSocket client (in this process) subscribed to every advertised channel and
  reading all of it (the bridge forwards ~1000 msg/s and builds the scene and transforms);
* ``stuck``: a client subscribed to every channel that never reads (its TCP window fills; the
  server drops the oldest messages for it).

Also the bridge's CPU (% of one core). A figure, no target: on a shared 2-core machine the
differences between set-ups are within the run-to-run spread unless the bridge takes a core.
"""
import argparse
import json
import os
import re
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

import ros_loop  # noqa: E402
from auv_bringup_scripts.launch.procutil import start_process, stop_process  # noqa: E402


def _wait_port(log_path, proc, timeout=30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        with open(log_path, 'rb') as f:
            m = re.search(rb'serving ws://localhost:(\d+)', f.read())
        if m:
            return int(m.group(1))
        if proc.poll() is not None:
            break
        time.sleep(0.1)
    raise RuntimeError(f'the bridge did not start; see {log_path}')


def _client(port, read, stop, counts):
    """Subscribe to every channel advertised in the first 3 s; read until ``stop`` (or never)."""
    from websockets.sync.client import connect
    ws = connect(f'ws://127.0.0.1:{port}', subprotocols=['foxglove.sdk.v1'], max_size=None,
                 legacy=True)
    channels = {}
    end = time.monotonic() + 3.0
    while time.monotonic() < end:
        try:
            frame = ws.recv(timeout=0.2)
        except TimeoutError:
            continue
        if isinstance(frame, str):
            msg = json.loads(frame)
            if msg.get('op') == 'advertise':
                channels.update({c['id']: c['topic'] for c in msg['channels']})
    ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
        {'id': i, 'channelId': c} for i, c in enumerate(sorted(channels), 1)]}))
    counts['channels'] = len(channels)
    while not stop.is_set():
        if not read:
            time.sleep(0.1)
            continue
        try:
            frame = ws.recv(timeout=0.2)
        except TimeoutError:
            continue
        if not isinstance(frame, str) and frame[0] == 0x01:
            counts['messages'] = counts.get('messages', 0) + 1
    ws.close()


def bridge_add_on(mode, info, warmup):
    def start(env, logdir):
        log = os.path.join(logdir, f'foxglove_bridge_{mode}.log')
        proc = start_process([sys.executable, '-P', '-m',
                              'auv_bringup_scripts.nodes.foxglove_bridge', '--port', '0'],
                             env=env, stdout=open(log, 'wb'), stderr=open(log + '.err', 'wb'))
        port = _wait_port(log, proc)
        stop = threading.Event()
        thread = None
        if mode in ('client', 'stuck'):
            thread = threading.Thread(target=_client, args=(port, mode == 'client', stop, info),
                                      daemon=True)
            thread.start()
        def sample():  # CPU of the bridge over the measurement window (after the warm-up)
            info['cpu0'] = ros_loop.cpu_seconds(proc.pid)
            info['t0'] = time.monotonic()
        timer = threading.Timer(warmup, sample)
        timer.start()

        def finish():
            timer.cancel()
            if info.get('cpu0') is not None:
                info['cpu_pct'] = 100.0 * (ros_loop.cpu_seconds(proc.pid) - info['cpu0']) / (
                    time.monotonic() - info['t0'])
            stop.set()
            if thread is not None:
                thread.join(timeout=5)
            stop_process(proc)
        return finish
    return start


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--duration', type=float, default=20.0, help='seconds per set-up')
    ap.add_argument('--warmup', type=float, default=5.0)
    ap.add_argument('--modes', default='none,idle,client,stuck')
    ap.add_argument('--out')
    args = ap.parse_args(argv)
    logdir = tempfile.mkdtemp(prefix='foxglove_loop_')
    results = {}
    for mode in args.modes.split(','):
        info = {}
        add_on = None if mode == 'none' else bridge_add_on(mode, info, args.warmup)
        res = ros_loop.run_graph(args.duration, args.warmup, False, logdir, add_on=add_on)
        lat = res['latency_ms']
        results[mode] = {'loop_latency_ms': lat, 'cpu_pct_graph': sum(res['cpu_pct'].values()),
                         'cpu_pct_bridge': info.get('cpu_pct'),
                         'client_channels': info.get('channels'),
                         'client_messages': info.get('messages')}
        bridge = info.get('cpu_pct')
        print(f'{mode:<7} loop latency median {lat["median"]:.3f} ms  p99 {lat["p99"]:.3f} ms  '
              f'({lat["samples"]} samples)  graph CPU {results[mode]["cpu_pct_graph"]:.0f} %  '
              f'bridge CPU {"-" if bridge is None else f"{bridge:.0f} %"}'
              + (f'  client: {info.get("channels")} channels, {info.get("messages", 0)} msgs'
                 if mode in ('client', 'stuck') else ''), flush=True)
    if args.out:
        with open(args.out, 'w') as f:
            json.dump({'duration_s': args.duration, 'logs': logdir, 'modes': results}, f, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())

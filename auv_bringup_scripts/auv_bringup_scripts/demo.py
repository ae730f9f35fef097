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
``make demo``: the whole system on the shipped mission, recorded, then reported.

1. ``auv bringup --sim-time`` starts the plant (sim time, ``real_time_factor`` x faster than the
   wall clock), the three ADRC controllers, the recorder and the mission player with the shipped
   demo mission (dive to 10 m at 1.5 m/s, turn to 90 deg, climb to 5 m, surface) and ends when the
   mission is done;
2. ``auv report`` turns ``demo_out/demo.mcap`` into ``demo_out/demo_report.png`` and prints the
   metrics table;
3. it says which files it wrote and how to replay them.

Everything runs on a ROS domain id locked for this run, with localhost-only discovery.
"""
import argparse
import os
import subprocess
import sys
import time

from auv_bringup_scripts.argtypes import doc_summary
from auv_bringup_scripts.launch.procutil import allocate_domain, isolated_env, release_domain
from auv_bringup_scripts.paths import share_dir


def main(argv=None):
    ap = argparse.ArgumentParser(prog='python -m auv_bringup_scripts.demo',
                                 description=doc_summary(__doc__))
    ap.add_argument('--out', default='demo_out', help='output folder (default demo_out)')
    ap.add_argument('--rate', type=float, default=2.0,
                    help='simulated seconds per wall second (default 2)')
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    bag = os.path.join(args.out, 'demo.mcap')
    png = os.path.join(args.out, 'demo_report.png')
    csv = os.path.join(args.out, 'demo_timeseries.csv')
    mission = os.path.join(share_dir('auv_bringup_scripts'), 'config', 'missions', 'demo.yaml')
    auv = [sys.executable, '-m', 'auv_bringup_scripts.cli']
    domain = allocate_domain()
    env = isolated_env(domain)
    try:
        print(f'demo: ROS_DOMAIN_ID={domain}, discovery localhost only, sim time x{args.rate:g}')
        print(f'demo: mission {mission}')
        t0 = time.monotonic()
        rc = subprocess.call(auv + ['bringup', '--sim-time', '--set',
                                    f'plant.real_time_factor:={float(args.rate)!r}',
                                    '--mission', mission,
                                    '--exit-when-done', '--record', bag, '--overwrite'], env=env)
        wall = time.monotonic() - t0
        print(f'demo: bringup finished with exit code {rc} after {wall:.0f} s wall time')
        if not os.path.exists(bag):
            print('demo: no recording was written', file=sys.stderr)
            return 1
        rrc = subprocess.call(auv + ['report', bag, '-o', png, '--csv', csv, '--overwrite'],
                              env=env)
        print('\ndemo: wrote')
        for path in (bag, png, csv):
            if os.path.exists(path):
                print(f'  {path}  ({os.path.getsize(path) / 1e6:.1f} MB)')
        print('\nnext:')
        print(f'  auv bag info {bag}')
        print(f'  auv bag play {bag}            # replay it on a live graph')
        print(f'  auv report {bag} -o report.png')
        return rc or rrc
    finally:
        release_domain(domain)


if __name__ == '__main__':
    sys.exit(main())

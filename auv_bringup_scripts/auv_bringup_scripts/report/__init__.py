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
``auv report``: a run's plots and metrics from an MCAP file (the ROS recorder's or ``auv sim``'s).

* :mod:`.data` -- the bag (or an ``auv sim`` result) as a :class:`RunData` of time series on one
  time base (:func:`load_run`, :func:`run_from_sim`).
* :mod:`.tables` -- whole-run and per-step metrics (:func:`compute_metrics`,
  :func:`step_metrics`, from ``odom/ground_truth`` with :mod:`auv_adrc_controller.metrics`),
  their tables and CSV.
* :mod:`.figures` -- the figure (:func:`plot_report`, :func:`plot_runs`), one run or several
  overlaid.

The names below are this package's API (``from auv_bringup_scripts import report``).
"""
from auv_bringup_scripts.report.data import (disturbance_label, fin_limits, load_run, ReportError,
                                             run_from_sim, RunData, Series, vehicle_namespaces)
from auv_bringup_scripts.report.figures import plot_report, plot_runs, report_figure
from auv_bringup_scripts.report.tables import (compute_metrics, format_metrics,
                                               format_step_metrics, metrics_rows,
                                               multi_metrics_rows, run_labels, step_metrics,
                                               track_distance, write_csv, write_step_csv)

__all__ = ['disturbance_label', 'fin_limits', 'load_run', 'ReportError', 'run_from_sim',
           'RunData', 'Series', 'vehicle_namespaces', 'plot_report', 'plot_runs',
           'report_figure', 'compute_metrics', 'format_metrics', 'format_step_metrics',
           'metrics_rows', 'multi_metrics_rows', 'run_labels', 'step_metrics', 'track_distance',
           'write_csv', 'write_step_csv']

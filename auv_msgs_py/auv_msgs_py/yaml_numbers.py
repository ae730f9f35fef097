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
A YAML loader that reads ``1e9`` as a number, as ROS does.

PyYAML follows YAML 1.1, whose float pattern needs a dot: ``1e9``, ``1E-3`` and ``-2e+5`` are read
as *strings*, so a scenario's ``depth: 1e9`` failed with "expected a number, got '1e9'" although
rcl (``--ros-args -p x:=1e9``) and YAML 1.2 read a float. :class:`SafeLoader` adds the YAML 1.2
core-schema float forms (integers still resolve first, so ``10`` stays an int). Every project
file (system, mission, scenario, vehicle parameters) and every ``--set`` value goes through it.

:func:`read_text` and :func:`load_file` read those files and turn what can go wrong (missing,
unreadable, not UTF-8, not YAML) into one :class:`FileReadError` with the reason, so every file
kind says it in the same words and no user sees a traceback.
"""
import contextlib
import re

import yaml

__all__ = ['SafeLoader', 'safe_load', 'FileReadError', 'read_text', 'load_file']

#: YAML 1.2 core-schema floats without a dot (``1e9``, ``-2E+5``); the 1.1 forms stay resolved.
_FLOAT_12 = re.compile(r'^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$')


class SafeLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that also resolves ``1e9``-style scalars to floats."""


SafeLoader.add_implicit_resolver('tag:yaml.org,2002:float', _FLOAT_12, list('-+0123456789'))


def safe_load(stream):
    """``yaml.safe_load`` with :class:`SafeLoader`."""
    return yaml.load(stream, Loader=SafeLoader)  # noqa: S506 - a SafeLoader subclass


class FileReadError(ValueError):
    """
    A project file that cannot be read as UTF-8 text or YAML: ``path: reason``.

    ``reason`` is the OS's (``No such file or directory``, ``Is a directory``), ``not a UTF-8
    text file (<codec reason> at byte N)`` or ``not valid YAML (<parser message>)``.
    """

    def __init__(self, path, reason):
        super().__init__(f'{path}: {reason}')
        self.path, self.reason = path, reason


@contextlib.contextmanager
def _reasons(path, what):
    try:
        yield
    except OSError as exc:  # missing / unreadable file: a reason, not a traceback
        raise FileReadError(path, f'cannot read the {what}: {exc.strerror}' if what
                            else exc.strerror) from None
    except UnicodeDecodeError as exc:
        raise FileReadError(path, f'not a UTF-8 text file ({exc.reason} at byte '
                                  f'{exc.start})') from None
    except yaml.YAMLError as exc:
        raise FileReadError(path, f'not valid YAML ({exc})') from None


def read_text(path, what=None):
    """
    Read the UTF-8 file ``path``: its text, else :class:`FileReadError`.

    An OS reason is prefixed with ``cannot read the <what>:`` when ``what`` names the file kind.
    """
    with _reasons(path, what), open(path, encoding='utf-8') as f:
        return f.read()


def load_file(path):
    """
    Load the YAML document of the UTF-8 file ``path`` (:func:`safe_load`).

    Raises :class:`FileReadError` with the reason when the file cannot be read or parsed.
    """
    with _reasons(path, None), open(path, encoding='utf-8') as f:
        return safe_load(f)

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
YAML files whose every mapping and sequence remembers its line, and a checker that collects
``file:line: key: message`` problems: the one way the project's own files (system, mission, ROS
parameter files) are read and validated, so every problem names its line.

:func:`load_yaml_with_lines` parses with :class:`auv_msgs_py.yaml_numbers.SafeLoader` (``1e9``
is a number, as ROS reads it); duplicate keys are errors. :class:`Checker` collects the
problems of one file and raises them together as ``error`` (a :class:`FileProblems` subclass
per file kind: ``SystemFileError``, ``MissionError``, ``ParameterFileError``).
"""
import math

from auv_bringup_scripts.argtypes import did_you_mean
from auv_msgs_py.yaml_numbers import SafeLoader

import yaml

__all__ = ['FileProblems', 'LineMap', 'LineSeq', 'load_yaml_with_lines', 'Checker']


class LineMap(dict):
    """A YAML mapping that remembers its own line and each key's line (1-based)."""

    line = 0
    key_lines = None


class LineSeq(list):
    """A YAML sequence that remembers its own line and each item's line (1-based)."""

    line = 0
    item_lines = None


class _LineLoader(SafeLoader):
    """SafeLoader whose mappings and sequences carry line numbers; duplicate keys are errors."""

    def construct_mapping(self, node, deep=False):
        self.flatten_mapping(node)
        out = LineMap()
        out.line = node.start_mark.line + 1
        out.key_lines = {}
        for key_node, value_node in node.value:
            key = self.construct_object(key_node, deep=True)
            if key in out:
                raise yaml.constructor.ConstructorError(
                    None, None, f'duplicate key {key!r} (first on line {out.key_lines[key]})',
                    key_node.start_mark)
            out[key] = self.construct_object(value_node, deep=True)
            out.key_lines[key] = key_node.start_mark.line + 1
        return out

    def construct_sequence(self, node, deep=False):
        out = LineSeq(self.construct_object(child, deep=True) for child in node.value)
        out.line = node.start_mark.line + 1
        out.item_lines = [child.start_mark.line + 1 for child in node.value]
        return out


_LineLoader.add_constructor('tag:yaml.org,2002:map', _LineLoader.construct_mapping)
_LineLoader.add_constructor('tag:yaml.org,2002:seq', _LineLoader.construct_sequence)


class FileProblems(ValueError):
    """A file is invalid; ``errors`` holds ``(line, key, message)`` triples (line 0: none)."""

    def __init__(self, source, errors):
        self.source = source
        self.errors = sorted(errors, key=lambda e: e[0])

        def where(line):
            return f'{source}:{line}' if line else source
        text = '\n'.join(f'{where(line)}: {key}: {msg}' if key else f'{where(line)}: {msg}'
                         for line, key, msg in self.errors)
        super().__init__(text)


def load_yaml_with_lines(text, source='<string>', error=FileProblems):
    """Parse YAML text; mappings/sequences remember their lines. Syntax errors raise ``error``."""
    try:
        return yaml.load(text, Loader=_LineLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        line = mark.line + 1 if mark is not None else 0
        raise error(source, [(line, '', f'invalid YAML: {e.problem or e}')]) from None
    except yaml.YAMLError as e:
        raise error(source, [(0, '', f'invalid YAML: {e}')]) from None


class Checker:
    """Collects validation errors of one file, each with its line and dotted key."""

    def __init__(self, source, error=FileProblems):
        self.source, self.error, self.errors = source, error, []

    def fail(self, line, key, msg):
        self.errors.append((line, key, msg))

    def raise_if_any(self):
        if self.errors:
            raise self.error(self.source, self.errors)

    @staticmethod
    def line_of(mapping, key, default=0):
        lines = getattr(mapping, 'key_lines', None) or {}
        return lines.get(key, getattr(mapping, 'line', default))

    def unknown_keys(self, mapping, allowed, prefix):
        for key in mapping:
            if key not in allowed:
                self.fail(self.line_of(mapping, key), f'{prefix}{key}',
                          f'unknown key{did_you_mean(key, allowed)}; allowed: '
                          f'{", ".join(sorted(allowed))}')

    def number(self, mapping, key, prefix, lo=None, hi=None, integer=False, default=None):
        if key not in mapping:
            return default
        v = mapping[key]
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
        if integer:
            ok = ok and isinstance(v, int)
        if ok and lo is not None and v < lo:
            ok = False
        if ok and hi is not None and v > hi:
            ok = False
        if not ok:
            what = 'an integer' if integer else 'a finite number'
            bounds = ''
            if lo is not None:
                bounds += f' >= {lo}'
            if hi is not None:
                bounds += f' <= {hi}'
            self.fail(self.line_of(mapping, key), prefix + key,
                      f'must be {what}{bounds}, got {v!r}')
            return default
        return float(v) if not integer else int(v)

    def boolean(self, mapping, key, prefix, default=None):
        if key not in mapping:
            return default
        v = mapping[key]
        if not isinstance(v, bool):
            self.fail(self.line_of(mapping, key), prefix + key,
                      f'must be true or false, got {v!r}')
            return default
        return v

    def string(self, mapping, key, prefix, default=None, pattern=None, choices=None):
        if key not in mapping:
            return default
        v = mapping[key]
        if not isinstance(v, str) or (pattern is not None and not pattern.match(v)) or (
                choices is not None and v not in choices):
            hint = f'one of {", ".join(choices)}' if choices else 'a valid name'
            self.fail(self.line_of(mapping, key), prefix + key,
                      f'must be {hint if (choices or pattern) else "a string"}, got {v!r}')
            return default
        return v

    def mapping(self, mapping, key, prefix, default=None):
        if key not in mapping:
            return default
        v = mapping[key]
        if v is None:
            return LineMap()
        if not isinstance(v, dict):
            self.fail(self.line_of(mapping, key), prefix + key, f'must be a mapping, got {v!r}')
            return default
        return v

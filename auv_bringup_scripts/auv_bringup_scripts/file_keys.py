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
The keys of the project's YAML files as data: a :class:`Key` row per key, a table per section.

The system file (:mod:`auv_bringup_scripts.launch.system_file`) and the scenario file
(:mod:`auv_bringup_scripts.sim.scenario`) each describe their sections as tables of these rows:
name, kind, default, unit, range and description. The same row validates a key of a simple kind
(:meth:`Key.read`, the problem going to a :class:`~auv_bringup_scripts.yaml_lines.Checker` with
the file's line) and renders it in the file's reference (:func:`markdown_table`), so the
reference in ``docs/`` cannot drift from what the code accepts.
"""
from dataclasses import dataclass, replace
import re

from auv_msgs_py.param_table import unit_of

__all__ = ['Key', 'SIMPLE_KINDS', 'TABLE_DEFAULT', 'names', 'key', 'read_simple', 'defaults',
           'markdown_table', 'reference', 'parameter_key']

SIMPLE_KINDS = ('bool', 'number', 'integer', 'string')
TABLE_DEFAULT = object()  #: :meth:`Key.read`: fall back on the table's default


@dataclass(frozen=True)
class Key:
    """One key of a section of a project file (system, scenario, mission)."""

    name: str
    kind: str            #: bool, number, integer, string, or list / mapping / section (own code)
    default: object      #: None: no default (absent means "not given")
    description: str
    unit: str = ''
    low: object = None   #: inclusive bounds of a number or integer
    high: object = None
    choices: tuple = ()  #: the values a string may take
    pattern: object = None  #: a compiled regex a string must match

    def read(self, ck, mapping, prefix, default=TABLE_DEFAULT):
        """
        This key's value in ``mapping`` (validated; a problem goes to ``ck`` with the key's
        line and ``prefix + name``), or ``default`` when absent or refused (by default the
        table's).
        """
        if default is TABLE_DEFAULT:
            default = self.default
        if self.kind == 'bool':
            return ck.boolean(mapping, self.name, prefix, default)
        if self.kind in ('number', 'integer'):
            return ck.number(mapping, self.name, prefix, lo=self.low, hi=self.high,
                             integer=self.kind == 'integer', default=default)
        if self.kind == 'string':
            return ck.string(mapping, self.name, prefix, default, pattern=self.pattern,
                             choices=self.choices or None)
        raise TypeError(f'{self.name}: a {self.kind} key is read by its own code')

    def value_text(self):
        """The default as the file would spell it (empty when there is none)."""
        if self.default is None:
            return ''
        if isinstance(self.default, bool):
            return 'true' if self.default else 'false'
        if isinstance(self.default, str):
            return repr(self.default) if self.default == '' else self.default
        return str(self.default)

    def allowed_text(self):
        """The kind and the range or choices, as the reference states them."""
        if self.choices:
            return ' \\| '.join(self.choices)
        if self.kind in ('number', 'integer'):
            fmt = '{:d}' if self.kind == 'integer' else '{:g}'
            lo = '' if self.low is None else f'>= {fmt.format(self.low)}'
            hi = '' if self.high is None else f'<= {fmt.format(self.high)}'
            bounds = ', '.join(b for b in (lo, hi) if b)
            return f'{self.kind}{f" {bounds}" if bounds else ""}'
        return self.kind


def names(keys):
    """The set of key names of a table (what the section allows)."""
    return {key.name for key in keys}


def key(keys, name):
    """The row ``name`` of table ``keys``."""
    return next(k for k in keys if k.name == name)


def defaults(keys):
    """``{name: default}`` of the rows of ``keys`` that have a default."""
    return {k.name: k.default for k in keys if k.default is not None}


def read_simple(keys, ck, mapping, prefix):
    """
    Validated ``{name: value}`` of the simple-kind keys of table ``keys`` that ``mapping``
    gives (absent or refused keys are left out; each refusal goes to ``ck``).
    """
    return {key.name: value for key in keys if key.kind in SIMPLE_KINDS and key.name in mapping
            for value in [key.read(ck, mapping, prefix, None)] if value is not None}


def markdown_table(keys):
    """The rows of ``keys`` as the lines of a Markdown table: key, kind, default, unit, meaning."""
    out = ['| key | kind | default | unit | meaning |', '|---|---|---|---|---|']
    for row in keys:
        default = row.value_text()
        out.append(f'| `{row.name}` | {row.allowed_text()} | '
                   f'{f"`{default}`" if default else ""} | {row.unit} | {row.description} |')
    return out


def reference(title, intro, sections):
    """
    A file's reference as Markdown (``docs/<file>_file.md``): ``# title``, the ``intro``
    paragraph, then one table per ``(section, keys)`` of ``sections``.
    """
    out = [f'# {title}', '', intro, '']
    for section, keys in sections:
        out += [f'## {section}', '', *markdown_table(keys), '']
    return '\n'.join(out)


def parameter_key(row, **change):
    """
    The :class:`Key` of a node's parameter-table row ``(name, default, description, low, high,
    read_only)`` (e.g. :data:`auv_model.parameters.PLANT_PARAMETERS`): its range, its unit (the
    description's ``[unit]``) and its meaning, so a file key that *is* that parameter cannot
    drift from it; ``change`` replaces fields (``name``, ``default``, ...).
    """
    name, default, description, low, high = row[:5]
    kind = 'bool' if isinstance(default, bool) else 'integer' if isinstance(default, int) else \
        'number' if isinstance(default, float) else 'string'
    text = re.sub(r' \[[^\]]+\]', '', description, count=1)
    unit = unit_of(description).strip().split(',')[0]   # '[m, positive down]' -> m
    return replace(Key(name, kind, default, text, unit, low, high), **change)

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
MCAP schemas of ROS message types, as rosbag2 writes them (Section 1a of
``shared/reference/mcap_ros2_conventions.md``), and their REP-2011 type hashes, both from the
interface files installed under ``share/<pkg>/msg/`` (``AMENT_PREFIX_PATH``, then the venv).
"""
import json
import os
import re
import sys

__all__ = ['message_definition', 'type_hash']


SEPARATOR = '=' * 80 + '\n'
_PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
               'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}
_TYPE_RE = re.compile(r'^([A-Za-z0-9_]+)/(?:msg/|srv/)?([A-Za-z0-9_]+)$')
_DEP_RE = re.compile(r'(?:^|\n)\s*([A-Za-z0-9_/]+)(?:\[[^\]]*\])?\s+')
_IDL_INCLUDE_RE = re.compile(r'#include\s+"([A-Za-z0-9_]+)/msg/([A-Za-z0-9_]+)\.idl"')


def _prefixes():
    seen = []
    for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) + [sys.prefix]:
        if p and p not in seen:
            seen.append(p)
    return seen


def _interface_file(pkg, sub, name, ext):
    for prefix in _prefixes():
        path = os.path.join(prefix, 'share', pkg, sub, f'{name}.{ext}')
        if os.path.isfile(path):
            return path
    return None


def _read(path):
    with open(path, encoding='utf-8') as f:
        return f.read()


def _msg_deps(text, pkg):
    deps = set()
    for m in _DEP_RE.finditer(text):
        word = m.group(1)
        if word in _PRIMITIVES:
            continue
        deps.add(word if '/' in word else f'{pkg}/{word}')
    return sorted(deps)


def _msg_full_text(pkg, name):
    root = _interface_file(pkg, 'msg', name, 'msg')
    if root is None:
        return None
    seen = set()
    out = [_read(root)]

    def expand(text, cur_pkg):
        for dep in _msg_deps(text, cur_pkg):
            if dep in seen:
                continue
            seen.add(dep)
            m = _TYPE_RE.match(dep)
            path = _interface_file(m.group(1), 'msg', m.group(2), 'msg') if m else None
            if path is None:
                raise LookupError(dep)
            dep_text = _read(path)
            out.append('\n' + SEPARATOR + f'MSG: {dep}\n' + dep_text)
            expand(dep_text, m.group(1))

    expand(out[0], pkg)
    return ''.join(out)


def _idl_full_text(pkg, name):
    root = _interface_file(pkg, 'msg', name, 'idl')
    if root is None:
        return None
    seen = {(pkg, name)}
    out = []

    def emit(p, n, path):
        text = _read(path)
        out.append(SEPARATOR + f'IDL: {p}/msg/{n}\n' + text)
        for dp, dn in sorted(set(_IDL_INCLUDE_RE.findall(text))):
            if (dp, dn) in seen:
                continue
            seen.add((dp, dn))
            dpath = _interface_file(dp, 'msg', dn, 'idl')
            if dpath is None:
                raise LookupError(f'{dp}/msg/{dn}')
            emit(dp, dn, dpath)

    emit(pkg, name, root)
    return ''.join(out)


_DEF_CACHE = {}


def message_definition(type_name):
    """
    ``(encoding, data)`` of the MCAP schema of ``type_name`` (``pkg/msg/Type``), as rosbag2.

    ``ros2msg`` with the concatenated .msg texts; ``ros2idl`` if a .msg is missing; ``("", b"")``
    if the type is not installed (rosbags and rosbag2 accept that; never ``unknown``).
    """
    if type_name in _DEF_CACHE:
        return _DEF_CACHE[type_name]
    result = ('', b'')
    m = _TYPE_RE.match(type_name)
    if m:
        pkg, name = m.groups()
        try:
            text = _msg_full_text(pkg, name)
            if text is not None:
                result = ('ros2msg', text.encode())
        except LookupError:
            text = None
        if text is None:
            try:
                idl = _idl_full_text(pkg, name)
                if idl is not None:
                    result = ('ros2idl', idl.encode())
            except LookupError:
                pass
    _DEF_CACHE[type_name] = result
    return result


def type_hash(type_name):
    """The REP-2011 ``RIHS01_...`` hash of an installed type (``share/<pkg>/msg/<T>.json``)."""
    m = _TYPE_RE.match(type_name)
    if not m:
        return ''
    path = _interface_file(m.group(1), 'msg', m.group(2), 'json')
    if path is None:
        return ''
    try:
        with open(path, encoding='utf-8') as f:
            hashes = json.load(f).get('type_hashes', [])
        full = type_name if '/msg/' in type_name else f'{m.group(1)}/msg/{m.group(2)}'
        for h in hashes:
            if h.get('type_name') == full:
                return h.get('hash_string', '')
        return hashes[0].get('hash_string', '') if hashes else ''
    except (OSError, ValueError, AttributeError, IndexError):
        return ''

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
Where installed ROS packages keep their executables and shared files (no rclpy).

``ros2 run`` looks executables up in the ament index: a package is installed under a prefix of
``AMENT_PREFIX_PATH`` when ``<prefix>/share/ament_index/resource_index/packages/<pkg>`` exists
(the first prefix that has it wins), and its executables are the files in ``<prefix>/lib/<pkg>/``
(ament_cmake's resource index, ``ament_index_python.get_package_prefix``). A colcon install of
these ament_python packages is laid out that way. In the project's venv the packages are
pip-installed, often editable, so the lookup falls back to the packaging metadata:

* executables: first the ament index (AMENT_PREFIX_PATH, then the venv prefix, which the ROS
  wheels make an ament prefix), then the ``console_scripts`` entry points of the package's
  distribution -- the same ones ``setup.py`` declares and colcon installs into ``lib/<pkg>``; a
  script of that name in the Python bin folder is used only if that distribution installed it;
* the share directory is, in order, the source tree of an editable install (``<pkg>/package.xml``
  next to the Python package), ``sys.prefix/share/<pkg>`` (a regular ``pip install`` of the
  ``data_files``), then the ament index.
"""
import importlib.metadata
import importlib.util
import os
import sys

__all__ = ['PackageNotFound', 'ExecutableNotFound', 'ros_packages', 'executables',
           'find_executable', 'share_dir', 'output_problem', 'ament_prefixes', 'ament_packages']


class PackageNotFound(LookupError):
    """No installed package of that name; ``available`` lists the ones that exist."""

    def __init__(self, package, available):
        self.package, self.available = package, sorted(available)
        super().__init__(f'package {package!r} not found; installed ROS packages with '
                         'executables: '
                         + (', '.join(self.available) or '(none)'))


class ExecutableNotFound(LookupError):
    """The package has no executable of that name; ``available`` lists its executables."""

    def __init__(self, package, executable, available):
        self.package, self.executable, self.available = package, executable, sorted(available)
        super().__init__(f'package {package!r} has no executable {executable!r}; it has: '
                         + (', '.join(self.available) or '(none)'))


def _norm(name):
    return name.lower().replace('-', '_').replace('.', '_')


def _distributions():
    seen = {}
    for dist in importlib.metadata.distributions():
        name = dist.metadata['Name']
        if name and _norm(name) not in seen:
            seen[_norm(name)] = dist
    return seen


def _console_scripts(dist):
    return {ep.name: ep for ep in dist.entry_points if ep.group == 'console_scripts'}


def ament_prefixes():
    """The ament prefixes searched, in order: ``AMENT_PREFIX_PATH``, then ``sys.prefix``."""
    out = []
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) + [sys.prefix]:
        if prefix and os.path.abspath(prefix) not in out:
            out.append(os.path.abspath(prefix))
    return out


def ament_packages():
    """
    ``{package: prefix}`` of every package registered in the ament index (first prefix wins).

    Read here rather than with ``ament_index_python.get_packages_with_prefixes``, which raises
    when ``AMENT_PREFIX_PATH`` is unset (the plain venv) and never searches the venv prefix.
    """
    out = {}
    for prefix in ament_prefixes():
        marker_dir = os.path.join(prefix, 'share', 'ament_index', 'resource_index', 'packages')
        try:
            names = os.listdir(marker_dir)
        except OSError:
            continue
        for name in names:
            out.setdefault(name, prefix)
    return out


def _ament_executables(package, prefix):
    """``{name: path}`` of the executable files in ``<prefix>/lib/<package>/`` (as ros2 run)."""
    directory = os.path.join(prefix, 'lib', package)
    try:
        names = os.listdir(directory)
    except OSError:
        return {}
    out = {}
    for name in names:
        path = os.path.join(directory, name)
        if os.path.isfile(path) and os.access(path, os.X_OK):
            out[name] = path
    return out


def _is_ros_package(name):
    """A ROS package ships a package.xml (source tree) or an ament index marker (installed)."""
    return name in ament_packages() or _source_share(name) is not None


def _source_share(package):
    """``<repo>/<pkg>`` of an editable install: the folder with package.xml next to the module."""
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        return None
    if spec is None:
        return None
    locations = list(spec.submodule_search_locations or [])
    if not locations and spec.origin:
        locations = [os.path.dirname(spec.origin)]
    for loc in locations:
        loc = os.path.abspath(loc)
        # the package folder's parent; or, when the repo root shadows the package as a namespace
        # package (cwd on sys.path), the folder itself
        for candidate in (os.path.dirname(loc), loc):
            if (os.path.isfile(os.path.join(candidate, 'package.xml'))
                    and os.path.basename(candidate) == package):
                return candidate
    return None


def ros_packages():
    """
    ``{package: [executable, ...]}`` of every installed ROS package that has executables:
    those of the ament index (``lib/<pkg>/``) and the console_scripts of pip-installed ones.
    """
    out = {}
    for package, prefix in ament_packages().items():
        exes = _ament_executables(package, prefix)
        if exes:
            out[package] = set(exes)
    for key, dist in _distributions().items():
        scripts = _console_scripts(dist)
        if scripts and _is_ros_package(key):
            out.setdefault(key, set()).update(scripts)
    return {package: sorted(exes) for package, exes in out.items()}


def executables(package):
    """The console_scripts entry points of ``package`` as ``{name: EntryPoint}``."""
    dist = _distributions().get(_norm(package))
    if dist is None:
        raise PackageNotFound(package, ros_packages())
    return _console_scripts(dist)


def _installed_script(dist, executable):
    """The script ``executable`` that ``dist`` itself installed (its RECORD), or None."""
    for f in dist.files or ():
        if f.name == executable and f.parent.name in ('bin', 'Scripts'):
            path = os.path.abspath(str(f.locate()))
            if os.path.isfile(path) and os.access(path, os.X_OK):
                return path
    return None


def find_executable(package, executable):
    """
    The argv prefix that starts ``executable`` of ``package``.

    Looked up as ``ros2 run`` does first: ``<prefix>/lib/<package>/<executable>`` of the ament
    index. Otherwise the package's ``console_scripts`` entry point: the script its distribution
    installed, else the suite's interpreter running the entry point (the same code) -- never an
    unrelated same-named program on PATH or in the bin folder. Raises :class:`PackageNotFound` /
    :class:`ExecutableNotFound`.
    """
    prefix = ament_packages().get(package)
    ament_exes = _ament_executables(package, prefix) if prefix else {}
    if executable in ament_exes:
        return [ament_exes[executable]]
    dist = _distributions().get(_norm(package))
    if dist is None:
        if prefix:
            raise ExecutableNotFound(package, executable, ament_exes)
        raise PackageNotFound(package, ros_packages())
    scripts = _console_scripts(dist)
    ep = scripts.get(executable)
    if ep is None:
        raise ExecutableNotFound(package, executable, set(scripts) | set(ament_exes))
    path = _installed_script(dist, executable)
    if path is not None:
        return [path]
    module, _, attr = ep.value.partition(':')
    attr = attr.strip() or 'main'
    code = (f'import sys; sys.argv[0] = {executable!r}; '
            f'from {module.strip()} import {attr.split(".")[0]} as _m; sys.exit(_m())')
    return [sys.executable, '-P', '-c', code]  # -P: the cwd must not shadow installed packages


def share_dir(package):
    """The directory holding ``package.xml`` and ``config/`` of ``package`` (else LookupError)."""
    src = _source_share(package)
    if src is not None:
        return src
    installed = os.path.join(sys.prefix, 'share', package)
    if os.path.isdir(installed):
        return installed
    try:
        from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
    except ImportError:  # pragma: no cover - ament_index_python is in the venv
        get_package_share_directory = None
    if get_package_share_directory is not None:
        try:
            return get_package_share_directory(package)
        except (PackageNotFoundError, LookupError, ValueError, OSError):
            pass
    raise LookupError(f'no share directory for package {package!r} (looked in the source tree, '
                      f'{installed} and the ament index)')


def output_problem(path, overwrite=False):
    """
    Why ``path`` cannot be written as a new output file, or None: checked before a run starts
    (``auv sim -o``/``--plot``, ``auv report``, ``auv bag repair``), so a long run never ends in
    an error about a file it could have refused at once.
    """
    if os.path.isdir(path):
        return f'{path}: is a directory'
    if os.path.lexists(path) and not overwrite:
        return f'{path}: file exists; pass --overwrite to replace it'
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        return f'{path}: directory {d!r} does not exist'
    if os.path.exists(path) and not os.access(path, os.W_OK):
        return f'{path}: not writable'
    # access() says yes to root even on a read-only mount or sysfs: create a file to be sure
    import tempfile
    try:
        fd, probe = tempfile.mkstemp(dir=d, prefix='.auv-write-test-')
    except OSError as exc:
        return f'{path}: directory {d!r} is not writable ({exc.strerror})'
    os.close(fd)
    os.unlink(probe)
    return None

"""What a `review` reads: the bags under its arguments, each bag's output name, and the digests
that decide whether a bag must be evaluated again.

Bags: rosbag2 directories (a folder with metadata.yaml, MCAP or SQLite3 storage), bare `.mcap`
and `.db3` files and ROS 1 `.bag` files, found below folders (hidden entries skipped, a
rosbag2 directory not searched further; symbolic links to folders not followed) and by glob
patterns (`**` does not follow links to folders either: a link loop cannot make it endless);
each bag once (by real path), in the order of the arguments, a folder's bags sorted by path. A
bag that is no regular file or directory (a FIFO, a device) is refused before anything runs.

Digests (SHA-256, hex): `content_hash` of a bag's bytes (every file of a rosbag2 directory,
with its relative name), `arm_digest` of the numbers of an Arm, and `inputs_hash` of everything
a bag's results depend on — its content, the arm, the topic, the vehicle topics and their
settings, the water current, the thresholds, the output columns and the package's version.
Equal `inputs_hash`: equal results.
"""
import dataclasses
import hashlib
import json
import os
from pathlib import Path

import numpy as np

from ..bag.source import check_input
from ..files.paths import absolute, exists, is_dir, is_file
from ..model.outputs import KEYS
from .errors import UsageError

BAG_SUFFIXES = ('.mcap', '.db3', '.bag')
ROSBAG2_METADATA = 'metadata.yaml'
GLOB_CHARACTERS = set('*?[')


def _is_rosbag2_directory(path):
    return is_file(Path(path, ROSBAG2_METADATA))


def _below(root, name):
    """root/name as os.walk spells the folders below its start: the folder as the user typed
    it ('./bags' stays './bags/x.mcap' in a refused bag's message; Path drops the './')."""
    return os.path.join(root, name)  # noqa: PTH118 (the user's spelling kept)


def _bags_below(folder):
    found = []
    for root, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith('.'))
        for d in list(dirs):
            if _is_rosbag2_directory(_below(root, d)):
                found.append(_below(root, d))
                dirs.remove(d)
        found += [_below(root, f) for f in files
                  if f.endswith(BAG_SUFFIXES) and not f.startswith('.')]
    return sorted(found)


def _glob(pattern):
    """The paths matching `pattern` (`**`: any depth), as `glob.glob(recursive=True)` gives
    them but without following symbolic links to directories at `**` (a link loop made
    glob.glob run for minutes): pathlib's glob from the pattern's literal part. Hidden entries
    match only a pattern part that starts with '.', as in glob."""
    parts = Path(pattern).parts
    literal = next(k for k, part in enumerate(parts) if GLOB_CHARACTERS & set(part))
    base = Path(*parts[:literal]) if literal else Path()
    rest = parts[literal:]
    shown_hidden = any(part.startswith('.') for part in rest)
    matches = []
    for match in base.glob(str(Path(*rest))):
        tail = match.relative_to(base).parts
        if shown_hidden or not any(part.startswith('.') for part in tail):
            matches.append(str(match))
    return sorted(matches)


def _expand(argument):
    if GLOB_CHARACTERS & set(argument):
        matches = _glob(argument)
        if not matches:
            raise UsageError(f'{argument}: matches no file or folder')
        return [bag for match in matches for bag in _expand_path(match)]
    if not exists(argument):
        raise UsageError(f'{argument}: no such file or directory')
    return _expand_path(argument)


def _expand_path(path):
    if is_dir(path) and not _is_rosbag2_directory(path):
        return _bags_below(path)
    return [path]       # a bag, or a file named on purpose: its reader says what is wrong


def find_bags(arguments):
    """The bags under `arguments` (paths, folders, glob patterns), each once, in order;
    UsageError for an argument that names nothing or when no bag is found, BagReadError for a
    bag that is no regular file or directory (`bag.source.check_input`)."""
    bags, seen = [], set()
    for argument in arguments:
        for bag in _expand(argument):
            check_input(bag)            # a FIFO or a device (/dev/zero) would block or not end
            real = os.path.realpath(bag)
            if real not in seen:
                seen.add(real)
                bags.append(str(absolute(bag)))
    if not bags:
        raise UsageError(f'no bag (rosbag2 folder, {", ".join(BAG_SUFFIXES)}) under '
                         f'{" ".join(arguments)}')
    return bags


def bag_stem(path):
    name = Path(os.path.normpath(path)).name
    for suffix in BAG_SUFFIXES:
        if name.endswith(suffix):
            return name[:-len(suffix)]
    return name


def output_names(bags):
    """{bag: output name} (DIR/<name>.parquet, .png): the bag's name without its suffix; where
    two bags of the run share that, their names with the suffix; where they share that too,
    with a digest of the bag's path appended."""
    def unique(candidates):
        return {bag: name for bag, name in candidates.items()
                if list(candidates.values()).count(name) == 1}
    names = unique({bag: bag_stem(bag) for bag in bags})
    rest = [bag for bag in bags if bag not in names]
    names.update(unique({bag: Path(os.path.normpath(bag)).name for bag in rest}))
    for bag in bags:
        if bag not in names:
            digest = hashlib.sha256(bag.encode()).hexdigest()[:8]
            names[bag] = f'{Path(os.path.normpath(bag)).name}-{digest}'
    return {bag: names[bag] for bag in bags}


def bag_files(path):
    """The files of a bag: itself, or every file below a rosbag2 directory (sorted)."""
    if not is_dir(path):
        return [path]
    return sorted(str(Path(root, f)) for root, _, files in os.walk(path) for f in files)


def bag_stat(path):
    """(total size in bytes, newest modification time in ns) of the bag's files: the quick
    test before its content is hashed again."""
    stats = [Path(f).stat() for f in bag_files(path)]
    return sum(s.st_size for s in stats), max((s.st_mtime_ns for s in stats), default=0)


def content_hash(path):
    """SHA-256 of the bag's bytes (a directory: each file's relative name and bytes)."""
    digest = hashlib.sha256()
    for name in bag_files(path):
        if is_dir(path):
            digest.update(os.path.relpath(name, path).encode() + b'\0')
        with Path(name).open('rb') as stream:
            digest.update(hashlib.file_digest(stream, 'sha256').digest())
    return digest.hexdigest()


def _feed(digest, value):
    if dataclasses.is_dataclass(value):
        digest.update(type(value).__name__.encode())
        for item in dataclasses.fields(value):
            if item.compare:
                digest.update(item.name.encode())
                _feed(digest, getattr(value, item.name))
    elif isinstance(value, np.ndarray):
        digest.update(f'{value.dtype}{value.shape}'.encode() + value.tobytes())
    elif isinstance(value, (tuple, list)):
        digest.update(f'[{len(value)}'.encode())
        for item in value:
            _feed(digest, item)
    else:
        digest.update(repr(value).encode() + b'\0')


def arm_digest(arm):
    """SHA-256 of every number and name of `arm` (not where it was read from): two arms with
    the same digest give the same results."""
    digest = hashlib.sha256()
    _feed(digest, arm)
    return digest.hexdigest()


def package_version():
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version('uwarm_manip')
    except PackageNotFoundError:        # a plain checkout on the path
        return 'source'


def inputs_hash(content, arm_hash, topic, current, thresholds, vehicle=None, plan_topic=None):
    """SHA-256 of what a bag's results depend on (see the module docstring); `vehicle`: the
    bag.vehicle.VehicleTopics in use, or None; `plan_topic`, when given, too."""
    vehicle_hash = None
    if vehicle is not None:
        digest = hashlib.sha256()
        _feed(digest, vehicle)
        vehicle_hash = digest.hexdigest()
    inputs = {'bag': content, 'arm': arm_hash, 'topic': topic, 'vehicle': vehicle_hash,
              'current': None if current is None else [float(v) for v in current],
              'thresholds': [[k, float(v)] for k, v in thresholds], 'columns': list(KEYS),
              'version': package_version()}
    if plan_topic is not None:
        inputs['plan_topic'] = plan_topic
    return hashlib.sha256(json.dumps(inputs, sort_keys=True).encode()).hexdigest()

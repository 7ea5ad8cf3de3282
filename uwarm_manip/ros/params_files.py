"""What a ROS user gives the node that it would otherwise ignore in silence: a misspelt parameter
(`rate_hzz: 100.0` in a params file, `-p rate_hzz:=100.0`) and a params file keyed for another
node (rcl applies only the entries whose key matches the node's fully qualified name).

Both are warnings, not errors, as in rclcpp's and rclpy's own habits (a shared params file may
hold other nodes' parameters), naming what is ignored and the nearest declared name.
"""
import difflib
import re
from pathlib import Path

import yaml

# parameters rclpy declares or reads itself
ROS_OWN_PREFIXES = ('qos_overrides.',)


def undeclared_overrides(node):
    """Names of the parameter overrides (params files and -p, for this node) that the node has
    not declared, sorted. rclpy keeps them in Node._parameter_overrides (no public accessor in
    rclpy 7.1)."""
    overrides = getattr(node, '_parameter_overrides', {}) or {}
    return sorted(name for name in overrides if not node.has_parameter(name)
                  and not name.startswith(ROS_OWN_PREFIXES))


def params_files(argv):
    """The --params-file paths of a command line's ROS arguments, in order."""
    paths, ros = [], False
    for index, arg in enumerate(argv):
        if arg == '--ros-args':
            ros = True
        elif arg == '--':
            ros = False
        elif ros and arg == '--params-file' and index + 1 < len(argv):
            paths.append(argv[index + 1])
    return paths


def key_matches(key, fully_qualified_name):
    """Whether params-file key `key` (a node name with rcl's wildcards: `*` one token, `**` any
    number of them) names the node `fully_qualified_name`."""
    key = key if key.startswith('/') else '/' + key
    pattern = ''
    for token in key.split('/')[1:]:
        pattern += {'**': '(?:/[^/]+)*', '*': '/[^/]+'}.get(token, '/' + re.escape(token))
    return re.fullmatch(pattern or '/', fully_qualified_name) is not None


def params_file_warnings(argv, fully_qualified_name):
    """One warning per --params-file of `argv` with no entry for the node
    `fully_qualified_name`, naming the file, its keys and the nearest of them."""
    out = []
    for path in params_files(argv):
        try:
            with Path(path).open(encoding='utf-8') as f:
                document = yaml.safe_load(f)
        except (OSError, yaml.YAMLError):
            continue                    # rcl has read it: its own errors are reported there
        if not isinstance(document, dict):
            continue
        keys = [str(k) for k, v in document.items()
                if isinstance(v, dict) and 'ros__parameters' in v]
        if not keys or any(key_matches(key, fully_qualified_name) for key in keys):
            continue
        near = difflib.get_close_matches(fully_qualified_name, keys, n=1, cutoff=0.0)
        out.append(f'--params-file {path}: no entry for this node {fully_qualified_name} (its '
                   f'keys: {", ".join(keys[:5])}): none of its parameters are used; key it '
                   f'{fully_qualified_name} or /** (nearest key: {near[0]})')
    return out

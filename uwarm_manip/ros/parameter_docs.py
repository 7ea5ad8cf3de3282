"""config/monitor.yaml and docs/node.md's parameter table, written from the declaration.

`python -m uwarm_manip.ros.parameter_docs` rewrites both from `parameter_table.PARAMETERS`
(test/test_parameter_docs.py fails when either differs from what this writes): a parameter's
type, default, unit, range and description live in one place only.
"""
import math
import sys
from pathlib import Path

from ..files.paths import absolute
from .parameter_table import FROM_ARM, PARAMETERS, PARTS, shown_default

# The URDF route's parameters come from the command line or a launch file (docs/urdf.md).
NOT_IN_FILE = ('robot_description', 'hydrodynamics_file', 'base_link', 'tip_link',
               'robot_description_source', 'joint_state_names', 'strict_description')
YAML_HEADER = """\
# Parameters of the online monitor node, written from their declaration
# (uwarm_manip/ros/parameter_table.py) by `python -m uwarm_manip.ros.parameter_docs`: edit
# that table, not this file's comments. docs/node.md describes each. Use:
#   manipulability_monitor --ros-args --params-file config/monitor.yaml
# Keyed /** so that it applies under any node name and namespace (-r __ns:=/rov,
# -r __node:=arm_monitor, a launch file's namespace); key a copy /rov/manipulability_monitor to
# give one node of several its own values. A key the node does not declare is warned about.
# The URDF route's parameters (robot_description, hydrodynamics_file, ...) are given on the
# command line or by a launch file (docs/urdf.md).
/**:
  ros__parameters:
"""
TABLE_START = '| parameter | type | default | unit | range or choices | part | |'
DOCS = 'docs/node.md'
CONFIG = 'config/monitor.yaml'


def _yaml_value(param):
    if param.default is FROM_ARM:
        return '[0.0, 0.0, 0.0]'
    value = param.default
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, str):
        return value if value else '""'
    if isinstance(value, tuple):
        return f'[{", ".join(map(str, value))}]'
    if isinstance(value, float) and math.isinf(value):
        return '-.inf' if value < 0 else '.inf'
    return repr(value)


def _comment(param):
    facts = [f'[{param.unit}]'] if param.unit else []
    if param.constraints():
        facts.append(param.constraints())
    if param.read_only:
        facts.append('read-only')
    text = param.description + (f' ({"; ".join(facts)})' if facts else '')
    if param.default is FROM_ARM:
        text += '; this file sets still water: remove the line for the arm description\'s'
    return text


def monitor_yaml():
    """The text of config/monitor.yaml: every parameter but NOT_IN_FILE at its default, each
    with its declaration as a comment."""
    import textwrap
    lines = [YAML_HEADER.rstrip('\n')]
    for param in PARAMETERS:
        if param.name in NOT_IN_FILE:
            continue
        lines += textwrap.wrap(_comment(param), width=92, initial_indent='    # ',
                               subsequent_indent='    # ', break_on_hyphens=False,
                               break_long_words=False)
        lines.append(f'    {param.name}: {_yaml_value(param)}')
    return '\n'.join(lines) + '\n'


def _cell(text):
    return str(text).replace('|', '\\|')


def node_md_table():
    """docs/node.md's parameter table (Markdown)."""
    rows = [TABLE_START, '| --- | --- | --- | --- | --- | --- | --- |']
    for p in PARAMETERS:
        rule = p.constraints() or ''
        default = shown_default(p)
        description = p.description + (' (read-only)' if p.read_only else '')
        rows.append(f'| `{p.name}` | {p.type} | `{_cell(default)}` | {_cell(p.unit)} | '
                    f'{_cell(rule)} | {p.part} | {_cell(description)} |')
    rows.append('')
    rows.append('Parts: ' + '; '.join(f'`{k}`: {v}' for k, v in PARTS.items()) + '.')
    return '\n'.join(rows) + '\n'


def replace_table(text):
    """`text` (docs/node.md) with its parameter table replaced by node_md_table()."""
    start = text.index(TABLE_START)
    end = text.index('\nParts: ', start)
    end = text.index('\n', end + 1) + 1
    return text[:start] + node_md_table() + text[end:]


def main(root=None):
    """Rewrite config/monitor.yaml and docs/node.md's table under `root` (the source tree)."""
    root = root or absolute(__file__).parents[2]
    Path(root, CONFIG).write_text(monitor_yaml(), encoding='utf-8')
    path = Path(root, DOCS)
    path.write_text(replace_table(path.read_text(encoding='utf-8')), encoding='utf-8')
    return 0


if __name__ == '__main__':
    sys.exit(main())

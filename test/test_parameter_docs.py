"""The parameters' declaration against what is written from it (issue 24, "Parameters declared
once"): config/monitor.yaml and docs/node.md's table are exactly what ros.parameter_docs writes
(run `python -m uwarm_manip.ros.parameter_docs` after a change of parameter_table), and,
read back by a YAML parser, the file holds every declared parameter at its declared default.
"""
import math
import os

import yaml

from uwarm_manip.ros.parameter_docs import CONFIG, DOCS, NOT_IN_FILE, monitor_yaml, node_md_table
from uwarm_manip.ros.parameter_table import BY_NAME, FROM_ARM, PARAMETERS

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HINT = 'run: python -m uwarm_manip.ros.parameter_docs'


def read(path):
    with open(os.path.join(ROOT, path), encoding='utf-8') as f:
        return f.read()


def test_monitor_yaml_is_written_from_the_declaration():
    assert read(CONFIG) == monitor_yaml(), HINT


def test_node_md_table_is_written_from_the_declaration():
    assert node_md_table() in read(DOCS), HINT


def test_monitor_yaml_read_back_holds_every_parameter_at_its_default():
    values = yaml.safe_load(read(CONFIG))['/**']['ros__parameters']
    assert list(values) == [p.name for p in PARAMETERS if p.name not in NOT_IN_FILE]
    for name, value in values.items():
        param = BY_NAME[name]
        checked = param.check(value)
        if param.default is FROM_ARM:
            assert checked == (0.0, 0.0, 0.0)
        elif isinstance(param.default, float) and math.isinf(param.default):
            assert checked == param.default, name
        else:
            assert checked == param.check(param.default_value()), name


def test_every_table_row_names_type_default_unit_and_range():
    table = node_md_table()
    for param in PARAMETERS:
        row = next(line for line in table.splitlines() if line.startswith(f'| `{param.name}` |'))
        cells = [c.strip() for c in row.split(' | ')]
        assert cells[1] == param.type and cells[5] == param.part, row
        assert cells[3] == param.unit.replace('|', '\\|'), row
        assert cells[4] == param.constraints().replace('|', '\\|'), row

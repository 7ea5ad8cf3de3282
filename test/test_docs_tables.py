"""The output tables in docs/ are the compiled core's table of outputs.

Every table marked '<!-- outputs:WHICH -->' in docs/*.md must be what `scripts/output_tables.py`
writes from the schema, the pages must have them (node.md: topics and diagnostics, bags.md: the
CSV columns, model.md: the buffer's fields), and each table, read back with '<medium>' expanded
to every medium, must name exactly what the code publishes, writes or computes: the node's
Float64 topics (`output_topics`), the CSV header of `replay --csv`, the keys of a diagnostics
message, the fields of an evaluation's buffer.
"""
import glob
import os
import re

import oracles
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus

from uwarm_manip import evaluate, load_arm
from uwarm_manip.bag.pipeline import csv_header
from uwarm_manip.model.outputs import MEDIA, docs_marks, render_docs
from uwarm_manip.ros.messages import MonitorStatus, diagnostics_message
from uwarm_manip.ros.topics import FLOAT64, OutputConfig, output_topics

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAGES = sorted(glob.glob(os.path.join(ROOT, 'docs', '*.md')))
EXPECTED = {'node.md': ['topics', 'diagnostics'], 'bags.md': ['columns'], 'model.md': ['fields']}


def _page(name):
    with open(os.path.join(ROOT, 'docs', name), encoding='utf-8') as handle:
        return handle.read()


@pytest.mark.parametrize('path', PAGES, ids=os.path.basename)
def test_every_marked_table_is_the_schema_s(path):
    with open(path, encoding='utf-8') as handle:
        text = handle.read()
    assert render_docs(text) == text, (f'{os.path.basename(path)}: an output table differs from '
                                       f'the schema; run scripts/output_tables.py')


def test_the_pages_have_their_tables():
    for name, marks in EXPECTED.items():
        assert docs_marks(_page(name)) == marks, name


def _names(name, which):
    """The first column of table `which` in page `name`, '<medium>' expanded, '~/' dropped."""
    block = re.search(rf'<!-- outputs:{which} -->\n(.*?)<!-- /outputs -->', _page(name), re.S)
    names = []
    for line in block.group(1).splitlines()[2:]:
        key = line.split('|')[1].strip().strip('`').removeprefix('~/')
        names += [key.replace('<medium>', m) for m in MEDIA] if '<medium>' in key else [key]
    return names


@pytest.fixture(scope='module')
def arm():
    return load_arm(oracles.arm_path('paper_2link.yaml'))


def _published(arm):
    config = OutputConfig.for_arm(arm)
    return {topic.removeprefix(config.prefix + '/') for topic, kind
            in output_topics(config).items() if kind == FLOAT64}


def test_the_topics_table_names_the_node_s_float64_topics(arm):
    """The table names every topic of a task with linear and angular rows; a translational
    task publishes all but the angular figures (docs/model.md section 8)."""
    pose = load_arm(oracles.arm_path('rov_arm_6dof_pose.yaml'))
    assert sorted(_names('node.md', 'topics')) == sorted(_published(pose))
    angular = {name for name in _names('node.md', 'topics') if '_angular_' in name}
    assert len(angular) == 4
    assert sorted(_published(arm)) == sorted(set(_names('node.md', 'topics')) - angular)


def test_the_columns_table_names_the_csv_columns(arm):
    header = csv_header(arm.joint_names)
    measures = header[1 + 2 * arm.dof:]
    assert sorted(_names('bags.md', 'columns')) == sorted(measures)


def test_the_diagnostics_table_names_the_diagnostics_keys(arm):
    config = OutputConfig.for_arm(arm)
    result = evaluate(arm, [0.3, 1.1], [0.7, -0.4])
    _, message = diagnostics_message(result, Time(sec=1, nanosec=2), config, MonitorStatus(),
                                     DiagnosticStatus.OK, 'ok')
    keys = [kv.key for kv in message.status[0].values]
    evaluation_keys = keys[keys.index('joint_names') + 1:keys.index('received')]
    assert sorted(_names('node.md', 'diagnostics')) == sorted(evaluation_keys)


def test_the_fields_table_names_the_evaluation_s_fields(arm):
    result = evaluate(arm, [0.3, 1.1], [0.7, -0.4])
    assert sorted(_names('model.md', 'fields')) == sorted(result.fields)

"""package.xml against ros/rosdistro: every key it names resolves for rosdep (a rosdep rule, or
a ROS package Jazzy releases), checked against the vendored excerpt test/data/rosdistro_keys.yaml
(rosdistro at the commit its header names; scripts/rosdistro_keys.py rewrites it). The PyPI
packages without a key are in requirements-ros.txt, pinned as requirements.txt pins them."""
import os
import re
import xml.etree.ElementTree as ET

import pytest
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXCERPT = os.path.join(ROOT, 'test', 'data', 'rosdistro_keys.yaml')


def depends(kind=None):
    root = ET.parse(os.path.join(ROOT, 'package.xml')).getroot()
    return [e.text.strip() for e in root
            if e.tag.endswith('depend') and (kind is None or e.tag == kind)]


def pins(name):
    """{package (lower case): version} of a requirements file."""
    found = {}
    with open(os.path.join(ROOT, name), encoding='utf-8') as stream:
        for line in stream:
            match = re.match(r'([A-Za-z0-9_.\-]+)(?:\[[^\]]*\])?==(\S+)', line)
            if match:
                found[match.group(1).lower()] = match.group(2)
    return found


@pytest.fixture(scope='module')
def rosdistro():
    with open(EXCERPT, encoding='utf-8') as stream:
        return yaml.safe_load(stream)


def test_every_key_is_a_rosdep_rule_or_a_jazzy_package(rosdistro):
    known = set(rosdistro['rosdep']) | set(rosdistro['jazzy'])
    unknown = sorted(set(depends()) - known)
    assert not unknown, f'package.xml: not rosdep keys in rosdistro: {unknown}'


def test_the_excerpt_holds_exactly_the_keys_of_package_xml(rosdistro):
    # a key removed from package.xml leaves the excerpt stale: rerun scripts/rosdistro_keys.py
    assert set(rosdistro['rosdep']) | set(rosdistro['jazzy']) == set(depends())
    assert not set(rosdistro['rosdep']) & set(rosdistro['jazzy'])


def test_no_key_is_declared_twice_for_one_role():
    for kind in ('build_depend', 'exec_depend', 'test_depend', 'depend'):
        keys = depends(kind)
        assert len(keys) == len(set(keys)), f'{kind}: duplicates in package.xml'


def test_the_compiled_core_declares_its_build_dependencies(rosdistro):
    assert {'pybind11-dev', 'eigen', 'fmt'} <= set(depends('build_depend'))
    # the Debian packages setup.py's and build_info.py's messages name
    assert rosdistro['rosdep']['eigen']['ubuntu'] == ['libeigen3-dev']
    assert rosdistro['rosdep']['pybind11-dev']['ubuntu'] == ['pybind11-dev']
    assert rosdistro['rosdep']['fmt']['ubuntu'] == ['libfmt-dev']


def test_pip_keys_install_the_packages_requirements_pins(rosdistro):
    runtime = pins('requirements.txt')
    for key, package in (('python3-rosbags-pip', 'rosbags'), ('mcap-ros2-support', 'mcap')):
        assert key in depends('exec_depend')
        assert package in runtime
    assert rosdistro['rosdep']['python3-rosbags-pip']['ubuntu'] == {
        'pip': {'packages': ['rosbags']}}
    # mcap-ros2-support (pip) depends on the mcap library itself
    assert rosdistro['rosdep']['mcap-ros2-support']['ubuntu'] == {
        'pip': {'packages': ['mcap-ros2-support']}}


def test_the_packages_without_a_key_are_pinned_in_requirements_ros_as_in_the_venv():
    ros = pins('requirements-ros.txt')
    venv = {**pins('requirements.txt'), **pins('requirements-test.txt')}
    assert set(ros) == {'dask', 'distributed', 'pyarrow', 'mpmath', 'pybind11', 'ruamel.yaml.clib'}
    venv.update(pins('requirements-build.txt'))
    for package, version in ros.items():
        assert venv.get(package) == version, package

"""Write test/data/rosdistro_keys.yaml: what ros/rosdistro says about every key package.xml
names, so that test/test_package_xml.py checks them without the network.

    git clone https://github.com/ros/rosdistro /tmp/rosdistro
    python3 scripts/rosdistro_keys.py /tmp/rosdistro

For each <*depend> key: its rule in rosdep/base.yaml or rosdep/python.yaml (the Debian and
Ubuntu lines), or the jazzy/distribution.yaml repository that releases the ROS package of that
name; keys found in neither are left out, and the test names them.
"""
import argparse
import os
import subprocess
import xml.etree.ElementTree as ET

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, 'test', 'data', 'rosdistro_keys.yaml')
ROSDEP_FILES = ('rosdep/base.yaml', 'rosdep/python.yaml')
DISTRIBUTION = 'jazzy/distribution.yaml'
HEADER = """\
# An excerpt of ros/rosdistro (https://github.com/ros/rosdistro), commit {commit}
# ({date}), written by scripts/rosdistro_keys.py: the keys uwarm_manip's package.xml names.
# rosdep: key -> the rosdep file and its debian / ubuntu rules; jazzy: ROS package -> the
# jazzy/distribution.yaml repository that releases it.
#
# rosdistro's licence (its LICENSE file):
{licence}
"""


def depend_keys(package_xml):
    """Every key of the <*depend> elements of `package_xml`, sorted."""
    root = ET.parse(package_xml).getroot()
    return sorted({e.text.strip() for e in root if e.tag.endswith('depend') and e.text})


def jazzy_packages(rosdistro):
    """{ROS package: repository} of jazzy/distribution.yaml's releases."""
    with open(os.path.join(rosdistro, DISTRIBUTION), encoding='utf-8') as stream:
        repositories = yaml.safe_load(stream)['repositories']
    packages = {}
    for name, repository in repositories.items():
        release = repository.get('release')
        if release:
            for package in release.get('packages', [name]):
                packages[package] = name
    return packages


def excerpt(rosdistro, keys):
    rosdep = {}
    for relative in ROSDEP_FILES:
        with open(os.path.join(rosdistro, relative), encoding='utf-8') as stream:
            rules = yaml.safe_load(stream)
        for key in keys:
            if key in rules:
                rosdep[key] = {'file': relative, **{os: rules[key][os] for os in
                                                     ('debian', 'ubuntu') if os in rules[key]}}
    released = jazzy_packages(rosdistro)
    jazzy = {key: released[key] for key in keys if key in released and key not in rosdep}
    return {'rosdep': rosdep, 'jazzy': jazzy}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('rosdistro', help='a clone of github.com/ros/rosdistro')
    args = parser.parse_args()
    git = ['git', '-C', args.rosdistro, 'log', '-1']
    commit = subprocess.run(git + ['--format=%H'], capture_output=True, text=True,
                            check=True).stdout.strip()
    date = subprocess.run(git + ['--format=%cs'], capture_output=True, text=True,
                          check=True).stdout.strip()
    with open(os.path.join(args.rosdistro, 'LICENSE'), encoding='utf-8') as stream:
        licence = '\n'.join(f'#   {line}'.rstrip() for line in stream.read().splitlines())
    data = excerpt(args.rosdistro, depend_keys(os.path.join(ROOT, 'package.xml')))
    with open(OUT, 'w', encoding='utf-8') as stream:
        stream.write(HEADER.format(commit=commit, date=date, licence=licence))
        yaml.safe_dump(data, stream, sort_keys=True, default_flow_style=False, width=100)


if __name__ == '__main__':
    main()

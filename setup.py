"""ament_python build of uwarm_manip (also installable with pip for a plain venv)."""
import os
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'uwarm_manip'


def share_tree(folder):
    """data_files entries that install every file below `folder` into share/PACKAGE/folder."""
    entries = {}
    for path in glob(os.path.join(folder, '**', '*'), recursive=True):
        if os.path.isfile(path):
            entries.setdefault(os.path.join('share', PACKAGE, os.path.dirname(path)), []).append(path)
    return sorted(entries.items())


setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        *share_tree('config'),
        *share_tree('bags'),
        *share_tree('launch'),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='uwarm_manip developers',
    maintainer_email='uwarm-manip@example.com',
    description='Dynamic manipulability of underwater robot arms, live and from bags.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'uwarm-manip = uwarm_manip.cli:main',
            'manipulability_monitor = uwarm_manip.node:main',
        ],
    },
)

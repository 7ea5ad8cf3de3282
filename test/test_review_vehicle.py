"""`review --imu-topic / --odometry-topic` (issue 23): a fleet review with the vehicle's motion,
as replay and check have it. A synthetic vehicle in known motion (test_bag_vehicle.Scene):
each sample's measures equal `replay --csv` with the same vehicle inputs (tested there against
the closed form) to the last printed digit, the bag is one range whatever --split says (the
vehicle's filters run from the bag's start), and the vehicle's motion shows (the bias fraction
a still base has 0). Other vehicle settings are other inputs: evaluated again."""
from dataclasses import replace

import numpy as np
from bag_fixtures import ROV_ARM, csv_column, read_csv
from test_bag_vehicle import IMU_MOUNT, Scene
from test_review import parquet_as_csv_lines

from uwarm_manip.apps import cli
from uwarm_manip.apps.review import run_review
from uwarm_manip.bag.output import write_bag
from uwarm_manip.bag.vehicle import VehicleTopics
from uwarm_manip.model.outputs import KEYS

VEHICLE = ['--imu-topic', '/imu', '--odometry-topic', '/odometry',
           '--imu-mount', '0.4,-0.1,-0.2,0,0.1,pi', '--vehicle-cutoff', '0']


def test_review_with_the_vehicle_equals_replay_with_it(tmp_path, capsys, scheduler):
    scene = Scene()
    bag = tmp_path / 'vehicle.mcap'
    write_bag(str(bag), scene.messages())
    out = tmp_path / 'out'
    assert cli.main(['review', str(bag), '--arm', ROV_ARM, '--out-dir', str(out), '--scheduler',
                     scheduler, '--split', '20', *VEHICLE]) == 0
    assert 'reviewed 1 bags' in capsys.readouterr().out
    table_csv = tmp_path / 'replay.csv'
    assert cli.main(['replay', str(bag), '--arm', ROV_ARM, '--csv', str(table_csv),
                     *VEHICLE]) == 0
    capsys.readouterr()
    header, rows = read_csv(table_csv)
    lines, table = parquet_as_csv_lines(out / 'vehicle.parquet')
    assert table.num_rows == len(rows) == 200
    names = table.column_names
    for key in KEYS:
        column = [line.split(',')[names.index(key)] for line in lines]
        expected = [row[header.index(key)] for row in rows]
        assert column == expected, key
    assert np.all(csv_column(header, rows, 'water/vehicle_bias_fraction') > 0)

    def run(vehicle):
        return run_review([str(bag)], scene.arm, str(out), scheduler=scheduler,
                          messages_per_range=20, vehicle=vehicle)
    topics = VehicleTopics('/imu', '/odometry', imu_mount=IMU_MOUNT, cutoff_hz=0.0)
    assert (run(topics).evaluated, run(topics).unchanged) == (0, 1)      # the same inputs
    assert run(replace(topics, cutoff_hz=2.0)).evaluated == 1            # another cutoff
    assert run(None).evaluated == 1                                      # a still base
    _, table = parquet_as_csv_lines(out / 'vehicle.parquet')
    assert set(table.column('water/vehicle_bias_fraction').to_pylist()) == {0.0}

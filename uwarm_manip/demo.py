"""`make demo`: the main job on the bundled example.

Until the bag tooling lands this evaluates the bundled 6-joint arm along a short reach motion in
still water and in a 0.5 m/s current and writes a CSV of the measures to OUT."""
import csv
import os

import numpy as np

from .arm_file import load_arm
from .evaluation import MEDIA, evaluate
from .paths import package_file


def run_demo(out_dir):
    arm = load_arm(package_file('config/arms/rov_arm_6dof.yaml'))
    steps = np.linspace(0.0, 1.0, 51)
    q = np.outer(steps, [0.6, -0.5, 0.9, 0.3, 0.7, 0.0])
    qd = np.tile([0.6, -0.5, 0.9, 0.3, 0.7, 0.0], (len(steps), 1))
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, 'demo_measures.csv')
    with open(path + '.part', 'w', newline='') as stream:
        writer = csv.writer(stream)
        writer.writerow(['step', 'current_x'] + [f'{m}_scaled_measure' for m in MEDIA])
        for current in (0.0, 0.5):
            result = evaluate(arm, q, qd, current=[current, 0.0, 0.0])
            for k in range(len(steps)):
                writer.writerow([k, current] + [f'{result.media[m].scaled.measure[k]:.9g}'
                                                for m in MEDIA])
    os.replace(path + '.part', path)
    print(f'wrote {path}')
    return 0

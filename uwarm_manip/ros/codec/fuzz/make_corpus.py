"""Write the seed corpus of `make sanitize`'s JointState fuzzing into the folder given:
serialized sensor_msgs/JointState messages (rclpy's serializer) of the shapes the decoder
meets: the arm's joints with and without velocities and efforts, a locked joint, extra and
duplicate names, NaN / inf values, no names, mismatched lengths, long names, one name more
than MAX_NAMES."""
import math
import sys
from pathlib import Path

from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

SEEDS = {
    'arm': (['shoulder', 'elbow', 'wrist'], [0.1, 0.2, 0.3], [1.0, 2.0, 3.0], [0.0] * 3),
    'no_velocity': (['wrist', 'shoulder', 'elbow', 'camera_tilt'], [0.1] * 4, [], []),
    'nan_velocity': (['shoulder', 'elbow', 'wrist'], [0.1] * 3, [math.nan] * 3, []),
    'non_finite': (['shoulder', 'elbow', 'wrist'], [math.inf, 0.0, math.nan], [], []),
    'duplicates': (['elbow', 'shoulder', 'elbow', 'wrist'], [0.0] * 4, [], []),
    'no_names': ([], [], [], []),
    'mismatch': (['shoulder', 'elbow', 'wrist'], [0.0] * 3, [0.0] * 2, [0.0]),
    'long_names': (['shoulder', 'elbow', 'wrist', 'n' * 300, 'é' * 10], [0.0] * 5, [], []),
    'too_many': ([f'j{k}' for k in range(1001)], [0.0] * 1001, [], []),   # MAX_NAMES + 1
}


def main(folder):
    Path(folder).mkdir(parents=True, exist_ok=True)
    for name, (names, position, velocity, effort) in SEEDS.items():
        msg = JointState(name=names, position=position, velocity=velocity, effort=effort)
        msg.header.frame_id = 'base_link'
        msg.header.stamp.sec, msg.header.stamp.nanosec = 1_700_000_000, 5
        (Path(folder) / f'{name}.cdr').write_bytes(serialize_message(msg))


if __name__ == '__main__':
    main(sys.argv[1])

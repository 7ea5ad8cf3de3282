"""The per-sample table of a reviewed bag as Apache Arrow / Parquet: the columns of
`replay --csv` (`bag.pipeline.csv_header`), in its order, at full precision.

Types: `stamp` the JointState header stamp as timestamp[ns] (no time zone: a ROS stamp may be
simulation time); `q/<joint>` (rad | m) and `qd/<joint>` (rad/s | m/s) float64; every key of
`uwarm_manip.model.outputs` float64, a flag as bool, an optional value null where undefined
(an empty cell in the CSV). Each field's metadata holds its unit and description.

Files: a bag's table is Parquet (`table_writer`: one row group per `write_table` call, every
column PLAIN-encoded: dictionary encoding, pyarrow's default, found nothing to share in these
floats and cost 1.4 of the 1.9 us a sample of writing them, for a file 24 % larger); a range
task's part, read once by the bag's finish task, is an Arrow IPC file (`part_writer`,
`read_part`: the batch buffers as they are, 0.27 us a sample to write, memory-mapped to read,
against 2.4 us a sample for a Parquet part; bench/README.md).
"""
import functools

import numpy as np

from ..bag.pipeline import csv_header
from ..model.outputs import FLAG, OPTIONAL, SCALARS

STAMP_TYPE = 'timestamp[ns]'


def _joint_units(arm):
    return ['m' if joint.type == 'prismatic' else 'rad' for joint in arm.joints]


def sample_schema(arm):
    """The pyarrow schema of the per-sample table of `arm` (field order = csv_header)."""
    return _schema(tuple(arm.joint_names), tuple(_joint_units(arm)))


@functools.lru_cache(maxsize=16)
def _schema(joint_names, units):
    """sample_schema of joints `joint_names` in `units` (built once a process: 7 ms)."""
    import pyarrow as pa
    fields = [pa.field('stamp', pa.timestamp('ns'), nullable=False,
                       metadata={'unit': 'ns', 'description': 'JointState header stamp'})]
    for prefix, suffix, what in (('q', '', 'position'), ('qd', '/s', 'velocity')):
        fields += [pa.field(f'{prefix}/{name}', pa.float64(), nullable=False,
                            metadata={'unit': unit + suffix, 'description': f'joint {what}'})
                   for name, unit in zip(joint_names, units)]
    for scalar in SCALARS:
        kind = pa.bool_() if scalar.kind == FLAG else pa.float64()
        fields.append(pa.field(scalar.key, kind, nullable=scalar.kind == OPTIONAL,
                               metadata={'unit': scalar.unit, 'description': scalar.description}))
    schema = pa.schema(fields)
    assert schema.names == csv_header(joint_names)
    return schema


def sample_table(schema, stamp_ns, q, qd, columns):
    """One pyarrow Table of `schema` from a stretch of samples: stamps (N,) int64 ns, q, qd
    (N, n), columns key -> (N,) (`model.outputs.scalar_columns`)."""
    import pyarrow as pa
    n = q.shape[1]
    arrays = [pa.array(np.asarray(stamp_ns, dtype=np.int64), type=pa.timestamp('ns'))]
    arrays += [pa.array(q[:, j]) for j in range(n)] + [pa.array(qd[:, j]) for j in range(n)]
    for scalar in SCALARS:
        values = np.asarray(columns[scalar.key], dtype=float)
        if scalar.kind == FLAG:
            arrays.append(pa.array(values != 0.0))
        else:
            arrays.append(pa.array(values, mask=np.isnan(values) if scalar.kind == OPTIONAL
                                   else None))
    return pa.Table.from_arrays(arrays, schema=schema)


def table_writer(path, schema):
    """A pyarrow ParquetWriter of a bag's table at `path` (see the module's docstring)."""
    import pyarrow.parquet as pq
    return pq.ParquetWriter(path, schema, use_dictionary=False)


def part_writer(path, schema):
    """An Arrow IPC file writer of a range's part at `path`: `write_table` appends."""
    import pyarrow as pa
    return pa.ipc.new_file(path, schema)


def read_part(path):
    """The table of the part at `path` (memory-mapped: its buffers are the file's pages)."""
    import pyarrow as pa
    with pa.memory_map(path) as source:
        return pa.ipc.open_file(source).read_all()

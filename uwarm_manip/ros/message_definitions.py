"""Message definitions (the ros2msg text rosbag2 writes into an MCAP schema) and RIHS01 type
hashes of a few ROS message types, from the installed message packages' `.msg` files, parsed
and written out by rosbags (`get_types_from_msg`, `Typestore.generate_msgdef`, `hash_rihs01`).

rosbags' ROS 2 Jazzy type store gives the same text and hashes for the Jazzy packages
(test/test_message_definitions.py checks every type the node publishes) but takes 0.15-0.2 s to
load (it builds the message classes of seven ROS distributions), a fifth of a 20,000-sample
`replay --out`; the node's three output types and their dependencies take ~0.03 s from their
files. The packages are looked up where the compiled message layer's build looks for them
(`codec.build_info.prefixes`: $AMENT_PREFIX_PATH, then this Python environment), so the schemas
describe the packages whose serializers wrote the bytes.
"""
from pathlib import Path

from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from .codec.build_info import prefixes


def message_definitions(msgtypes):
    """{msgtype: (ros2msg definition text, RIHS01 hash)} of each 'package/msg/Type' of
    `msgtypes`; LookupError naming a type (or a type it uses) whose .msg file is in no
    prefix."""
    store = get_typestore(Stores.EMPTY)            # only builtin_interfaces' Time, Duration
    parsed: dict = {}
    wanted = list(msgtypes)
    while wanted:
        name = wanted.pop()
        if name in parsed or name in store.types:
            continue
        types = get_types_from_msg(_msg_file(name).read_text(encoding='utf-8'), name)
        parsed.update(types)
        wanted += [used for _, fields in types.values() for _, field in fields
                   for used in _used_types(field)]
    store.register(parsed)
    return {name: (store.generate_msgdef(name, ros_version=2)[0], store.hash_rihs01(name))
            for name in msgtypes}


def _used_types(field):
    """The message type names a parsed field (rosbags' (Nodetype, spec)) refers to."""
    kind, spec = field
    if kind == Nodetype.NAME:
        return [spec]
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        return _used_types(spec[0])
    return []


def _msg_file(msgtype):
    """share/<package>/msg/<Type>.msg of 'package/msg/Type' in the first prefix that has it."""
    package, _, name = msgtype.split('/')
    for prefix in prefixes():
        path = Path(prefix, 'share', package, 'msg', f'{name}.msg')
        if path.is_file():
            return path
    raise LookupError(f'message type {msgtype}: no {package}/msg/{name}.msg under '
                      f'share/ of {", ".join(prefixes())}')

"""Topic remaps of `play` and `record`, as ROS tools take them: `--remap FROM:=TO` (as
`ros2 bag play --remap` has) and `--ros-args -r FROM:=TO` (rcl's own rules, with any other ROS
argument: `-r __node:=NAME`, `-r __ns:=/NS`, `--log-level`, ...).

A rule says that the name FROM (the bag's topic) is TO in the graph: `play` publishes the bag's
FROM on TO (rcl applies the rules to the player's publishers); `record` records the graph's TO
into the bag as FROM (`Recorder` applies the topic rules itself, because it subscribes to the
graph's names as discovered; the node-name rules go to rcl).
"""
from .errors import BagOptionError

_NODE_RULES = ('__node', '__name', '__ns')       # rcl's rules for the node's name and namespace


def _absolute(topic):
    return topic if topic.startswith('/') else '/' + topic


def _valid(name):
    """True for a valid ROS topic name (rclpy's check, relative names made absolute)."""
    from rclpy.exceptions import InvalidTopicNameException
    from rclpy.validate_full_topic_name import validate_full_topic_name
    try:
        validate_full_topic_name(_absolute(name))
    except InvalidTopicNameException:
        return False
    return True


def parse_rule(rule, option):
    """'FROM:=TO' -> (FROM, TO); BagOptionError naming `option` for anything else."""
    source, sep, target = rule.partition(':=')
    if not sep or not source or not target:
        raise BagOptionError(f'{option} {rule}: expected FROM:=TO, e.g. '
                             f'/joint_states:=/rov2/joint_states')
    return source, target


def rcl_arguments(remaps, ros_args):
    """The rcl arguments (`['--ros-args', ...]` or []) of `--remap` rules and the arguments
    after --ros-args, for `rclpy.init(args=...)`."""
    out = []
    for rule in remaps:
        parse_rule(rule, '--remap')
        out += ['-r', rule]
    return (['--ros-args', *out] if out else []) + list(ros_args)


def split_topic_rules(remaps, ros_args):
    """(topic rules {FROM: TO} of absolute names, the remaining rcl arguments) of `--remap`
    rules and the arguments after --ros-args: what `record` applies itself and what goes to
    rcl. BagOptionError for a rule that is no FROM:=TO, an invalid topic name, or a topic
    remapped twice."""
    rules, rest = [], []
    for rule in remaps:
        rules.append((rule, '--remap'))
    tokens = list(ros_args)
    k = 0
    while k < len(tokens):
        token = tokens[k]
        if token in ('-r', '--remap') and k + 1 < len(tokens) \
                and not tokens[k + 1].startswith(_NODE_RULES):
            rules.append((tokens[k + 1], f'--ros-args {token}'))
            k += 2
            continue
        rest.append(token)
        k += 1
    topics: dict[str, str] = {}
    for rule, option in rules:
        source, target = parse_rule(rule, option)
        for name in (source, target):
            if not _valid(name):
                raise BagOptionError(f'{option} {rule}: {name!r} is not a valid ROS topic name')
        source, target = _absolute(source), _absolute(target)
        if source in topics and topics[source] != target:
            raise BagOptionError(f'{option} {rule}: {source} is remapped twice')
        topics[source] = target
    return topics, (rest if rest != ['--ros-args'] else [])

"""The tick thread's real-time option (issue 20): `realtime_priority` (SCHED_FIFO, as
ros2_control's realtime_tools set it) and `lock_memory`.

Oracles: the kernel's own answer for the tick thread (os.sched_getscheduler / sched_getparam of
its native id), independent of what the node says; where this machine refuses real-time
scheduling the read-back test is skipped and the refusal is simulated (os.sched_setscheduler
raising EPERM, as without CAP_SYS_NICE): one log line naming the limit and how to raise it, the
node ticking on under SCHED_OTHER.
"""
import errno
import os
import threading

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from test_node import record_warnings, spin_until, values_of

from uwarm_manip.ros import realtime
from uwarm_manip.ros.errors import ParameterError
from uwarm_manip.ros.node import ManipulabilityMonitor
from uwarm_manip.ros.parameter_table import BY_NAME
from uwarm_manip.ros.topics import DIAGNOSTICS_TOPIC


def _fifo_permitted():
    """Whether a thread of this process may take SCHED_FIFO (tried on a throwaway thread)."""
    answer = []

    def attempt():
        answer.append(realtime.set_thread_priority(1) is None)
    thread = threading.Thread(target=attempt)
    thread.start()
    thread.join()
    return answer[0]


def test_the_parameters_are_declared_with_their_range():
    param = BY_NAME['realtime_priority']
    assert (param.type, param.default, param.range, param.part) == ('integer', 0, (0, 99), 'tick')
    assert not param.read_only                          # it may change while running
    descriptor = param.descriptor()
    assert isinstance(descriptor, ParameterDescriptor)
    assert (descriptor.integer_range[0].from_value, descriptor.integer_range[0].to_value) == (0, 99)
    for value in (0, 1, 99):
        assert param.check(value) == value
    for bad in (-1, 100, 1.5, True, '10'):
        with pytest.raises(ParameterError, match='realtime_priority'):
            param.check(bad)
    lock = BY_NAME['lock_memory']
    assert (lock.type, lock.default, lock.read_only) == ('bool', False, True)


def _session(parameters):
    context = rclpy.Context()
    rclpy.init(context=context)
    monitor = ManipulabilityMonitor(context=context, parameter_overrides=[
        Parameter('arm_file', value='config/arms/paper_2link.yaml'),
        Parameter('rate_hz', value=50.0), Parameter('diagnostics_rate_hz', value=0.0),
        *parameters])
    probe = rclpy.create_node('realtime_probe', context=context)
    seen = []
    probe.create_subscription(DiagnosticArray, DIAGNOSTICS_TOPIC, seen.append, 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(monitor)
    executor.add_node(probe)
    try:
        yield executor, monitor, seen
    finally:
        executor.shutdown()
        monitor.destroy_node()
        probe.destroy_node()
        rclpy.shutdown(context=context)


def _kernel_policy(monitor):
    tid = monitor.loop.thread_id
    return os.sched_getscheduler(tid), os.sched_getparam(tid).sched_priority


def _reported(seen, policy):
    return any(values_of(m).get('tick_policy') == policy for m in seen)


@pytest.mark.skipif(not _fifo_permitted(), reason='this machine refuses SCHED_FIFO (the '
                    'refusal is tested below)')
def test_the_tick_thread_runs_sched_fifo_at_the_priority_and_back():
    session = _session([Parameter('realtime_priority', value=7)])
    executor, monitor, seen = next(session)
    try:
        spin_until(executor, lambda: monitor.loop.policy == 'SCHED_FIFO 7', what='FIFO applied')
        assert _kernel_policy(monitor) == (os.SCHED_FIFO, 7)
        assert os.sched_getscheduler(0) == os.SCHED_OTHER       # the executor's thread is not
        spin_until(executor, lambda: _reported(seen, 'SCHED_FIFO 7'), what='tick_policy')
        assert monitor.set_parameters([Parameter('realtime_priority', value=0)])[0].successful
        spin_until(executor, lambda: monitor.loop.policy == 'SCHED_OTHER', what='back to OTHER')
        assert _kernel_policy(monitor) == (os.SCHED_OTHER, 0)
    finally:
        session.close()


def test_a_refused_priority_is_one_log_line_and_the_node_runs_on(monkeypatch):
    def refuse(*_):
        raise PermissionError(errno.EPERM, os.strerror(errno.EPERM))
    monkeypatch.setattr(realtime.os, 'sched_setscheduler', refuse)
    errors = record_warnings(monkeypatch, ManipulabilityMonitor, 'error')
    session = _session([Parameter('realtime_priority', value=40)])
    executor, monitor, seen = next(session)
    try:
        spin_until(executor, lambda: monitor.loop.policy != '', what='the policy read back')
        ticks = monitor.ticks
        spin_until(executor, lambda: monitor.ticks > ticks + 5, what='ticks after the refusal')
        refusals = [e for e in errors if 'SCHED_FIFO' in e]
        assert len(refusals) == 1, errors
        line = refusals[0]
        assert 'priority 40' in line and 'normal priority' in line
        assert 'rtprio' in line and 'limits.conf' in line and 'ulimit -r' in line
        assert monitor.loop.policy == 'SCHED_OTHER'
        assert _kernel_policy(monitor) == (os.SCHED_OTHER, 0)
        spin_until(executor, lambda: _reported(seen, 'SCHED_OTHER'), what='tick_policy')
    finally:
        session.close()


def test_a_refused_memory_lock_says_how_to_allow_it(monkeypatch):
    class Libc:
        def mlockall(self, flags):
            assert flags == realtime.MCL_CURRENT | realtime.MCL_FUTURE
            return -1
    monkeypatch.setattr(realtime.ctypes, 'CDLL', lambda *_, **__: Libc())
    monkeypatch.setattr(realtime.ctypes, 'get_errno', lambda: errno.ENOMEM)
    problem = realtime.lock_memory()
    assert 'mlockall' in problem and 'memlock' in problem and 'ulimit -l' in problem
    assert 'limits.conf' in problem


def test_thread_policy_names_what_the_kernel_says():
    assert realtime.thread_policy(threading.get_native_id()) == 'SCHED_OTHER'
    assert realtime.thread_policy(2 ** 22 + 12345) == 'unknown'        # no such thread


def test_lock_memory_is_asked_for_at_start_up_and_a_refusal_logged(monkeypatch):
    """(mlockall itself is not called here: it would lock the whole test process's memory.)"""
    import uwarm_manip.ros.node as node_module
    calls = []
    monkeypatch.setattr(node_module, 'lock_memory',
                        lambda: calls.append(1) or 'locking the process memory refused (test)')
    errors = record_warnings(monkeypatch, ManipulabilityMonitor, 'error')
    for wanted in (False, True):
        session = _session([Parameter('lock_memory', value=wanted)])
        executor, monitor, _ = next(session)
        try:
            spin_until(executor, lambda: monitor.ticks > 2, what='ticks')
            assert len(calls) == int(wanted)
            assert errors.count('locking the process memory refused (test)') == int(wanted)
        finally:
            session.close()

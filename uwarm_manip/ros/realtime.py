"""A real-time option for the monitor's tick thread, as ros2_control's realtime_tools have it
(`configure_sched_fifo`, `lock_memory`).

`set_thread_priority(priority)` puts the calling thread under SCHED_FIFO at `priority` (1-99;
Linux schedules per thread, so pid 0 is the calling thread and the rest of the process keeps
its policy), or back under SCHED_OTHER (0). `lock_memory()` locks the process's pages in RAM
(mlockall(MCL_CURRENT | MCL_FUTURE)): no page fault on the hot path after a page was swapped
out. Where the system refuses (EPERM: no CAP_SYS_NICE and an rtprio limit below the priority;
ENOMEM / EPERM: a memlock limit below the process's size), each returns one sentence saying what
was refused and how to allow it; the caller logs it and runs on at normal priority.
`thread_policy(native_id)` reads a thread's policy back ('SCHED_FIFO 80', 'SCHED_OTHER').
"""
import ctypes
import errno
import os
import resource

MAX_PRIORITY = 99                    # sched_get_priority_max(SCHED_FIFO) on Linux
MCL_CURRENT, MCL_FUTURE = 1, 2       # <sys/mman.h>
POLICY_NAMES = {getattr(os, name): name for name in (
    'SCHED_OTHER', 'SCHED_FIFO', 'SCHED_RR', 'SCHED_BATCH', 'SCHED_IDLE') if hasattr(os, name)}


def set_thread_priority(priority: int) -> str | None:
    """SCHED_FIFO at `priority` (1..MAX_PRIORITY) for the calling thread, or SCHED_OTHER for 0;
    None when done, else the refusal in one sentence (the thread's policy is then unchanged)."""
    try:
        if priority > 0:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
        else:
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
    except OSError as exc:
        return _priority_refusal(priority, exc)
    return None


def _priority_refusal(priority: int, exc: OSError) -> str:
    soft, _ = resource.getrlimit(resource.RLIMIT_RTPRIO)
    text = (f'SCHED_FIFO priority {priority} for the tick thread refused ({os.strerror(exc.errno)}'
            if exc.errno else f'SCHED_FIFO priority {priority} refused ({exc}')
    if exc.errno == errno.EPERM:
        limit = 'unlimited' if soft == resource.RLIM_INFINITY else soft
        return (f'{text}; rtprio limit {limit}): it runs at normal priority. To allow it, '
                f'give the user an rtprio limit of at least {priority} (a line "<user> - '
                f'rtprio {priority}" in /etc/security/limits.conf, then log in again; `ulimit '
                f'-r` shows it), or the process CAP_SYS_NICE (a container: --cap-add=SYS_NICE '
                f'and --ulimit rtprio={priority})')
    return f'{text}): it runs at normal priority'


def lock_memory() -> str | None:
    """mlockall(MCL_CURRENT | MCL_FUTURE) for the process; None when done, else the refusal in
    one sentence."""
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.mlockall(MCL_CURRENT | MCL_FUTURE) == 0:
        return None
    code = ctypes.get_errno()
    soft, _ = resource.getrlimit(resource.RLIMIT_MEMLOCK)
    limit = 'unlimited' if soft == resource.RLIM_INFINITY else f'{soft // 1024} KiB'
    return (f'locking the process memory (mlockall) refused ({os.strerror(code)}; memlock limit '
            f'{limit}): pages may be swapped out. To allow it, raise the memlock limit (a line '
            f'"<user> - memlock unlimited" in /etc/security/limits.conf, then log in again; '
            f'`ulimit -l` shows it), or give the process CAP_IPC_LOCK')


def thread_policy(native_id: int) -> str:
    """The scheduling policy of thread `native_id` (its kernel id) as 'SCHED_FIFO 80' or
    'SCHED_OTHER' ('unknown' when it cannot be read, e.g. the thread ended)."""
    try:
        policy = os.sched_getscheduler(native_id)
        priority = os.sched_getparam(native_id).sched_priority
    except OSError:
        return 'unknown'
    name = POLICY_NAMES.get(policy, str(policy))
    return f'{name} {priority}' if priority else name

"""The node's event log when the node clock goes backwards (a simulator restarts, a bag
loops with sim time): no crash, no permanent silence, no flood.

The contract: a repeating kind is logged at most once per period of node time; when
the clock goes back, the next event of that kind is logged at once (waiting until the
clock is past the old time again would silence the kind for as long as the jump), with
the count of what was left out before the jump, and the once-per-period rule goes on
from the new time. Edge kinds are logged every time, whatever the clock does.
"""

from __future__ import annotations

from wallfollow.adapters.diagnostics import EventLog
from wallfollow.adapters.safety import Level, SafetyEvent


def _bad(t_s: float) -> SafetyEvent:
    return SafetyEvent("bad-scan", Level.ERROR, f"bad at {t_s:.1f}", t_s)


def _logged(log: EventLog, times_s: list[float]) -> list[str]:
    lines = [log.due(_bad(t)) for t in times_s]
    return [line for line in lines if line is not None]


def _ticks(start_s: float, count: int) -> list[float]:
    """``count`` events 0.1 s apart from ``start_s`` (rounded, so steps are exact)."""
    return [round(start_s + 0.1 * k, 6) for k in range(count)]


def test_a_jump_back_logs_at_once_then_throttles_on_the_new_time() -> None:
    log = EventLog(1.0)
    # 3 s of bad scans at 10 Hz from t = 1000 s: lines at 1000, 1001, 1002.
    before = _logged(log, _ticks(1000.0, 30))
    assert [line.split(" (")[0] for line in before] == [
        "bad at 1000.0",
        "bad at 1001.0",
        "bad at 1002.0",
    ]
    # The simulator restarts: the clock is at 0 and goes on at 10 Hz for 3 s. The first
    # event is logged at once and carries the 9 left out since 1002.0; then once a second.
    after = _logged(log, _ticks(0.0, 30))
    assert after == [
        "bad at 0.0 (+9 more bad-scan since the last report)",
        "bad at 1.0 (+9 more bad-scan since the last report)",
        "bad at 2.0 (+9 more bad-scan since the last report)",
    ]


def test_a_small_step_back_logs_once_and_throttles_from_there() -> None:
    # The clock steps back 0.7 s, to 0.3 s before the last line (2.0): that event is
    # logged at once and the next lines follow a period after it.
    log = EventLog(1.0)
    lines = _logged(log, [*_ticks(0.0, 25), *_ticks(1.7, 25)])  # 0 .. 2.4, then 1.7 .. 4.1
    assert [line.split(" (")[0] for line in lines] == [
        "bad at 0.0",
        "bad at 1.0",
        "bad at 2.0",
        "bad at 1.7",
        "bad at 2.7",
        "bad at 3.7",
    ]
    assert lines[3] == "bad at 1.7 (+4 more bad-scan since the last report)"


def test_repeated_jumps_back_never_silence_a_kind_or_lose_the_count() -> None:
    log = EventLog(1.0)
    total = 0
    lines: list[str] = []
    for lap in range(5):  # a bag looped five times: 0 .. 2.9 s each lap
        times = _ticks(0.0, 30)
        total += len(times)
        lines += _logged(log, times)
        assert lines[-1].startswith("bad at 2.0"), lap  # still logging late in every lap
    assert len(lines) == 5 * 3
    # every event is either a line or counted in a later line, except the last lap's tail
    counted = sum(int(line.split("(+")[1].split()[0]) for line in lines if "(+" in line)
    assert len(lines) + counted + 9 == total


def test_edges_are_logged_every_time_whatever_the_clock() -> None:
    log = EventLog(1.0)
    for t_s in (5.0, 5.0, 4.0, 100.0, 0.0, 0.0):
        event = SafetyEvent("clock-backwards", Level.WARN, f"back at {t_s}", t_s)
        assert log.due(event) == f"back at {t_s}"
    # and a repeating kind keeps its own throttle meanwhile
    assert log.due(_bad(0.0)) == "bad at 0.0" and log.due(_bad(0.5)) is None

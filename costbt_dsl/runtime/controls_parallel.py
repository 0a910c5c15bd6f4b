"""BT.CPP 4.10's ``Parallel`` and ``ParallelAll`` (reference §B, §D.2).

Both tick, in child order, every child that has not completed in the current run (a child that
returned SUCCESS or FAILURE keeps that status and is not ticked again until the node finishes or
is halted); skipped children are ticked again on the next tick. Thresholds are ports read on
every tick (a literal is read once, at construction).
"""

from __future__ import annotations

from costbt_dsl.runtime.controls_base import BuiltinControl, read_int_port
from costbt_dsl.runtime.status import FAILURE, RUNNING, SKIPPED, SUCCESS


class ParallelNode(BuiltinControl):
    """``Parallel``: tick all running children; succeed/fail once ``success_count``/``failure_count`` is met.

    A negative count ``k`` means ``N + k + 1`` children (``-1`` = all, floored at 0). After *each*
    child the thresholds are checked, so the node can finish before ticking later children:
    successes ≥ required (or, when ``success_count`` < 0, successes + children skipped this tick ≥
    required) → reset all, SUCCESS; success no longer possible or failures == required failures →
    reset all, FAILURE. Otherwise RUNNING, or SKIPPED when every child was skipped this tick.
    Thresholds that the child count cannot meet raise at tick time.
    """

    def setup(self) -> None:
        """Set up this node's own state."""
        super().setup()
        self._success_literal, self._success_port = read_int_port(self, "success_count", -1)
        self._failure_literal, self._failure_port = read_int_port(self, "failure_count", 1)
        self._done = [False] * self._n
        self._successes = 0
        self._failures = 0

    def clear(self) -> None:
        """Forget the completed children and the counts."""
        self._done = [False] * self._n
        self._successes = 0
        self._failures = 0

    def execute_tick(self) -> int:
        """One tick (BT.CPP ``ParallelNode::tick``)."""
        s_raw = self._success_literal
        if s_raw is None:
            s_raw = int(self._success_port.get())  # type: ignore[union-attr]
        f_raw = self._failure_literal
        if f_raw is None:
            f_raw = int(self._failure_port.get())  # type: ignore[union-attr]
        n = self._n
        need_s = s_raw if s_raw >= 0 else max(n + s_raw + 1, 0)
        need_f = f_raw if f_raw >= 0 else max(n + f_raw + 1, 0)
        if n < need_s:
            raise self.fail(
                f"Parallel '{self.name}': {n} children are fewer than success_count {need_s}; it can never succeed"
            )
        if n < need_f:
            raise self.fail(
                f"Parallel '{self.name}': {n} children are fewer than failure_count {need_f}; it can never fail"
            )
        self.status = RUNNING
        done = self._done
        successes = self._successes
        failures = self._failures
        s_neg = s_raw < 0
        skipped = 0
        i = 0
        if need_s > 0 and need_f > 0 and self._success_literal is not None and self._failure_literal is not None:
            # fixed, positive thresholds can only be met when a count changes
            return self._tick_counting(need_s, need_f, s_neg)
        try:
            for tick in self._ticks:
                if not done[i]:
                    st = tick()
                    if st == SUCCESS:
                        done[i] = True
                        successes += 1
                    elif st == FAILURE:
                        done[i] = True
                        failures += 1
                    elif st == SKIPPED:
                        skipped += 1
                    elif st != RUNNING:
                        raise self._bad_status(i, st)
                if successes >= need_s or (s_neg and successes + skipped >= need_s):
                    self.clear()
                    self._reset_all()
                    self.status = SUCCESS
                    return SUCCESS
                if n - failures < need_s or failures == need_f:
                    self.clear()
                    self._reset_all()
                    self.status = FAILURE
                    return FAILURE
                i += 1
        except BaseException:
            if done is self._done:
                self._successes = successes
                self._failures = failures
            raise
        self._successes = successes
        self._failures = failures
        if skipped == n:
            return SKIPPED
        return RUNNING

    def _tick_counting(self, need_s: int, need_f: int, s_neg: bool) -> int:
        """The tick's loop when both thresholds are positive: exactly :meth:`execute_tick`'s, but the
        thresholds are tested only after a child that did not return RUNNING (nothing else changes them)."""
        n = self._n
        done = self._done
        successes = self._successes
        failures = self._failures
        skipped = 0
        i = 0
        try:
            for tick in self._ticks:
                if not done[i]:
                    st = tick()
                    if st != RUNNING:
                        if st == SUCCESS:
                            done[i] = True
                            successes += 1
                        elif st == FAILURE:
                            done[i] = True
                            failures += 1
                        elif st == SKIPPED:
                            skipped += 1
                        else:
                            raise self._bad_status(i, st)
                        if successes >= need_s or (s_neg and successes + skipped >= need_s):
                            self.clear()
                            self._reset_all()
                            self.status = SUCCESS
                            return SUCCESS
                        if n - failures < need_s or failures == need_f:
                            self.clear()
                            self._reset_all()
                            self.status = FAILURE
                            return FAILURE
                i += 1
        except BaseException:
            if done is self._done:
                self._successes = successes
                self._failures = failures
            raise
        self._successes = successes
        self._failures = failures
        if skipped == n:
            return SKIPPED
        return RUNNING


class ParallelAllNode(BuiltinControl):
    """``ParallelAll``: tick every not-yet-completed child each tick until all have completed.

    No early exit. When completed + skipped-this-tick ≥ N the remaining children are halted and
    the result is FAILURE iff failures ≥ ``max_failures`` (negative ``k`` → ``N + k + 1``; 0 means
    always FAILURE), else SUCCESS. SKIPPED when every child was skipped this tick, else RUNNING.
    """

    def setup(self) -> None:
        """Set up this node's own state."""
        super().setup()
        self._max_literal, self._max_port = read_int_port(self, "max_failures", 1)
        self._done = [False] * self._n
        self._completed = 0
        self._failures = 0

    def clear(self) -> None:
        """Forget the completed children and the failure count."""
        self._done = [False] * self._n
        self._completed = 0
        self._failures = 0

    def execute_tick(self) -> int:
        """One tick (BT.CPP ``ParallelAllNode::tick``)."""
        m_raw = self._max_literal
        if m_raw is None:
            m_raw = int(self._max_port.get())  # type: ignore[union-attr]
        n = self._n
        threshold = m_raw if m_raw >= 0 else max(n + m_raw + 1, 0)
        if n < threshold:
            raise self.fail(
                f"ParallelAll '{self.name}': {n} children are fewer than max_failures {threshold}; it can never fail"
            )
        self.status = RUNNING
        done = self._done
        completed = self._completed
        failures = self._failures
        skipped = 0
        i = 0
        try:
            for tick in self._ticks:
                if not done[i]:
                    st = tick()
                    if st == SUCCESS:
                        done[i] = True
                        completed += 1
                    elif st == FAILURE:
                        done[i] = True
                        completed += 1
                        failures += 1
                    elif st == SKIPPED:
                        skipped += 1
                    elif st != RUNNING:
                        raise self._bad_status(i, st)
                i += 1
        finally:
            self._completed = completed
            self._failures = failures
        if skipped == n:
            return SKIPPED
        if skipped + completed >= n:
            self._reset_all()
            self._done = [False] * n
            self._completed = 0
            self._failures = 0
            st = FAILURE if failures >= threshold else SUCCESS
            self.status = st
            return st
        return RUNNING

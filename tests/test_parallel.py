"""glyphmask.parallel: the process-wide helper threads, their core tokens and the even split."""

import asyncio
import os
import signal
import threading

import pytest
from hypothesis import given
from hypothesis import strategies as st

from glyphmask import cancel, parallel


@given(w=st.lists(st.integers(0, 1000), max_size=60), k=st.integers(1, 9))
def test_split_even_covers_every_item_once_in_order(w, k):
    parts = parallel.split_even(w, k)
    assert len(parts) <= max(k, 1)
    assert [i for a, b in parts for i in range(a, b)] == list(range(len(w)))
    assert all(b > a for a, b in parts) or parts == [(0, 0)]


def test_split_even_balances_the_weights():
    assert parallel.split_even([1] * 12, 3) == [(0, 4), (4, 8), (8, 12)]
    assert parallel.split_even([9, 1, 1, 1, 1, 1, 1, 1, 1, 1], 2) == [(0, 1), (1, 10)]
    assert parallel.split_even([], 3) == [(0, 0)]


def test_run_parts_runs_every_part_on_the_helpers_and_gives_the_tokens_back(four_cores):
    seen = {}

    def fn(lo, hi):
        seen[lo] = threading.current_thread().name
        return hi - lo

    assert parallel.run_parts(4, lambda k: [(10 * i, 10 * i + i) for i in range(k)], fn) == [0, 1, 2, 3]
    assert seen[0] == threading.current_thread().name  # the first part on the caller's thread
    assert {seen[10], seen[20], seen[30]} <= {f"glyphmask-core_{i}" for i in range(8)}
    assert parallel._spare == 3


def test_run_parts_takes_only_free_tokens_and_never_waits(four_cores):
    with parallel.occupy(), parallel.occupy():
        assert parallel._spare == 1
        assert len(parallel.run_parts(4, lambda k: [(i,) for i in range(k)], lambda i: i)) == 2
        with parallel.occupy(), parallel.occupy():  # none left: counts nothing, runs on this thread
            assert parallel._spare == 0
            assert parallel.run_parts(4, lambda k: [(i,) for i in range(k)], lambda i: i) == [0]
    assert parallel._spare == 3


def test_an_error_waits_for_every_part_and_the_helpers_see_the_cancel_token(four_cores):
    ended = []

    def fn(i):
        cancel.check()  # in the caller's context: its token
        if i == 2:
            raise ValueError("part 2")
        ended.append(i)

    with pytest.raises(ValueError, match="part 2"):
        parallel.run_parts(4, lambda k: [(i,) for i in range(k)], fn)
    assert sorted(ended) == [0, 1, 3] and parallel._spare == 3
    token = cancel.CancelToken()
    token.cancel()
    with token, pytest.raises(cancel.Cancelled):
        parallel.run_parts(4, lambda k: [(i,) for i in range(1, k)] + [(0,)], lambda i: i or cancel.check())


@pytest.mark.parametrize("threads, want", [(None, 4), (1, 1), (2, 2), (64, 4)])
def test_plan_and_check_threads(four_cores, threads, want):
    assert parallel.plan(parallel.check_threads(threads), 1e9, 1.0) == want
    assert parallel.plan(None, 2.5, 1.0) == 2 and parallel.plan(None, 0.1, 1.0) == 1


@pytest.mark.parametrize("bad", [0, -1, 1.5, "2", True, 10_000])
def test_bad_threads_are_refused_naming_the_field(bad):
    with pytest.raises(ValueError, match=r"threads: got"):
        parallel.check_threads(bad)


def test_a_service_render_holds_a_core_token_while_it_runs(four_cores):
    from glyphmask.service.app import RenderPool

    pool = RenderPool(2)
    inside = []

    async def scenario():
        loop = asyncio.get_running_loop()
        await pool.run(lambda: inside.append(parallel._spare), loop.time() + 5)

    asyncio.run(scenario())
    assert inside == [2] and parallel._spare == 3


@pytest.mark.skipif(not hasattr(os, "fork"), reason="fork")
def test_a_forked_child_fans_out_on_a_pool_of_its_own(four_cores):
    parallel.run_parts(2, lambda k: [(i,) for i in range(k)], lambda i: i)  # the parent's pool exists
    pid = os.fork()
    if pid == 0:  # the child: the parent's helper threads are gone; a fan-out must not wait on them
        signal.alarm(20)  # a child that hangs is killed (and fails the test)
        try:
            ok = parallel.run_parts(2, lambda k: [(i,) for i in range(k)], lambda i: i) == [0, 1]
        finally:
            os._exit(0 if ok else 1)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0


def test_a_fan_out_nested_in_a_helper_runs_its_unstarted_parts_itself(four_cores, monkeypatch):
    monkeypatch.setattr(parallel, "_pool", None)
    monkeypatch.setattr(parallel, "cores", lambda: 2)  # a pool of one helper thread, tokens for three

    def outer(i):  # every helper is busy with an outer part: inner parts queued behind them run here
        parts = parallel.run_parts(3, lambda k: parallel.split_even([1] * 10, k), lambda lo, hi: sum(range(lo, hi)))
        return sum(parts) + 100 * i

    assert parallel.run_parts(3, lambda k: [(i,) for i in range(k)], outer) == [45, 145, 245]
    assert parallel._spare == 3

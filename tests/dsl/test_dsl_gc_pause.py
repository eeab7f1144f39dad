"""Pausing the collector while a program is built (nudge_dsl/gc_pause.py): what a large
load for a run built is frozen, so that no later collection walks it again; a small one,
or a check's, is not."""

from __future__ import annotations

import gc

from nudge.dsl.gc_pause import FREEZE_ABOVE, gc_paused


def test_a_large_build_is_frozen_and_a_small_one_is_not():
    gc.collect()
    before = gc.get_freeze_count()
    try:
        with gc_paused(freeze_large=True):
            assert not gc.isenabled()
            small = [[number] for number in range(1_000)]
        assert gc.isenabled() and gc.get_freeze_count() == before
        with gc_paused():  # a check's pause: nothing frozen, however large
            checked = [[number] for number in range(FREEZE_ABOVE + 1_000)]
        assert gc.isenabled() and gc.get_freeze_count() == before
        with gc_paused(freeze_large=True):
            with gc_paused():  # nested: only the outermost pause decides
                large = [[number] for number in range(FREEZE_ABOVE + 1_000)]
            assert not gc.isenabled() and gc.get_freeze_count() == before
        assert gc.isenabled()
        assert gc.get_freeze_count() >= before + FREEZE_ABOVE
        del large, checked  # frozen objects are still freed by reference counting
        assert small
    finally:
        gc.unfreeze()


def test_a_pause_inside_a_disabled_collector_leaves_it_disabled():
    gc.disable()
    try:
        with gc_paused(freeze_large=True):
            tree = [[number] for number in range(FREEZE_ABOVE + 1_000)]
        assert not gc.isenabled() and tree
    finally:
        gc.enable()
        gc.unfreeze()


def test_a_second_large_load_collects_the_cycles_the_first_left_before_freezing():
    """A tuning study loads a large network trial after trial: the last trial's cyclic
    garbage must not be frozen with the next trial's trees, or every trial would leak."""
    gc.collect()
    try:
        with gc_paused(freeze_large=True):
            first = [[number] for number in range(FREEZE_ABOVE + 1_000)]
        assert gc.get_freeze_count() >= FREEZE_ABOVE
        cycle = []
        cycle.append(cycle)
        before = gc.get_freeze_count()
        del cycle, first  # the trees go by reference counting; the cycle waits for gc
        assert gc.get_freeze_count() < before
        with gc_paused(freeze_large=True):
            second = [[number] for number in range(FREEZE_ABOVE + 1_000)]
        gc.unfreeze()
        assert gc.collect() == 0  # the cycle was collected before the freeze
        assert second
    finally:
        gc.unfreeze()

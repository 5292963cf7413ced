"""Planning functions for the sweep tests, passed to ``sweep.run(..., plan=...)``: each
behaves as ``planner.plan`` except for the points picked out by their duration. They live
in their own module so worker processes (spawned, or Ray's) can import them by name."""

from __future__ import annotations

import os
import signal
import time

import planner

#: Durations [s] that trigger each behaviour.
BLOCK_AT = 6.0
KILL_AT = 7.0
HANG_AT = 8.0
RAISE_AT = 9.0


def plan_or_die(scenario: planner.Scenario) -> planner.PlanResult:
    """Kill this worker process (SIGKILL, as the kernel's OOM killer would) at KILL_AT."""
    if scenario.duration == KILL_AT:
        os.kill(os.getpid(), signal.SIGKILL)
    return planner.plan(scenario)


def plan_or_hang(scenario: planner.Scenario) -> planner.PlanResult:
    """Never return at HANG_AT (a runaway plan)."""
    if scenario.duration == HANG_AT:
        while True:
            time.sleep(1.0)
    return planner.plan(scenario)


def plan_or_raise(scenario: planner.Scenario) -> planner.PlanResult:
    """Raise an unexpected exception at RAISE_AT."""
    if scenario.duration == RAISE_AT:
        raise RuntimeError("boom in the planner")
    return planner.plan(scenario)


def slow_plan(scenario: planner.Scenario) -> planner.PlanResult:
    """planner.plan, then 0.15 s more: long enough to interrupt a sweep mid-way."""
    result = planner.plan(scenario)
    time.sleep(0.15)
    return result


def plan_with_faults(scenario: planner.Scenario) -> planner.PlanResult:
    """Kill the worker at KILL_AT, hang at HANG_AT (or, deaf to the timeout, at BLOCK_AT),
    raise at RAISE_AT, else plan."""
    if scenario.duration == BLOCK_AT:
        return plan_or_block(scenario)
    if scenario.duration == RAISE_AT:
        return plan_or_raise(scenario)
    if scenario.duration == HANG_AT:
        return plan_or_hang(scenario)
    return plan_or_die(scenario)


def plan_or_block(scenario: planner.Scenario) -> planner.PlanResult:
    """At BLOCK_AT, hang where the timer's signal has no effect (as a hang inside C code)."""
    if scenario.duration == BLOCK_AT:
        signal.signal(signal.SIGALRM, signal.SIG_IGN)
        while True:
            time.sleep(1.0)
    return planner.plan(scenario)

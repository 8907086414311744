"""The lockstep barrier without DDS: rounds, deadlines, deaths, hellos and readmission, realtime silence."""

from bob_sim.ros.world_node.barrier import Barrier, Group, Phase

TIMEOUT = 5.0


def barrier(agents: int = 3, targets: int = 1) -> Barrier:
    return Barrier([f"bob_{i}" for i in range(agents)], [f"target_{m}" for m in range(targets)], TIMEOUT, now=0.0)


def test_the_run_starts_only_when_every_node_said_hello() -> None:
    b = barrier()
    for i in range(3):
        b.hello(Group.AGENTS, i, 1.0)
    assert not b.all_ready() and b.not_ready() == ["target_0"]
    b.hello(Group.TARGETS, 0, 1.2)
    assert b.all_ready() and b.phase is Phase.STARTUP


def test_a_round_completes_when_every_live_member_of_its_group_answered() -> None:
    b = barrier()
    b.open(Phase.TARGETS, 10.0)
    assert not b.complete and b.waiting == {0}
    assert not b.answer(Phase.PERCEIVE, 0, 10.1)  # an agent's beacon does not answer the targets' round
    assert b.answer(Phase.TARGETS, 0, 10.1) and b.complete
    b.open(Phase.PERCEIVE, 10.2)
    assert b.waiting == {0, 1, 2}
    assert b.answer(Phase.PERCEIVE, 2, 10.3) and not b.answer(Phase.PERCEIVE, 2, 10.3)  # a repeat does not count
    assert not b.complete


def test_members_silent_past_the_deadline_are_declared_dead_and_the_round_goes_on() -> None:
    b = barrier()
    b.open(Phase.DECIDE, 10.0)
    b.answer(Phase.DECIDE, 1, 11.0)
    assert b.overdue(10.0 + TIMEOUT) == []  # at the deadline itself: still waiting
    assert b.overdue(10.0 + TIMEOUT + 0.01) == [(Group.AGENTS, 0), (Group.AGENTS, 2)]
    assert b.complete and [m.alive for m in b.agents] == [False, True, False]
    b.open(Phase.PERCEIVE, 20.0)
    assert b.waiting == {1}  # the dead are not waited for
    assert b.overdue(100.0) == [(Group.AGENTS, 1)] and b.overdue(200.0) == []


def test_a_dead_agent_that_says_hello_again_is_readmitted_at_the_next_step_only() -> None:
    b = barrier()
    b.open(Phase.DECIDE, 0.0)
    b.answer(Phase.DECIDE, 0, 1.0)
    b.answer(Phase.DECIDE, 1, 1.0)
    assert b.overdue(6.0) == [(Group.AGENTS, 2)]
    b.open(Phase.PERCEIVE, 7.0)
    b.hello(Group.AGENTS, 2, 7.5)  # restarted process
    assert b.waiting == {0, 1} and not b.agents[2].alive and b.agents[2].rejoining
    assert b.readmit(8.0) == [2] and b.agents[2].alive and not b.agents[2].rejoining
    assert b.readmit(9.0) == []


def test_no_readmission_once_the_run_is_done_and_targets_are_never_readmitted() -> None:
    b = barrier()
    b.open(Phase.TARGETS, 0.0)
    assert b.overdue(6.0) == [(Group.TARGETS, 0)]
    b.hello(Group.TARGETS, 0, 7.0)
    b.phase = Phase.DONE
    b.agents[0].alive = False
    b.hello(Group.AGENTS, 0, 7.0)
    assert b.readmit(8.0) == [] and not b.targets[0].alive


def test_realtime_declares_dead_whoever_was_not_heard_for_the_timeout() -> None:
    b = barrier(agents=2)
    b.phase = Phase.RUNNING
    b.heard(Group.AGENTS, 0, 4.0)
    b.heard(Group.TARGETS, 0, 1.0)
    assert b.silent(5.5) == [(Group.AGENTS, 1)]  # heard last at its creation, t = 0
    assert b.silent(6.5) == [(Group.TARGETS, 0)]
    assert b.silent(100.0) == [(Group.AGENTS, 0)] and b.silent(200.0) == []
    assert not b.complete  # realtime has no rounds

"""The simulated radio link: perfect by default, seeded loss and delay as options."""

from array import array

import pytest

from bob_interfaces.randomness import run_key
from bob_interfaces.validation import ParameterError
from bob_sim.scenario.sea import RadioParams
from bob_sim.world.link import LinkLayer

AGENTS = 12
PLACES = [(float(i), 0.0) for i in range(AGENTS)]  # one unit apart on a line


def rows(step: int, senders: range) -> dict[int, array]:
    return {j: array("d", [j, step, 0, 0, 0, 0, 0, 0, 0]) for j in senders}


def run(link: LinkLayer, steps: int) -> list[dict[int, list[tuple[int, int]]]]:
    """Each step's inboxes as (sender, sent step) pairs."""
    inboxes = []
    for t in range(1, steps + 1):
        got = link.deliver(t, rows(t, range(AGENTS)), list(range(AGENTS)), PLACES)
        inboxes.append({i: sorted((int(r[0]), int(r[1])) for r in got[i]) for i in got})
    return inboxes


def test_a_perfect_link_delivers_every_other_buoy_at_once() -> None:
    got = LinkLayer(AGENTS, run_key(1)).deliver(5, rows(5, range(AGENTS)), [0, 3], PLACES)
    assert set(got) == {0, 3}
    assert sorted(int(r[0]) for r in got[3]) == [j for j in range(AGENTS) if j != 3]


def test_loss_drops_about_its_share_and_is_reproducible_from_the_seed() -> None:
    lossy = run(LinkLayer(AGENTS, run_key(1), RadioParams(loss=0.3)), 400)
    delivered = sum(len(inbox) for step in lossy for inbox in step.values())
    sent = 400 * AGENTS * (AGENTS - 1)
    assert 0.67 < delivered / sent < 0.73
    assert all(s == t for step, t in zip(lossy, range(1, 401), strict=True) for i in step for _, s in step[i])
    assert run(LinkLayer(AGENTS, run_key(1), RadioParams(loss=0.3)), 400) == lossy
    assert run(LinkLayer(AGENTS, run_key(2), RadioParams(loss=0.3)), 400) != lossy


def test_delay_is_within_bounds_and_an_inbox_keeps_the_newest_row_of_each_sender() -> None:
    delayed = run(LinkLayer(AGENTS, run_key(3), RadioParams(delay=3)), 300)
    ages = [t - s for t, step in enumerate(delayed, 1) for inbox in step.values() for _, s in inbox]
    assert min(ages) == 0 and max(ages) == 3 and len(set(ages)) == 4
    for step in delayed:
        for i, inbox in step.items():
            senders = [j for j, _ in inbox]
            assert len(senders) == len(set(senders)) and i not in senders


def test_dead_buoys_neither_send_nor_receive() -> None:
    link = LinkLayer(AGENTS, run_key(4))
    got = link.deliver(1, rows(1, range(1, AGENTS)), list(range(1, AGENTS)), PLACES)
    assert 0 not in got and all(int(r[0]) != 0 for inbox in got.values() for r in inbox)


@pytest.mark.parametrize(("loss", "delay"), [(-0.1, 0), (1.5, 0), (float("nan"), 0), (0.0, -1)])
def test_bad_link_settings_are_rejected(loss: float, delay: int) -> None:
    with pytest.raises(ParameterError, match=r"radio\."):
        RadioParams(loss=loss, delay=delay)

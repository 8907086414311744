"""The browser view's server (bob_sim.viewing.server): static files, /info, and the event stream."""

import json
import threading
import time
from urllib.error import HTTPError
from urllib.request import urlopen

import pytest

from bob_sim.viewing.server import Feed, ViewServer


@pytest.fixture
def served():
    feed = Feed({"arena": 10.0, "sensing_radius": 1.0, "source": "test", "title": "a test"})
    server = ViewServer(feed, fps=50.0).start()
    yield feed, server
    server.stop()


def events(url: str, until) -> list[tuple[str, dict]]:
    """The events of the stream at `url` up to the first whose data satisfies `until`."""
    out, name = [], None
    with urlopen(url, timeout=10) as stream:
        while not out or not until(out[-1][1]):
            line = stream.readline().decode().rstrip("\n")
            if line.startswith("event: "):
                name = line[len("event: ") :]
            elif line.startswith("data: "):
                out.append((name, json.loads(line[len("data: ") :])))
    return out


def test_the_page_and_its_files_are_served_on_localhost_only(served) -> None:
    _, server = served
    assert server.url.startswith("http://127.0.0.1:")
    page = urlopen(server.url, timeout=10).read().decode()
    assert 'src="view.js"' in page and 'id="arena"' in page and "http" not in page.replace(server.url, "")
    assert "EventSource" in urlopen(server.url + "view.js", timeout=10).read().decode()
    assert json.loads(urlopen(server.url + "info", timeout=10).read())["title"] == "a test"
    with pytest.raises(HTTPError) as missing:
        urlopen(server.url + "secrets", timeout=10)
    assert missing.value.code == 404


def test_a_client_gets_the_info_then_the_newest_frame_and_every_series_point(served) -> None:
    feed, server = served
    for step in range(1, 6):
        feed.put_frame({"step": step})
        feed.put_metrics(step, step / 10, step / 20)
    got = events(server.url + "events", lambda data: "frame" in data)
    assert got[0] == ("info", feed.info)
    assert got[1][1]["frame"] == {"step": 5}  # the newest frame, not the backlog
    assert [p[0] for p in got[1][1]["series"]] == [1, 2, 3, 4, 5]  # but every series point

    def later() -> None:
        time.sleep(0.3)
        feed.reset()
        feed.put_frame({"step": 1})
        feed.put_metrics(1, 0.5, 0.5)

    threading.Thread(target=later).start()
    done = lambda data: data.get("frame") == {"step": 1} and data["series"][-1:] == [[1, 0.5, 0.5]]  # noqa: E731
    updates = [data for _, data in events(server.url + "events", done)[1:]]
    assert updates[0]["series"][-1] == [5, 0.5, 0.25] and not updates[0]["reset"]
    assert any(u["reset"] for u in updates[1:])
    assert all(len(u["series"]) <= 1 for u in updates[1:])  # after the reset, only the new series

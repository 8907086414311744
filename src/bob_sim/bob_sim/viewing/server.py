"""The browser view's server: the page's static files and a server-sent-event stream, on localhost only.

A source (the live view node, or a bag replay) puts frames and Xi/Theta points into a `Feed`; each
browser connected to `/events` gets an `info` event (arena, rho, counts, source), then `update`
events at most `fps` a second: the newest frame and the series points it has not had yet, with
`reset: true` when a replay starts over. Standard library only (http.server), no dependency.
"""

import json
import threading
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources

STATIC = {"/": ("index.html", "text/html"), "/view.js": ("view.js", "text/javascript"),
          "/view.css": ("view.css", "text/css")}  # fmt: skip
KEEPALIVE_S = 10.0  # a comment line this often keeps idle connections (and dead clients) in check


class Feed:
    """The newest frame and the whole Xi/Theta series, shared between one source and many clients."""

    def __init__(self, info: dict[str, object]) -> None:
        self.info = info
        self.changed = threading.Condition()
        self.frame: dict | None = None
        self.series: list[list[float]] = []  # [step, xi, theta]
        self.version = 0  # bumped on every change
        self.generation = 0  # bumped when a replay starts over
        self.closed = False

    def put_frame(self, frame: dict) -> None:
        with self.changed:
            self.frame = frame
            self._bump()

    def put_metrics(self, step: int, xi: float, theta: float) -> None:
        with self.changed:
            self.series.append([step, xi, theta])
            self._bump()

    def reset(self) -> None:
        with self.changed:
            self.frame, self.series = None, []
            self.generation += 1
            self._bump()

    def close(self) -> None:
        with self.changed:
            self.closed = True
            self._bump()

    def _bump(self) -> None:
        self.version += 1
        self.changed.notify_all()

    def updates(self, fps: float):
        """Yield (reset, frame, new series points) whenever something changed, at most `fps` times a
        second; None after KEEPALIVE_S of quiet; stops when the feed closes."""
        seen, generation, sent = -1, self.generation, 0
        pause = threading.Event()
        while True:
            with self.changed:
                self.changed.wait_for(lambda last=seen: self.version != last or self.closed, timeout=KEEPALIVE_S)
                if self.closed:
                    return
                if self.version == seen:
                    update = None
                else:
                    reset = self.generation != generation
                    if reset:
                        generation, sent = self.generation, 0
                    update = (reset, self.frame, self.series[sent:])
                    seen, sent = self.version, len(self.series)
            yield update
            pause.wait(1.0 / fps)


class ViewServer:
    """Serves the page and the feed at http://127.0.0.1:PORT/ (port 0: a free one) in a thread."""

    def __init__(self, feed: Feed, port: int = 0, fps: float = 20.0) -> None:
        self.feed, self.fps = feed, fps
        self.httpd = ThreadingHTTPServer(("127.0.0.1", port), self._handler())
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, name="view-server", daemon=True)

    @property
    def url(self) -> str:
        host, port = self.httpd.server_address[:2]
        return f"http://{host}:{port}/"

    def start(self) -> "ViewServer":
        self.thread.start()
        return self

    def stop(self) -> None:
        self.feed.close()
        self.httpd.shutdown()
        self.httpd.server_close()

    def _handler(self) -> type[BaseHTTPRequestHandler]:
        server = self

        class Handler(BaseHTTPRequestHandler):
            def do_GET(self) -> None:
                path = self.path.split("?", 1)[0]
                if path in STATIC:
                    name, kind = STATIC[path]
                    self._send(resources.files(__package__).joinpath("static", name).read_bytes(), kind)
                elif path == "/info":
                    self._send(json.dumps(server.feed.info).encode(), "application/json")
                elif path == "/events":
                    self._stream()
                else:
                    self.send_error(HTTPStatus.NOT_FOUND, "the view serves /, /view.js, /view.css, /info, /events")

            def _send(self, body: bytes, kind: str) -> None:
                self.send_response(HTTPStatus.OK)
                self.send_header("Content-Type", f"{kind}; charset=utf-8")
                self.send_header("Content-Length", str(len(body)))
                self.send_header("Cache-Control", "no-store")
                self.end_headers()
                self.wfile.write(body)

            def _stream(self) -> None:
                self.send_response(HTTPStatus.OK)
                self.send_header("Content-Type", "text/event-stream")
                self.send_header("Cache-Control", "no-store")
                self.end_headers()
                try:
                    self._event("info", server.feed.info)
                    for update in server.feed.updates(server.fps):
                        if update is None:
                            self.wfile.write(b": keepalive\n\n")
                        else:
                            reset, frame, series = update
                            self._event("update", {"reset": reset, "frame": frame, "series": series})
                        self.wfile.flush()
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the browser went away

            def _event(self, name: str, data: object) -> None:
                self.wfile.write(f"event: {name}\ndata: {json.dumps(data)}\n\n".encode())

            def log_message(self, *args: object) -> None:
                pass  # no access log on stderr

        return Handler

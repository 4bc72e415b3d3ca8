"""A meshcat server on 127.0.0.1: started here as a subprocess, or an existing one probed.

meshcat binds its zmq socket to 127.0.0.1 but its HTTP/websocket port to every interface;
the server started here binds both to 127.0.0.1 only, and coopik connects to no other.
"""

from __future__ import annotations

import atexit
import queue
import subprocess
import sys
import tempfile
import threading
import time
import urllib.parse

from coopik.exceptions import InputError, VizError

__all__ = ["SERVER_REPLY_TIMEOUT", "SERVER_START_TIMEOUT", "MeshcatServer", "check_local", "probe"]

SERVER_START_TIMEOUT = 20.0  # [s]
SERVER_REPLY_TIMEOUT = 60.0  # [s] a whole scene with meshes can take a few seconds

# Run in a fresh interpreter: meshcat's server, its web server bound to 127.0.0.1 as well.
_SERVER_CODE = r"""
from meshcat.servers.zmqserver import ZMQWebSocketBridge

class LocalBridge(ZMQWebSocketBridge):
    def make_app(self):
        app = super().make_app()
        listen = app.listen
        app.listen = lambda port, **kwargs: listen(port, address="127.0.0.1", **kwargs)
        return app

bridge = LocalBridge(host="127.0.0.1")
print("zmq_url=" + bridge.zmq_url, flush=True)
print("web_url=" + bridge.web_url, flush=True)
bridge.run()
"""


def check_local(zmq_url: str) -> None:
    """Raise :class:`InputError` unless ``zmq_url`` points to this machine."""
    host = urllib.parse.urlparse(zmq_url).hostname
    if host not in ("127.0.0.1", "localhost"):
        raise InputError(f"zmq_url must point to a meshcat server on 127.0.0.1, got {zmq_url!r}", name="zmq_url")


def probe(zmq_url: str, timeout: float = 5.0) -> None:
    """Ask the server at ``zmq_url`` for its URL, or raise :class:`VizError` after ``timeout``.

    meshcat's own client waits forever for a server that is not there.
    """
    import zmq

    socket = zmq.Context.instance().socket(zmq.REQ)
    socket.setsockopt(zmq.LINGER, 0)
    try:
        socket.connect(zmq_url)
        socket.send(b"url")
        if not socket.poll(int(timeout * 1000)):
            raise VizError(
                f"no meshcat server answers at {zmq_url} (start one with meshcat-server, or pass zmq_url=None)"
            )
        socket.recv()
    finally:
        socket.close()


class MeshcatServer:
    """A meshcat server subprocess on 127.0.0.1, stopped by :meth:`close` or at exit.

    Attributes:
        zmq_url: where clients send commands (``tcp://127.0.0.1:PORT``).
        web_url: the page a browser opens (``http://127.0.0.1:PORT/static/``).

    Raises:
        VizError: the server did not start within :data:`SERVER_START_TIMEOUT`, or exited.
    """

    def __init__(self) -> None:
        self._log = tempfile.TemporaryFile()
        self.proc = subprocess.Popen(
            [sys.executable, "-u", "-c", _SERVER_CODE],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=self._log,
            start_new_session=True,  # a Ctrl-C meant for the caller's loop should not kill it first
        )
        lines: queue.Queue[str] = queue.Queue()

        def read() -> None:
            for raw in self.proc.stdout:  # type: ignore[union-attr]
                lines.put(raw.decode("utf-8", "replace").strip())

        self._reader = threading.Thread(target=read, daemon=True)
        self._reader.start()
        found: dict[str, str] = {}
        deadline = time.monotonic() + SERVER_START_TIMEOUT
        while len(found) < 2:
            try:
                line = lines.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                self.close()
                raise VizError(f"the meshcat server did not start within {SERVER_START_TIMEOUT:.0f} s") from None
            for key in ("zmq_url", "web_url"):
                if line.startswith(key + "="):
                    found[key] = line.split("=", 1)[1]
            if self.proc.poll() is not None and len(found) < 2:
                err = self._stderr()
                self.close()
                raise VizError(f"the meshcat server exited with status {self.proc.returncode}: {err}")
        self.zmq_url, self.web_url = found["zmq_url"], found["web_url"]
        atexit.register(self.close)

    def _stderr(self) -> str:
        self._log.seek(0)
        return self._log.read().decode("utf-8", "replace").strip()[-2000:]

    def close(self) -> None:
        """Stop the server (at once if it does not stop within 5 s) and release its pipes."""
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._reader.join(timeout=2)  # it ends at the pipe's EOF; then the pipe can close
        if self.proc.stdout is not None:
            self.proc.stdout.close()
        self._log.close()
        atexit.unregister(self.close)

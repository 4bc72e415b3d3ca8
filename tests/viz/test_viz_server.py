"""Tests of coopik.viz.server: only servers on this machine, and none that does not answer."""

from __future__ import annotations

import socket
import time

import pytest

from coopik.exceptions import InputError, VizError
from coopik.viz.server import check_local, probe


def test_only_local_zmq_urls_are_accepted():
    check_local("tcp://127.0.0.1:6000")
    check_local("tcp://localhost:6000")
    with pytest.raises(InputError, match="127.0.0.1") as caught:
        check_local("tcp://192.0.2.1:6000")
    assert caught.value.name == "zmq_url"


def test_probe_gives_up_on_a_port_where_no_server_answers():
    with socket.socket() as s:  # a port free a moment ago: nobody serves there
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    t0 = time.monotonic()
    with pytest.raises(VizError, match="no meshcat server answers"):
        probe(f"tcp://127.0.0.1:{port}", timeout=0.2)
    assert time.monotonic() - t0 < 5.0

"""
The page server against clients that misbehave, with the websockets library as the client.

Time bounds are liveness bounds only: each wait would pass in well under a second.
"""

import asyncio
import itertools
import json
import threading
import urllib.request

from dragon_viewer.page_server import MAX_CLIENT_MESSAGE_BYTES, PageServer, STREAM_PATH
import pytest
from websockets.asyncio.client import connect
from websockets.exceptions import ConnectionClosed

LIVENESS_S = 30.0
PAGE = b'<!DOCTYPE html><html><body>dragon</body></html>'


class CountingSource:
    """A new text on every call: the frame number, so a client can tell frames keep coming."""

    def __init__(self):
        self._count = itertools.count()
        self._lock = threading.Lock()

    def __call__(self):
        with self._lock:
            n = next(self._count)
        return n, json.dumps({'live': True, 'n': n})


@pytest.fixture
def server():
    page = PageServer(PAGE, CountingSource(), port=0, rate_hz=50.0)
    page.start()
    yield page
    page.stop()


def stream_url(server):
    return 'ws://127.0.0.1:%d%s' % (server.port, STREAM_PATH)


async def frames(server, count):
    async with connect(stream_url(server)) as ws:
        return [json.loads(await asyncio.wait_for(ws.recv(), LIVENESS_S))['n']
                for _ in range(count)]


def test_page_is_served_and_unknown_paths_are_404(server):
    with urllib.request.urlopen(server.url, timeout=LIVENESS_S) as answer:
        assert answer.status == 200 and answer.read() == PAGE
        assert answer.headers['Content-Type'].startswith('text/html')
    with pytest.raises(urllib.error.HTTPError) as error:
        urllib.request.urlopen(server.url + 'nothing', timeout=LIVENESS_S)
    assert error.value.code == 404
    error.value.close()


def test_frames_arrive_in_order(server):
    got = asyncio.run(frames(server, 5))
    assert got == sorted(got) and len(set(got)) == 5


def test_misbehaving_clients_disturb_nobody(server):
    async def scenario():
        good = await connect(stream_url(server))
        first = json.loads(await asyncio.wait_for(good.recv(), LIVENESS_S))['n']
        # 1. garbage, text and binary, then one message over the limit: only its own end.
        garbage = await connect(stream_url(server))
        await garbage.send('{{{ not json')
        await garbage.send(b'\xff\x00\x13binary')
        await garbage.send(b'x' * (4 * MAX_CLIENT_MESSAGE_BYTES))
        with pytest.raises(ConnectionClosed):
            for _ in range(10000):
                await asyncio.wait_for(garbage.recv(), LIVENESS_S)
        # 2. a client that never reads (its frames pile up only on its own socket).
        silent = await connect(stream_url(server))
        # 3. a client that goes away mid-stream without a closing handshake.
        rude = await connect(stream_url(server))
        await asyncio.wait_for(rude.recv(), LIVENESS_S)
        rude.transport.abort()
        # The good client still gets fresh frames, and a new client is served.
        later = [json.loads(await asyncio.wait_for(good.recv(), LIVENESS_S))['n']
                 for _ in range(20)]
        assert later[0] > first and later == sorted(later)
        assert len(await frames(server, 3)) == 3
        await good.close()
        silent.transport.abort()   # it never reads, so it would never see a closing frame
    asyncio.run(scenario())
    assert server.dropped_client_messages >= 2
    with urllib.request.urlopen(server.url, timeout=LIVENESS_S) as answer:
        assert answer.read() == PAGE


def test_port_in_use_is_a_clear_error(server):
    other = PageServer(PAGE, CountingSource(), port=server.port)
    with pytest.raises(RuntimeError, match='cannot serve the page'):
        other.start()

"""
The viewer's own page: one ``websockets`` server for the page and its live stream (no rclpy).

``GET /`` answers the self-contained page (HTML + JS, no CDN: it works offline); ``/stream`` is
a WebSocket on which the server pushes the newest scene text (see ``scene``) whenever it changed,
at most ``rate_hz`` times a second. The ``websockets`` library speaks the protocol and answers
the plain HTTP request through its ``process_request`` hook, so nothing of HTTP or WebSocket is
written by hand here.

Every client is served by its own coroutine and sees only the newest text (a slow client skips
frames, never queues them). Clients have nothing to say: whatever one sends is read and dropped
(a message over ``MAX_CLIENT_MESSAGE_BYTES`` closes that connection), and a client that goes away
mid-stream ends only its own coroutine. The server runs an asyncio loop on a thread of its own.

>>> server = PageServer(b'<html></html>', lambda: (0, '{"live": false}'), port=0)
>>> server.start().startswith('http://127.0.0.1:')
True
>>> server.stop()
"""

import asyncio
import http
import threading

from websockets.asyncio.server import serve
from websockets.datastructures import Headers
from websockets.exceptions import ConnectionClosed
from websockets.http11 import Response

from .ports import DEFAULT_PORTS, HOST

__all__ = ['PageServer', 'STREAM_PATH']

STREAM_PATH = '/stream'
MAX_CLIENT_MESSAGE_BYTES = 4096
START_TIMEOUT_S = 10.0
# A client that stopped reading never sees our closing frame: do not wait for it long.
CLOSE_TIMEOUT_S = 1.0


class PageServer:
    """
    Serve ``page`` (bytes, HTML) on ``/`` and the texts of ``source`` on ``/stream``.

    source: callable returning (sequence number, text), called from the server's thread; a new
    sequence number means a new text to push.
    """

    def __init__(self, page, source, host=HOST, port=DEFAULT_PORTS[1], rate_hz=20.0):
        if not rate_hz > 0.0:
            raise ValueError('rate_hz must be > 0, got %r' % (rate_hz,))
        self._page = bytes(page)
        self._source = source
        self.host, self.port = host, port
        self._period_s = 1.0 / rate_hz
        self._loop = None
        self._thread = None
        self._stopped = None
        self._ready = threading.Event()
        self._error = None
        self.clients = 0
        self.dropped_client_messages = 0

    @property
    def url(self):
        """Return the page's address."""
        return 'http://%s:%d/' % (self.host, self.port)

    def start(self):
        """Start serving on a thread of its own; return the URL. RuntimeError if it cannot."""
        self._thread = threading.Thread(target=self._run, name='page_server', daemon=True)
        self._thread.start()
        if not self._ready.wait(START_TIMEOUT_S) or self._error is not None:
            raise RuntimeError('cannot serve the page on %s:%s: %s'
                               % (self.host, self.port, self._error or 'no start'))
        return self.url

    def stop(self):
        """Close every connection and the listening socket; wait for the thread."""
        if self._loop is not None and self._stopped is not None:
            self._loop.call_soon_threadsafe(self._stopped.set)
        if self._thread is not None:
            self._thread.join(START_TIMEOUT_S)

    def _run(self):
        try:
            asyncio.run(self._main())
        except Exception as error:  # noqa: B902  reported to start(), which raises it
            self._error = error
            self._ready.set()

    async def _main(self):
        self._loop = asyncio.get_running_loop()
        self._stopped = asyncio.Event()
        async with serve(self._stream, self.host, self.port, process_request=self._http,
                         max_size=MAX_CLIENT_MESSAGE_BYTES, ping_interval=5.0,
                         ping_timeout=20.0, close_timeout=CLOSE_TIMEOUT_S) as server:
            self.port = server.sockets[0].getsockname()[1]
            self._ready.set()
            await self._stopped.wait()

    def _http(self, connection, request):
        """Answer plain HTTP (the page); None lets a WebSocket upgrade of /stream go on."""
        path = request.path.split('?', 1)[0]
        if path == STREAM_PATH and 'upgrade' in request.headers.get('Connection', '').lower():
            return None
        if path in ('/', '/index.html'):
            headers = Headers([('Content-Type', 'text/html; charset=utf-8'),
                               ('Content-Length', str(len(self._page))),
                               ('Cache-Control', 'no-store')])
            return Response(http.HTTPStatus.OK.value, 'OK', headers, self._page)
        return connection.respond(http.HTTPStatus.NOT_FOUND, 'not found: try / or %s (WebSocket)'
                                  % STREAM_PATH)

    async def _drain(self, websocket):
        try:
            async for _ in websocket:
                self.dropped_client_messages += 1
        except ConnectionClosed:   # too big a message, or the client vanished: its end only
            pass

    async def _stream(self, websocket):
        self.clients += 1
        reader = asyncio.ensure_future(self._drain(websocket))
        last = None
        try:
            while not reader.done():
                seq, text = self._source()
                if seq != last:
                    await websocket.send(text)
                    last = seq
                await asyncio.wait([reader], timeout=self._period_s)
        except ConnectionClosed:
            pass
        finally:
            reader.cancel()
            self.clients -= 1

"""
One service of the graph through one rclpy client: a call with a bound, its first answer kept.

``ServiceCaller.call(request, timeout_s)`` waits for the server (within the bound), sends the
request and waits for the answer, in the calling thread (the host's executor completes the
future). What it hides: rmw_fastrtps drops the answer to a brand-new client's request when the
server has not yet matched the client's response reader (it waits 100 ms for the match:
"client will not receive response"); the request was served, the answer lost. The client sees
the server's endpoints before the server has necessarily seen its own, so a brand-new client
first waits ``SETTLE_S`` after the server appeared. Then, until a client has had its first
answer, a request left unanswered ``resend_s`` is sent again (then after twice as long, at most
``MAX_RESENDS`` times) and the first answer of any copy is taken, the others forgotten. Once a
client has had an answer it never sends a request again: a silence then is a timeout, never a
retry. The price: a first request that takes the server longer than ``resend_s`` is computed
once more (the planner serves the copy after the first); ``resend_s=None`` turns copies off.

The call ends with ``DragonError`` for a refusal (``success: false``: the node's message),
``DragonTimeout`` at its bound, ``DragonUnavailable`` when the server is not there, goes away
for ``GONE_S`` during the call (a node stopped or killed: DDS says so at once for a stop, after
its lease, 20 s in Fast DDS, for a kill -9), or the client is closed.
"""

import threading
import time

from dragon_ros.graph_names import SERVICE_QUEUE
from rclpy.qos import qos_profile_services_default, QoSProfile


from .errors import DragonError, DragonTimeout, DragonUnavailable
from .hosts import STALL_S

__all__ = ['GONE_S', 'MAX_RESENDS', 'POLL_S', 'ServiceCaller', 'SETTLE_S', 'wait_for_any',
           'wait_ready']

#: A server not seen for this long (s) during a call has gone away.
GONE_S = 1.0
#: A brand-new client's first request waits this long (s) after the server appeared.
SETTLE_S = 0.25
MAX_RESENDS = 2
POLL_S = 0.05


def wait_ready(is_ready, deadline, host, what):
    """Wait until ``is_ready()`` (or the deadline: DragonUnavailable naming ``what``)."""
    while not is_ready():
        if not host.ok():
            raise DragonUnavailable('the client is closed', what)
        if time.monotonic() >= deadline:
            raise DragonUnavailable('no server of %s in the graph (is it up, in this ROS '
                                    'domain and namespace?)' % what, what)
        time.sleep(POLL_S)


def wait_for_any(futures, arrived, deadline, is_ready, host, what, tick=None):
    """
    Wait until one of ``futures`` is done; return it.

    ``arrived`` (an Event) is set by the futures' done callbacks; ``is_ready()`` says whether
    the server is still in the graph; ``tick(now)`` may append to ``futures`` (a resend).
    DragonTimeout at ``deadline``; DragonUnavailable when the server is gone for ``GONE_S``,
    the client is closed, or the executor runs none of the client's work (``STALL_S``).
    """
    # Whether the executor runs the client's work at all (the caller's node: something must
    # spin it, and not only in the thread that is waiting here).
    stall, probed = host.task(lambda: None)[1], time.monotonic()
    timeout_s, gone_since = deadline - probed, None
    while True:
        done = next((f for f in futures if f.done()), None)
        if done is not None:
            return done
        now = time.monotonic()
        if now >= deadline:
            raise DragonTimeout('no answer within %.3g s' % max(timeout_s, 0.0), what)
        if not host.ok():
            raise DragonUnavailable('the client is closed', what)
        if is_ready():
            gone_since = None
        elif gone_since is None:
            gone_since = now
        elif now - gone_since >= GONE_S:
            raise DragonUnavailable('the server went away during the call', what)
        if not stall.is_set() and now - probed >= STALL_S:
            raise DragonUnavailable(host.stalled(), what)
        if tick is not None:
            tick(now)
        arrived.wait(POLL_S)
        arrived.clear()


#: The clients' QoS: the services default, as deep as the servers' queues (``SERVICE_QUEUE``).
SERVICE_QOS = QoSProfile(history=qos_profile_services_default.history, depth=SERVICE_QUEUE,
                         reliability=qos_profile_services_default.reliability,
                         durability=qos_profile_services_default.durability)


class ServiceCaller:
    """Calls of one service (``name`` its last name component) on ``host``'s node."""

    def __init__(self, host, name, srv_type, path):
        self.host, self.name, self.path = host, name, path
        # As deep as the servers' queues: answers to many calls in flight are all kept.
        self.client = host.node.create_client(srv_type, path, callback_group=host.group,
                                              qos_profile=SERVICE_QOS)
        self.answered = False   # whether this client ever had an answer (no resend after it)
        self.ready_at = None    # when this client first saw the server
        self.sent = 0           # requests sent, copies included
        self.resends = 0        # copies sent because a first answer did not come

    def call(self, request, timeout_s, resend_s):
        """Send ``request``; return the successful response (DragonError otherwise)."""
        deadline = time.monotonic() + timeout_s
        wait_ready(self.is_ready, deadline, self.host, self.name)
        if not self.answered:
            time.sleep(max(0.0, min(self.ready_at + SETTLE_S, deadline) - time.monotonic()))
        arrived = threading.Event()
        futures = [self._send(request, arrived)]
        resend_at = [time.monotonic() + resend_s if resend_s else None]

        def tick(now):
            if (resend_at[0] is not None and now >= resend_at[0] and not self.answered
                    and len(futures) <= MAX_RESENDS):
                futures.append(self._send(request, arrived))
                self.resends += 1
                resend_at[0] = now + resend_s * 2 ** (len(futures) - 1)
        try:
            done = wait_for_any(futures, arrived, deadline, self.is_ready,
                                self.host, self.name, tick)
            return self._answer(done)
        finally:
            for future in futures:
                if not future.done():
                    self.client.remove_pending_request(future)

    def is_ready(self):
        """Whether the server is in the graph now (the first time is kept: ``ready_at``)."""
        ready = self.client.service_is_ready()
        if ready and self.ready_at is None:
            self.ready_at = time.monotonic()
        return ready

    def _send(self, request, arrived):
        future = self.client.call_async(request)
        future.add_done_callback(lambda _: arrived.set())
        self.sent += 1
        return future

    def _answer(self, future):
        """Return the response of a done future, or raise the refusal as DragonError."""
        self.answered = True
        if future.exception() is not None:
            raise DragonError('the call failed: %r' % (future.exception(),), self.name)
        response = future.result()
        if not response.success:
            raise DragonError(response.message or 'refused without a reason', self.name)
        return response

    def destroy(self):
        """Destroy the rclpy client on the host's node."""
        self.host.node.destroy_client(self.client)

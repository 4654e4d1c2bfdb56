"""
The one exception type of the client, and its kinds.

Every way a call can fail raises ``DragonError``: the node refused the request (``success:
false``; ``message`` is the node's own reason, naming the field and its range), no answer
within the call's bound (``DragonTimeout``), the server is not there or went away during the
call, or the client was closed (``DragonUnavailable``), a goal was cancelled
(``DragonCanceled``, with the best result so far). Catch ``DragonError`` for all of them.

>>> error = DragonError('pitch must be 0 (= 0.55 m) or in [0.05, 10] m', 'coil_in_limit')
>>> str(error), error.message, error.service
('coil_in_limit: pitch must be 0 (= 0.55 m) or in [0.05, 10] m', \
'pitch must be 0 (= 0.55 m) or in [0.05, 10] m', 'coil_in_limit')
>>> isinstance(DragonTimeout('no answer within 1 s'), DragonError)
True
"""

__all__ = ['DragonCanceled', 'DragonError', 'DragonTimeout', 'DragonUnavailable']


class DragonError(RuntimeError):
    """
    A call of the graph did not give its answer.

    ``message``: the node's reason (a refusal) or the client's (a timeout, a server gone);
    ``service``: the service or action called (its last name component), or None.
    """

    def __init__(self, message, service=None):
        super().__init__('%s: %s' % (service, message) if service else message)
        self.message = message
        self.service = service


class DragonTimeout(DragonError):
    """No answer within the call's time bound (``timeout_s``)."""


class DragonUnavailable(DragonError):
    """The server is not in the graph, went away during the call, or the client is closed."""


class DragonCanceled(DragonError):
    """A goal ended cancelled; ``result`` is the best result it had (or None)."""

    def __init__(self, message, service=None, result=None):
        super().__init__(message, service)
        self.result = result

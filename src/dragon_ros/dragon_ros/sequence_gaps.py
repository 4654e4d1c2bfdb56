"""
Messages a subscriber never received, from the publishers' sequence numbers (no rclpy here).

Every DDS writer numbers its samples 1, 2, 3...; rmw_fastrtps hands the number to rclpy as
``publication_sequence_number`` in the message info of a (raw) subscription. A number skipped
between two received ones is a message this reader lost (a reliable writer whose history was
full overwrote it before the reader acknowledged it, e.g. a stalled recorder); numbers below the
first received one were published before the reader got any (before it started, or lost to
discovery at start-up, unless the writer kept them for late joiners).

rclpy does not give the writer's GID, so the writers of one topic are told apart by their
numbering: each writer is a *stream* whose numbers rise by one; a number that continues no
stream continues the closest one below it (a gap) or, when every stream is at or above it,
starts a new stream (a second or restarted publisher, numbering from 1 again). With one
publisher per topic at a time, as in the graph, this is exact.
"""

from dataclasses import dataclass, field
import json

__all__ = ['GapTracker', 'TopicGaps', 'MAX_STREAMS']

# Writers remembered per topic (restarted publishers leave streams that never continue).
MAX_STREAMS = 16


@dataclass
class TopicGaps:
    """Per topic: messages lost between received ones, in how many gaps; before the first."""

    lost: int = 0
    gaps: int = 0
    before_first: int = 0
    received: int = 0
    publishers: int = 0
    _last: list = field(default_factory=list, repr=False)   # newest number of each stream

    def observe(self, number):
        """Account for one received message with publication sequence number ``number``."""
        self.received += 1
        if number in (None, 0) or number < 0:
            return   # the rmw gave no number: nothing can be said
        streams = self._last
        if number - 1 in streams:
            streams[streams.index(number - 1)] = number
            return
        below = [last for last in streams if last < number]
        if below:
            # The closest stream behind it: the numbers in between never arrived.
            last = max(below)
            self.lost += number - last - 1
            self.gaps += 1
            streams[streams.index(last)] = number
            return
        # A writer not seen before (or restarted): what it numbered earlier did not reach us.
        self.publishers += 1
        self.before_first += number - 1
        streams.append(number)
        del streams[:-MAX_STREAMS]

    def as_dict(self):
        """Plain values for metadata and diagnostics."""
        return {'lost': self.lost, 'gaps': self.gaps, 'before_first': self.before_first,
                'received': self.received, 'publishers': self.publishers}


class GapTracker:
    """TopicGaps for every topic; ``report()`` is the JSON the recorder keeps in the bag."""

    def __init__(self):
        self.topics = {}

    def observe(self, topic, number):
        """Account for one message of ``topic`` (see TopicGaps.observe)."""
        gaps = self.topics.get(topic)
        if gaps is None:
            gaps = self.topics[topic] = TopicGaps()
        gaps.observe(number)

    def lost(self):
        """Messages lost between received ones, over every topic."""
        return sum(g.lost for g in self.topics.values())

    def report(self):
        """JSON text: {topic: {lost, gaps, before_first, received, publishers}}, sorted."""
        return json.dumps({topic: gaps.as_dict() for topic, gaps in sorted(self.topics.items())},
                          sort_keys=True)

"""
A growing MCAP file kept terminated: every chunk goes out followed by a footer (no rclpy here).

rosbags' MCAP writer puts the footer only at close, so a writer killed mid-run would leave a
file no reader opens. ``FooterKeeper`` wraps the writer's ``close_chunk``: the chunk, its
message indexes and a bare footer (no summary section: readers then scan the data) go to the
file in one write, and the position steps back over the footer, so the next chunk (or the
summary at close) replaces it. Hand-written because no MCAP writer of rosbags or mcap keeps a
file terminated while it grows. Only a kill inside that one write (a few ms per flush) leaves
a file that needs ``terminate``; a write the disk refuses (full) is taken back at once
(``FooterKeeper.take_back``): the file then ends after its last complete chunk, terminated.
"""

from io import BytesIO
import os

__all__ = ['FooterKeeper', 'MCAP_MAGIC', 'retire', 'terminate', 'unterminated']

MCAP_MAGIC = b'\x89MCAP0\r\n'
# Footer record (opcode 0x02, 20-byte body) with no summary section: readers then scan the data.
BARE_FOOTER = b'\x02' + (20).to_bytes(8, 'little') + bytes(20) + MCAP_MAGIC


def unterminated(path):
    """Whether the MCAP file at ``path`` does not end with the magic (its writer died)."""
    with open(path, 'rb') as stream:
        stream.seek(0, 2)
        if stream.tell() < 2 * len(MCAP_MAGIC):
            return True
        stream.seek(-len(MCAP_MAGIC), 2)
        return stream.read() != MCAP_MAGIC


def terminate(path):
    """Cut an unterminated MCAP file after its last complete record and close it with a footer."""
    with open(path, 'r+b') as stream:
        data = stream.read()
        if not data.startswith(MCAP_MAGIC):
            raise ValueError('%s is not an MCAP file' % path)
        end = offset = len(MCAP_MAGIC)
        while offset + 9 <= len(data):
            length = int.from_bytes(data[offset + 1:offset + 9], 'little')
            if offset + 9 + length > len(data) or data[offset] in (0x00, 0x02):
                break
            offset += 9 + length
            end = offset
        stream.seek(end)
        stream.truncate()
        stream.write(BARE_FOOTER)


class _OffsetBuffer:
    """A BytesIO that reports positions as the file's (where its bytes will land)."""

    def __init__(self, base):
        self._base = base
        self._buffer = BytesIO()

    def write(self, data):
        return self._buffer.write(data)

    def tell(self):
        return self._base + self._buffer.tell()

    def getvalue(self):
        return self._buffer.getvalue()


class FooterKeeper:
    """
    Keep a growing MCAP file of rosbags' McapWriter terminated after every chunk it writes.

    ``on_chunk()`` is called after each chunk reached the kernel. Every write goes through the
    file descriptor at a known position (``end``: where the footer starts), so a write that
    fails part-way (ENOSPC) can be taken back (``take_back``) to exactly the file as it was.
    """

    def __init__(self, storage, on_chunk):
        self._storage = storage
        self._close_chunk = storage.close_chunk
        self._on_chunk = on_chunk
        self._path = storage.path
        storage.bio.flush()   # the header, still in the file object's buffer
        #: Where the footer starts: the end of the last complete record in the file.
        self.end = storage.bio.tell()
        storage.close_chunk = self.close_chunk
        self._terminate(b'')   # the header alone already makes an (empty) readable file

    def _terminate(self, data):
        file = self._storage.bio
        fd, block = file.fileno(), data + BARE_FOOTER
        written = 0
        while written < len(block):
            written += os.pwrite(fd, block[written:], self.end + written)
        self.end += len(data)
        file.seek(self.end)   # the writer's own writes (the summary at close) land here

    def close_chunk(self):
        """Write the pending chunk, then the footer, in one write (see the class docstring)."""
        file = self._storage.bio
        self._storage.bio = buffer = _OffsetBuffer(self.end)
        try:
            self._close_chunk()
        finally:
            self._storage.bio = file
        self._terminate(buffer.getvalue())
        self._on_chunk()

    def take_back(self):
        """
        Cut the file back to its last complete chunk and its footer, after a refused write.

        The footer's bytes were on disk before the write began, so rewriting them in place
        needs no new space; everything after them is freed. The writer's file object is
        retired first (``retire``): nothing it still buffers can reach the file afterwards.
        """
        retire(self._storage.bio)
        with open(self._path, 'r+b') as stream:
            os.ftruncate(stream.fileno(), self.end + len(BARE_FOOTER))
            os.pwrite(stream.fileno(), BARE_FOOTER, self.end)


def retire(file):
    """
    Close a file object whose buffer must never reach its file (a write the disk refused).

    Its descriptor is pointed at /dev/null first, so the flush that closing makes (or the
    garbage collector's, later) writes nowhere.
    """
    if file.closed:
        return
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, file.fileno())
    finally:
        os.close(null)
    try:
        file.close()
    except OSError:
        pass

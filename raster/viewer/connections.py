"""The viewer's sockets, bounded: at most a cap open at once, the idlest closed first, nothing logged per socket.

`Gate(cap)` stands between asyncio's listening socket and aiohttp: `gate.protocol(handler)`
wraps the aiohttp RequestHandler (an asyncio.Protocol) of one accepted socket and passes every
call on to it. The gate keeps the open sockets in order of their last activity (a byte
received). When a socket arrives and `cap` are open, it closes (aborts) the idlest one that is
not held: an untrusted one first (no request with the token yet: half-sent requests, idle
keep-alives, other users' probes), else a trusted one between requests; only when every open
socket is held (a tab's WebSocket) is the new one closed instead. So a flood of idle or
half-open connections, which the server's request timeout ends anyway (aiohttp's keepalive
timeout, from the socket's start or its last response), cannot keep a real user out, and the
server never runs out of file descriptors for them.

  gate.trust(transport)    a request on this socket carried the token
  gate.hold(transport)     a context manager: the socket serves a tab's WebSocket, never closed by the gate
  gate.close_idlest()      close the idlest socket not held (when accept() fails for want of descriptors)

`connection_cap()` is the cap for this process: half the file descriptors its limit
(RLIMIT_NOFILE) leaves free, at most MAX_CONNECTIONS. The first time the cap is reached, one
line says so on stderr (through `say`); refusals are counted in `gate.closed`, never logged one
by one.
"""

import asyncio
import contextlib
import os
import sys

MAX_CONNECTIONS = 512  # sockets at once: a tab uses one WebSocket and a few short requests
MIN_CONNECTIONS = 8


def connection_cap():
    """The most sockets this process should hold open at once (see the module docstring)."""
    try:
        import resource
        soft, _ = resource.getrlimit(resource.RLIMIT_NOFILE)
    except (ImportError, OSError, ValueError):
        return MAX_CONNECTIONS
    if soft == resource.RLIM_INFINITY:
        return MAX_CONNECTIONS
    try:
        in_use = len(os.listdir("/proc/self/fd"))
    except OSError:
        in_use = 64  # a guess where /proc is not there
    return max(MIN_CONNECTIONS, min(MAX_CONNECTIONS, (soft - in_use) // 2))


def _say(text):
    print(text, file=sys.stderr, flush=True)


class _Socket:
    __slots__ = ("transport", "trusted", "held")

    def __init__(self, transport):
        self.transport, self.trusted, self.held = transport, False, 0


class Gate:
    """The open sockets, at most `cap` (see the module docstring)."""

    def __init__(self, cap, say=_say):
        self.cap = cap
        self.say = say
        self.closed = 0  # sockets closed to stay within the cap
        self._open = {}  # transport -> _Socket, least recently active first (a dict keeps insertion order)
        self._said = False

    def __len__(self):
        return len(self._open)

    def protocol(self, handler):
        """The protocol for one accepted socket: `handler` (aiohttp's) behind the gate."""
        return _Guarded(self, handler)

    def trust(self, transport):
        entry = self._open.get(transport)
        if entry is not None:
            entry.trusted = True

    @contextlib.contextmanager
    def hold(self, transport):
        entry = self._open.get(transport)
        if entry is not None:
            entry.held += 1
        try:
            yield
        finally:
            if entry is not None:
                entry.held -= 1

    def close_idlest(self):
        """Close the idlest socket not held, untrusted ones first; returns whether one was closed."""
        victim = None
        for entry in self._open.values():
            if entry.held:
                continue
            if not entry.trusted:
                victim = entry
                break
            victim = victim or entry
        if victim is None:
            return False
        self._forget(victim.transport)
        victim.transport.abort()
        self.closed += 1
        return True

    # ------------------------------------------------------------ called by _Guarded

    def _admit(self, transport):
        """Whether a new socket may be served (closing the idlest to make room)."""
        if len(self._open) >= self.cap:
            if not self._said:
                self._said = True
                self.say(f"raster view: {self.cap} connections are open at once (the most this server holds); "
                         "the idlest are closed to admit new ones (said once)")
            if not self.close_idlest():
                self.closed += 1
                return False
        self._open[transport] = _Socket(transport)
        return True

    def _active(self, transport):
        entry = self._open.pop(transport, None)
        if entry is not None:
            self._open[transport] = entry  # now the most recently active

    def _forget(self, transport):
        self._open.pop(transport, None)


class _Guarded(asyncio.Protocol):
    """One socket's protocol: the gate's bookkeeping, then aiohttp's RequestHandler."""

    def __init__(self, gate, handler):
        self._gate, self._handler, self._transport = gate, handler, None

    def connection_made(self, transport):
        if not self._gate._admit(transport):
            transport.abort()  # connection_lost follows; the handler never saw the socket
            return
        self._transport = transport
        self._handler.connection_made(transport)

    def data_received(self, data):
        if self._transport is not None:
            self._gate._active(self._transport)
            self._handler.data_received(data)

    def eof_received(self):
        return self._handler.eof_received() if self._transport is not None else False

    def connection_lost(self, exc):
        if self._transport is not None:
            self._gate._forget(self._transport)
            self._handler.connection_lost(exc)

    def pause_writing(self):
        if self._transport is not None:
            self._handler.pause_writing()

    def resume_writing(self):
        if self._transport is not None:
            self._handler.resume_writing()

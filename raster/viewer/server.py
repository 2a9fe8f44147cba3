"""The viewer's web server (aiohttp): the page, its two static files and one WebSocket per tab.

  GET /           static/index.html; needs ?token=TOKEN
  GET /viewer.js, /viewer.css   the page's script and style (the package's own files, nothing else)
  GET /ws         the WebSocket (protocol.py); needs ?token=TOKEN and, from a browser, an Origin of this server

TOKEN is random per server (secrets.token_urlsafe), printed in the URL as
Jupyter does, so another local user or a web page cannot open or drive the
view; the browser is started on a redirect file only its owner can read
(browser.py), never with the token on its command line. Every request must
name this server in its Host header, exactly (against DNS rebinding):
127.0.0.1, localhost or [::1], or the --host it listens on, with the port it
listens on (any name, with that port, for a server on every interface:
0.0.0.0, ::); anything else is 403 with the reason. Every response carries a
Content-Security-Policy allowing only this server, and no Referer leaves the
page.

Sockets are bounded (connections.py): at most connection_cap() at once, the
idlest untrusted one closed to admit a new one, a tab's WebSocket never; a
socket must deliver a whole request within REQUEST_TIMEOUT of opening or of its
last response, or it is closed. Running out of file descriptors in accept() is
said once on stderr, not once a second with a traceback.

Each tab is a Session with its own ViewState and FrameRenderer. Frames are
rendered off the event loop, in one worker thread shared by all tabs (raster's
parallel loops use every core anyway), newest state first: a frame is sent only
once the page has acknowledged the previous one (`ack`, or ACK_TIMEOUT without
one), so when the browser falls behind, the states in between are never
rendered and only the newest frame is sent. While the user drags (messages with
"preview": true) frames are JPEG, at the largest of PREVIEW_SCALES of the full
size whose predicted cost (measured per pixel on this tab's earlier frames) fits
PREVIEW_BUDGET; once REFINE_DELAY passes with no motion, a full-size frame of the
pixels themselves follows ("raw": RGBA8, lossless, nothing to encode or decode). Whether a frame is a preview is decided by the motion state
(set by a preview message, ended by the refine timer or a change that is not a
preview), so the order of frames does not depend on how busy the machine is.

`ViewerServer.start(host, port)` returns the URL and `stop()` closes every tab;
`ServerThread` runs one on a background thread (tests, notebooks);
`serve(...)` is `raster view`'s: it prints the URL, opens the browser and runs
until SIGINT or SIGTERM.
"""

import asyncio
import concurrent.futures
import contextlib
import hmac
import ipaddress
import logging
import os
import re
import secrets
import signal
import sys
import threading
import time
import traceback
from collections import deque
from importlib import resources
from urllib.parse import urlsplit

from aiohttp import WSCloseCode, WSMsgType, web
from aiohttp.http_exceptions import HttpProcessingError

import raster

from .browser import open_browser as _open_browser
from .connections import Gate, connection_cap
from .frames import SAMPLES_AVAILABLE, FrameRenderer, encoded, with_alpha
from .protocol import MESSAGES, MessageError, pack_binary, parse
from .scenewriter import scene_toml
from .state import ViewState

STATIC_FILES = {"viewer.js": "text/javascript", "viewer.css": "text/css"}
LOOPBACK_NAMES = ("127.0.0.1", "localhost", "[::1]")  # the names a request may give (and the --host's)
WILDCARD_HOSTS = ("", "0.0.0.0", "::")  # listening on every interface: any name, with the port
REQUEST_TIMEOUT = 10.0  # seconds for a socket to send a whole request, from its start or its last response
BACKLOG = 64  # sockets the kernel queues unaccepted; asyncio accepts up to this many at a time
PREVIEW_SCALES = (1.0, 0.5, 0.25)
PREVIEW_BUDGET = 1 / 60  # seconds for a frame while dragging (render + encode): one display frame
REFINE_DELAY = 0.15  # seconds without motion before the full-size frame
ACK_TIMEOUT = 2.0  # a page that stops acknowledging still gets a frame this often
MAX_FRAME_MESSAGE = 1 << 20  # aiohttp closes a tab sending more; protocol.parse refuses > 64 KiB politely
MOTION = ("orbit", "pan", "zoom")  # changes answered with a "state" message only once the motion stops
assert set(MOTION) <= set(MESSAGES)


class _ClientErrors(logging.Filter):
    """Drops aiohttp's report (with a traceback) of each request it could not parse: the client's error,
    answered 400, which anyone who can connect could otherwise repeat into a flood on stderr. Counted in
    `dropped`; every other record (a fault of the server's) passes."""

    def __init__(self):
        super().__init__()
        self.dropped = 0

    def filter(self, record):
        if record.exc_info and isinstance(record.exc_info[1], HttpProcessingError):
            self.dropped += 1
            return False
        return True


HTTP_LOG = logging.getLogger("raster.viewer.http")  # aiohttp's server log for the viewer's connections
CLIENT_ERRORS = _ClientErrors()
HTTP_LOG.addFilter(CLIENT_ERRORS)


def is_loopback(host):
    """Whether the listening address `host` is this machine's only (an address in 127.0.0.0/8 or ::1, or
    localhost)."""
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def _url_host(host):
    if host in ("", "0.0.0.0"):
        return "127.0.0.1"
    if host == "::":
        return "[::1]"
    return f"[{host}]" if ":" in host else host


_AUTHORITY = re.compile(r"(\[[0-9a-f:.]+\]|[a-z0-9._-]+)(?::([0-9]+))?")


def host_names(host):
    """The names a request's Host header may give for a server listening on `host` (None: any name)."""
    if host in WILDCARD_HOSTS:
        return None
    return frozenset(LOOPBACK_NAMES) | {_url_host(host).lower()}


def host_allowed(header, names, port):
    """Whether the Host header value `header` names this server: one of `names` (None: any) and `port`, written
    as a browser writes it (no port only for port 80)."""
    match = _AUTHORITY.fullmatch(header.lower())
    if match is None:
        return False
    name, given = match[1], match[2]
    return (names is None or name in names) and (given == str(port) if given is not None else port == 80)


class Session:
    """One tab: its WebSocket, view state and frames (see the module docstring)."""

    def __init__(self, server, ws):
        self.server = server
        self.ws = ws
        self.state = ViewState(server.template, server.size, SAMPLES_AVAILABLE)
        self.frames = FrameRenderer()
        self.wake = asyncio.Event()
        self.seq = 0
        self.in_flight = None  # the seq of the frame sent and not yet acknowledged
        self.sent_version, self.sent_full = -1, False
        self.moving = False  # a preview message came and the refine timer has not fired since
        self.refine = None  # that timer
        self.input = None  # the newest "input" number of the page's messages handled
        self.render_cost = self.jpeg_cost = None  # seconds per pixel
        self.sent_at = deque(maxlen=256)
        self.state_sent = None  # the version of the last "state" message

    async def run(self):
        await self.send_state()
        renderer = asyncio.create_task(self.render_loop())
        try:
            async for message in self.ws:
                if message.type == WSMsgType.TEXT:
                    await self.handle(message.data)
                elif message.type == WSMsgType.BINARY:
                    await self.error("binary messages are not accepted; send JSON text", None)
        finally:
            if self.refine is not None:
                self.refine.cancel()
            renderer.cancel()
            with contextlib.suppress(asyncio.CancelledError, ConnectionError):
                await renderer

    async def send_json(self, value):
        if not self.ws.closed:
            await self.ws.send_json(value)

    async def send_state(self):
        self.state_sent = self.state.version
        await self.send_json({**self.state.describe(), "input": self.input})

    async def error(self, text, kind):
        await self.send_json({"type": "error", "message": text, "in": kind})

    async def handle(self, text):
        loop = asyncio.get_running_loop()
        try:
            message = parse(text)
        except MessageError as exc:
            await self.error(str(exc), None)
            if exc.input is not None:  # a page's message, refused: the state it leaves is as it was
                self.input = exc.input
                await self.send_state()
            return
        kind = message["type"]
        if message["input"] is not None:
            self.input = message["input"]
        if kind == "ack":
            return self.acknowledged(message["seq"])
        try:
            if kind == "save_image":
                return await self.save_image()
            if kind == "save_scene":
                return await self.send_json({"type": "file", "filename": f"{self.file_name()}-view.toml",
                                             "mime": "application/toml", "text": scene_toml(self.state)})
            if kind == "mesh":
                await loop.run_in_executor(None, self.state.prepare, message)
            self.state.apply(message)
        except (MessageError, raster.RasterError) as exc:
            await self.error(str(exc), kind)
            return await self.send_state()  # the page shows the state as it is
        except Exception as exc:  # a bug: report it, keep serving
            traceback.print_exc()
            return await self.error(f"internal error: {type(exc).__name__}: {exc}", kind)
        self.motion(message["preview"])
        if kind not in MOTION:
            await self.send_state()
        self.wake.set()

    def file_name(self):
        """The input's name for a downloaded file: no control characters or path separators."""
        return "".join(c if c.isprintable() and c not in "/\\" else "_" for c in self.state.template.name)

    def motion(self, preview):
        """A change came: a preview one starts (or continues) the motion, which ends REFINE_DELAY after the
        last; any other ends it at once."""
        if self.refine is not None:
            self.refine.cancel()
            self.refine = None
        self.moving = preview
        if preview:
            self.refine = asyncio.get_running_loop().call_later(self.server.refine_delay, self.motion_stopped)

    def motion_stopped(self):
        self.refine = None
        self.moving = False
        self.wake.set()

    def acknowledged(self, seq):
        """The page has shown frame `seq` (or stopped answering for ACK_TIMEOUT): the next may be sent."""
        if seq == self.in_flight:
            self.in_flight = None
            self.wake.set()

    def preview_scale(self):
        if self.render_cost is None:
            return PREVIEW_SCALES[1]
        pixels = self.state.width * self.state.height
        for scale in PREVIEW_SCALES:
            if (self.render_cost + (self.jpeg_cost or 0.0)) * pixels * scale * scale <= self.server.preview_budget:
                return scale
        return PREVIEW_SCALES[-1]

    def _render(self, spec, fmt):
        """Render thread: the frame's bytes and its render and encode times."""
        start = time.perf_counter()
        frame = self.frames.render(spec)
        rendered = time.perf_counter()
        data = encoded(frame, spec.aov, spec.alpha, fmt)
        return data, rendered - start, time.perf_counter() - rendered

    async def render_loop(self):
        loop = asyncio.get_running_loop()
        while True:
            await self.wake.wait()
            self.wake.clear()
            if self.in_flight is not None:
                continue
            moving = self.moving
            if self.sent_version == self.state.version and (self.sent_full or moving):
                continue
            scale = self.preview_scale() if moving else 1.0
            version, handled, full = self.state.version, self.input, (self.state.width, self.state.height)
            fmt = "jpeg" if moving else "raw"
            try:
                spec = self.state.frame_spec(scale)
                data, render_s, encode_s = await loop.run_in_executor(self.server.executor, self._render, spec, fmt)
            except raster.RasterError as exc:  # e.g. zoomed out beyond the coordinates raster supports
                self.sent_version, self.sent_full = version, True
                await self.error(str(exc), "render")
                continue
            pixels = spec.width * spec.height
            self.render_cost = render_s / pixels
            if fmt == "jpeg":
                self.jpeg_cost = encode_s / pixels
            now = time.perf_counter()
            self.sent_at.append(now)
            self.seq += 1
            self.in_flight = self.seq
            loop.call_later(self.server.ack_timeout, self.acknowledged, self.seq)
            header = dict(kind="frame", seq=self.seq, width=spec.width, height=spec.height,
                          full_width=full[0], full_height=full[1], format=fmt,
                          render_ms=render_s * 1e3, encode_ms=encode_s * 1e3,
                          fps=sum(1 for t in self.sent_at if now - t < 1.0), triangles=spec.triangles,
                          input_t=spec.input_time, preview=moving, aov=spec.aov,
                          alpha=with_alpha(spec.aov, spec.alpha), version=version, input=handled)
            await self.ws.send_bytes(pack_binary(header, data))
            self.sent_version, self.sent_full = version, not moving
            if not moving and self.state_sent != version:
                await self.send_state()  # the camera as the motion left it

    async def save_image(self):
        loop = asyncio.get_running_loop()
        spec = self.state.frame_spec()
        data, _, _ = await loop.run_in_executor(self.server.executor, self._render, spec, "png")
        header = dict(kind="file", filename=f"{self.file_name()}.png", mime="image/png",
                      width=spec.width, height=spec.height)
        await self.ws.send_bytes(pack_binary(header, data))


class _RenderThread(concurrent.futures.ThreadPoolExecutor):
    """The one render thread, knowing whether it is running something (`busy`): at a stop, a render in
    progress (most often a first compile: seconds, minutes on a busy machine) cannot be interrupted."""

    def __init__(self):
        super().__init__(1, thread_name_prefix="raster-view-render")
        self._lock = threading.Lock()
        self._running = 0

    def submit(self, fn, /, *args, **kwargs):
        return super().submit(self._counted, fn, args, kwargs)

    def _counted(self, fn, args, kwargs):
        with self._lock:
            self._running += 1
        try:
            return fn(*args, **kwargs)
        finally:
            with self._lock:
                self._running -= 1

    @property
    def busy(self):
        with self._lock:
            return self._running > 0


class ViewerServer:
    """Serves one Template to any number of tabs (see the module docstring)."""

    def __init__(self, template, *, size=None, token=None, preview_budget=PREVIEW_BUDGET,
                 refine_delay=REFINE_DELAY, ack_timeout=ACK_TIMEOUT, request_timeout=REQUEST_TIMEOUT,
                 max_connections=None):
        self.template = template
        self.size = size  # (width, height) fixed by --width/--height, or None to follow the window
        self.token = token or secrets.token_urlsafe(24)
        self.preview_budget = preview_budget
        self.refine_delay = refine_delay
        self.ack_timeout = ack_timeout
        self.request_timeout = request_timeout
        self.max_connections = max_connections  # None: connection_cap() when started
        self.gate = None
        self.accept_failures = 0  # accept() out of file descriptors
        self.sessions = set()
        self.executor = _RenderThread()
        folder = resources.files(__package__) / "static"
        self._files = {name: (folder / name).read_bytes() for name in ("index.html", *STATIC_FILES)}
        self._runner = self._listener = self._loop = None
        self._previous_handler = None
        self.url = None
        self.port = None
        self.names = frozenset(LOOPBACK_NAMES)

    def application(self):
        app = web.Application(middlewares=[self._guard])
        app.router.add_get("/", self._page)
        for name in STATIC_FILES:
            app.router.add_get("/" + name, self._static)
        app.router.add_get("/ws", self._websocket)
        app.on_response_prepare.append(self._headers)
        return app

    async def start(self, host="127.0.0.1", port=0):
        """Listen on host:port (0: a free port); returns the URL with the token."""
        loop = self._loop = asyncio.get_running_loop()
        self.names = host_names(host)
        self._runner = web.AppRunner(self.application(), handle_signals=False, access_log=None,
                                     keepalive_timeout=self.request_timeout, logger=HTTP_LOG)
        await self._runner.setup()
        self.gate = Gate(self.max_connections or connection_cap())
        requests = self._runner.server
        self._previous_handler = loop.get_exception_handler()
        loop.set_exception_handler(self._loop_exception)
        try:
            self._listener = await loop.create_server(lambda: self.gate.protocol(requests()), host, port,
                                                      backlog=BACKLOG)
        except BaseException:
            loop.set_exception_handler(self._previous_handler)
            await self._runner.cleanup()
            raise
        self.port = self._listener.sockets[0].getsockname()[1]
        self.url = f"http://{_url_host(host)}:{self.port}/?token={self.token}"
        # Compile (or load from Numba's cache) the pipeline while the browser starts.
        self.executor.submit(FrameRenderer().render, ViewState(self.template).frame_spec(0.1))
        return self.url

    async def stop(self):
        if self._listener is not None:
            self._listener.close()
        for session in list(self.sessions):
            await session.ws.close(code=WSCloseCode.GOING_AWAY, message=b"the viewer stopped")
        if self._runner is not None:
            await self._runner.cleanup()
        if self._loop is not None:
            self._loop.set_exception_handler(self._previous_handler)
        self.executor.shutdown(wait=False, cancel_futures=True)

    def _loop_exception(self, loop, context):
        if context.get("message") == "socket.accept() out of system resource":
            # asyncio tries again in a second; an idle socket closed now frees a descriptor for it
            self.accept_failures += 1
            self.gate.close_idlest()
            if self.accept_failures == 1:
                error = context.get("exception")
                print(f"raster view: cannot accept connections: {getattr(error, 'strerror', None) or error}; "
                      "closing idle ones (said once)", file=sys.stderr, flush=True)
            return
        if self._previous_handler is not None:
            self._previous_handler(loop, context)
        else:
            loop.default_exception_handler(context)

    @web.middleware
    async def _guard(self, request, handler):
        given = request.headers.getall("Host", [])
        if len(given) != 1 or not host_allowed(given[0], self.names, self.port):
            names = ", ".join(f"{name}:{self.port}" for name in sorted(self.names)) if self.names else \
                f"any name with port {self.port}"
            shown = repr(given[0][:60]) if len(given) == 1 else f"{len(given)} Host headers"
            raise web.HTTPForbidden(text=f"raster view answers only to Host {names}; this request gives {shown}")
        return await handler(request)

    async def _headers(self, request, response):
        response.headers["Cache-Control"] = "no-store"
        response.headers["Referrer-Policy"] = "no-referrer"
        response.headers["X-Content-Type-Options"] = "nosniff"
        response.headers["Content-Security-Policy"] = (
            f"default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; "
            f"connect-src 'self' ws://{request.host}; frame-ancestors 'self'; base-uri 'none'; form-action 'none'")

    def _require_token(self, request):
        given = request.query.get("token", "").encode("utf-8", "surrogateescape")
        if not hmac.compare_digest(given, self.token.encode("ascii")):
            raise web.HTTPForbidden(text="raster view: open the URL it printed, with its ?token=...")
        self.gate.trust(request.transport)

    async def _page(self, request):
        self._require_token(request)
        return web.Response(body=self._files["index.html"], content_type="text/html", charset="utf-8")

    async def _static(self, request):
        name = request.path.lstrip("/")
        return web.Response(body=self._files[name], content_type=STATIC_FILES[name], charset="utf-8")

    async def _websocket(self, request):
        self._require_token(request)
        origin = request.headers.get("Origin")
        if origin is not None and urlsplit(origin).netloc != request.host:
            raise web.HTTPForbidden(text=f"raster view: a WebSocket from {origin!r} is not allowed")
        ws = web.WebSocketResponse(max_msg_size=MAX_FRAME_MESSAGE, heartbeat=30.0)
        await ws.prepare(request)
        session = Session(self, ws)
        self.sessions.add(session)
        try:
            with self.gate.hold(request.transport):
                await session.run()
        except ConnectionError:
            pass  # the tab went away mid-frame
        finally:
            self.sessions.discard(session)
        return ws


class ServerThread:
    """A ViewerServer on its own event loop in a daemon thread; `stop()` (or leaving a `with`) ends it."""

    def __init__(self, template, host="127.0.0.1", port=0, **options):
        self.server = ViewerServer(template, **options)
        self._loop = asyncio.new_event_loop()
        self._started = threading.Event()
        self._error = None
        self._thread = threading.Thread(target=self._run, args=(host, port), daemon=True, name="raster-view")
        self._thread.start()
        self._started.wait()
        if self._error is not None:
            raise self._error

    @property
    def url(self):
        return self.server.url

    def _run(self, host, port):
        asyncio.set_event_loop(self._loop)
        try:
            self._loop.run_until_complete(self.server.start(host, port))
        except BaseException as exc:
            self._error = exc
            self._started.set()
            return
        self._started.set()
        self._loop.run_forever()
        self._loop.run_until_complete(self.server.stop())
        self._loop.close()

    def stop(self):
        if self._thread.is_alive():
            self._loop.call_soon_threadsafe(self._loop.stop)
            self._thread.join()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()


def serve(template, host="127.0.0.1", port=0, size=None, open_browser=True, out=sys.stdout):
    """Run the viewer until SIGINT or SIGTERM: print the URL, open the browser on a redirect to it; returns 0.

    `raster view`'s main loop: when it stops while a render is still running (a first compile), it ends the
    process at once (status 0) rather than let the interpreter's exit wait for that thread; Numba writes each
    compiled kernel to its cache whole (a temporary file renamed), so what was compiled is kept."""
    server = ViewerServer(template, size=size)

    async def main():
        url = await server.start(host, port)
        print(f"raster view: serving {template.name} at {url}", file=out, flush=True)
        print("raster view: press Ctrl-C to stop", file=out, flush=True)
        # the browser gets a file that redirects to the URL: a command line is readable by every local user
        redirect = _open_browser(url) if open_browser else None
        try:
            stopping = asyncio.Event()
            loop = asyncio.get_running_loop()
            for signum in (signal.SIGINT, signal.SIGTERM):
                loop.add_signal_handler(signum, stopping.set)
            await stopping.wait()
            print("raster view: stopping", file=out, flush=True)
            await server.stop()
        finally:
            if redirect is not None:
                redirect.remove()

    asyncio.run(main())
    if server.executor.busy:
        print("raster view: stopped; the render in progress (a first compile) was left unfinished", file=out,
              flush=True)
        sys.stderr.flush()
        os._exit(0)
    return 0

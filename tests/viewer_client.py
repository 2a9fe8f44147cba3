"""A test's browser tab without a browser: the viewer's WebSocket protocol driven from asyncio (aiohttp's client).

`Tab(url)` connects with the URL's token, acknowledges every frame as the page
does, and keeps the newest "state". `change(**message)` sends a message and
returns the version the change will be drawn at; `still(version)` waits for
the full-size lossless frame of that version (or later) and returns its header
and pixels (RGB, or RGBA for a scene rendered with alpha); `save_scene()` the
saved scene's text. Every wait is for a message the server sends in answer
(a state of the version, a frame of it), never for a length of time; the
timeouts only end a test that would otherwise hang. Expected images come from
raster.render of scenes the tests build with the public API, never from the
viewer.
"""

import asyncio
import json

import aiohttp
import numpy as np

from raster.viewer.protocol import unpack_binary
from raster.viewer.server import MOTION

# Seconds before a wait is taken for a hang. Only a guard, never what a test waits for: the first frame of a
# fresh install waits for Numba to compile the renderer, which took 217 s on this 2-core machine while other
# work shared it (about 10 s when idle).
TIMEOUT = 600.0


def ws_url(url, token=True):
    base, _, query = url.partition("/?")
    return base.replace("http://", "ws://") + "/ws" + ("?" + query if token else "")


class Tab:
    def __init__(self, url, ack=True):
        self.url = url
        self.ack = ack
        self.state = None
        self.errors = []
        self.frames = []  # headers of every frame received
        self.files = []

    async def __aenter__(self):
        self.http = aiohttp.ClientSession()
        self.ws = await self.http.ws_connect(ws_url(self.url))
        await self.next("state")
        return self

    async def __aexit__(self, *exc):
        await self.ws.close()
        await self.http.close()

    async def send(self, **message):
        await self.ws.send_str(json.dumps(message))

    async def send_text(self, text):
        await self.ws.send_str(text)

    async def next(self, kind, timeout=TIMEOUT):
        """The next message of `kind` ("state", "error", "file", "frame" or "image", or a tuple of them); returns
        (header, payload) for binary ones, the dict for text ones. Frames on the way are acknowledged and
        recorded."""
        kinds = (kind,) if isinstance(kind, str) else kind
        while True:
            message = await asyncio.wait_for(self.ws.receive(), timeout)
            if message.type == aiohttp.WSMsgType.TEXT:
                value = json.loads(message.data)
                if value["type"] == "state":
                    self.state = value
                elif value["type"] == "error":
                    self.errors.append(value)
                elif value["type"] == "file":
                    self.files.append(value)
                if value["type"] in kinds:
                    return value
            elif message.type == aiohttp.WSMsgType.BINARY:
                header, payload = unpack_binary(message.data)
                if header["kind"] == "frame":
                    self.frames.append(header)
                    if self.ack:
                        await self.send(type="ack", seq=header["seq"])
                    if "frame" in kinds:
                        return header, payload
                elif "image" in kinds:
                    return header, payload
            else:
                raise ConnectionError(f"the viewer closed the WebSocket: {message.type} {message.data}")

    async def change(self, **message):
        """Send a change; returns the state version that shows it."""
        version = self.state["version"] + 1
        await self.send(**message)
        if message["type"] in MOTION:
            self.state["version"] = version
        else:
            errors = len(self.errors)
            # states of earlier motions may come first (sent once a motion's full-size frame is out)
            while (await self.next("state"))["version"] < version:
                assert len(self.errors) == errors, f"the change {message} was refused: {self.errors[-1]}"
            assert self.state["version"] == version and len(self.errors) == errors, \
                f"the change {message} was refused: {self.errors[errors:]}"
        return version

    async def save_scene(self):
        """The text of the view's saved scene; raises AssertionError with the server's reason if refused."""
        await self.send(type="save_scene")
        reply = await self.next(("file", "error"))
        assert reply["type"] == "file", f"save_scene was refused: {reply['message']}"
        return reply["text"]

    async def still(self, version=None):
        """(header, (H, W, 3) uint8 pixels, (H, W, 4) with alpha) of the first still frame at `version` or later."""
        version = self.state["version"] if version is None else version
        while True:
            header, payload = await self.next("frame")
            if header["format"] == "raw" and header["version"] >= version:
                return header, decode(header, payload)


def decode(header, payload):
    """A still ("raw") frame's pixels: (H, W, 3) uint8, or (H, W, 4) when its colour has alpha."""
    pixels = np.frombuffer(payload, dtype=np.uint8).reshape(header["height"], header["width"], 4)
    return pixels if header["alpha"] else pixels[..., :3]


def run(coroutine):
    return asyncio.run(coroutine)

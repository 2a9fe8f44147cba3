"""raster view without a browser: the server started on 127.0.0.1 by each test module and stopped after it,
driven through its WebSocket as the page drives it (tests/viewer_client.py). Every frame is compared with
raster.render of a scene the test builds itself with the public API, or with `raster render` of the input
and of the saved scene; the camera moves are checked against their geometric meaning. A few tests run
`raster view` as a real process (URL, token, the browser it starts, Ctrl-C, a flood of idle sockets).
Every wait is for a message or a state (a frame of a version, a state that has handled the input), never
for a length of time."""

import asyncio
import contextlib
import json
import logging
import math
import os
import pathlib
import re
import resource
import signal
import socket
import stat
import subprocess
import sys
import tempfile
import time
import tomllib
import warnings

import aiohttp
import imageio.v3 as iio
import numpy as np
import pytest

import raster
from scenes import shaded_sphere
from assets import (BOX, BOX_FACES, write_colored_ply, write_face_colored_ply, write_three_meshes_glb,
                    write_two_material_obj)
from raster.cli import main as raster_main
from raster.viewer.browser import RedirectFile
from raster.viewer.connections import Gate
from raster.viewer.inputs import open_input
from raster.viewer.protocol import MAX_MESSAGE, MESSAGES, MessageError, parse
from raster.viewer.server import ServerThread, host_allowed, host_names
from viewer_client import Tab, run, ws_url

ROOT = pathlib.Path(__file__).resolve().parent.parent
SPHERE2 = ROOT / "scenes" / "shaded_sphere2.toml"
KNOT = ROOT / "scenes" / "models" / "knot.obj"
WIDTH, HEIGHT = 160, 120


@pytest.fixture(scope="module")
def server():
    with ServerThread(open_input(str(SPHERE2)), refine_delay=0.03) as running:
        yield running


def expected_scene(width=WIDTH, height=HEIGHT, shading="phong", model="blinn-phong", light=None, eye=(0, 0, 1.5),
                   mesh=None, **material):
    """shaded_sphere2.toml built with the API, its orthographic extents widened to width / height."""
    return shaded_sphere("true", shading, width, height, model, light, eye, mesh, **material)


async def opened(url, width=WIDTH, height=HEIGHT, **options):
    tab = await Tab(url, **options).__aenter__()
    await tab.change(type="resize", width=width, height=height)
    return tab


# ---------------------------------------------------------------- access

def test_the_page_and_the_websocket_need_the_token(server):
    base = server.url.split("/?")[0]

    async def scenario():
        async with aiohttp.ClientSession() as http:
            page = await http.get(server.url)
            assert page.status == 200 and 'src="viewer.js"' in await page.text()
            assert "connect-src 'self'" in page.headers["Content-Security-Policy"]
            for url in (base + "/", base + "/?token=wrong", base + "/?token=" + server.server.token[:-1]):
                assert (await http.get(url)).status == 403, url
            for name in ("viewer.js", "viewer.css"):
                assert (await http.get(f"{base}/{name}")).status == 200
            for path in ("/index.html", "/static/viewer.js", "/../protocol.py", "/%2e%2e/server.py", "/favicon.ico"):
                assert (await http.get(base + path)).status == 404, path
            with pytest.raises(aiohttp.WSServerHandshakeError) as refused:
                await http.ws_connect(ws_url(server.url, token=False))
            assert refused.value.status == 403
            with pytest.raises(aiohttp.WSServerHandshakeError) as refused:
                await http.ws_connect(ws_url(server.url) + "x")
            assert refused.value.status == 403
            # another web page's script cannot use the token-bearing URL either
            port = server.server.port
            for origin in ("http://evil.example", f"http://127.attacker.example:{port}", "null",
                           f"http://127.0.0.1:{port + 1 if port < 65535 else port - 1}",
                           f"http://127.0.0.1.attacker.example:{port}"):
                with pytest.raises(aiohttp.WSServerHandshakeError) as refused:
                    await http.ws_connect(ws_url(server.url), origin=origin)
                assert refused.value.status == 403, origin
            # a DNS-rebound name for 127.0.0.1 is not this server's name
            rebound = await http.get(server.url, headers={"Host": "attacker.example"})
            assert rebound.status == 403
    run(scenario())


def _request(port, hosts, path="/", address="127.0.0.1"):
    """(status, body) of `GET path` sent byte for byte with one Host line per item of `hosts` (none: HTTP/1.0
    without a Host), so that no client library tidies the header first."""
    version = "HTTP/1.1" if hosts else "HTTP/1.0"
    head = f"GET {path} {version}\r\n" + "".join(f"Host: {h}\r\n" for h in hosts) + "Connection: close\r\n\r\n"
    with socket.create_connection((address, port), timeout=30) as connection:
        connection.sendall(head.encode("latin-1"))
        data = b""
        while chunk := connection.recv(65536):
            data += chunk
    status, _, rest = data.partition(b"\r\n")
    return int(status.split()[1]), rest.partition(b"\r\n\r\n")[2].decode("utf-8", "replace")


# A DNS-rebound name, a look-alike, another loopback spelling, another port: none is this server's name.
REFUSED_HOSTS = ["127.attacker.example:{port}", "127.0.0.1.attacker.example:{port}", "127.0.0.1.nip.io:{port}",
                 "localhost.attacker.example:{port}", "attacker.example:{port}", "localhost.:{port}",
                 "127.0.0.2:{port}", "127.1:{port}", "2130706433:{port}", "0x7f.0.0.1:{port}", "0.0.0.0:{port}",
                 "[::ffff:127.0.0.1]:{port}", "[0:0:0:0:0:0:0:1]:{port}", "::1:{port}", "127.0.0.1:{other}",
                 "localhost:{other}", "[::1]:{other}", "127.0.0.1:0{port}", "127.0.0.1:+{port}", "127.0.0.1",
                 "localhost", "[::1]", "127.0.0.1:", "localhost:{port}:{port}", "user@localhost:{port}",
                 "localhost:{port}/x", "[::1]{port}", "127.0.0.1:{port}0", ""]
ACCEPTED_HOSTS = ["127.0.0.1:{port}", "localhost:{port}", "LocalHost:{port}", "[::1]:{port}"]


def test_only_requests_naming_this_server_and_its_port_are_answered(server, caplog):
    port, token = server.server.port, server.server.token
    fill = dict(port=port, other=port + 1 if port < 65535 else port - 1)
    for path in (f"/?token={token}", "/viewer.js"):
        for host in ACCEPTED_HOSTS:
            status, _ = _request(port, [host.format(**fill)], path)
            assert status == 200, (host, path)
        for host in REFUSED_HOSTS:
            status, body = _request(port, [host.format(**fill)], path)
            assert status in (400, 403), (host, path, status)
            if status == 403:  # refused by raster (400: aiohttp's parser refused the header first)
                assert "answers only to Host" in body and len(body) < 400, (host, body)
        assert _request(port, [f"127.0.0.1:{port}", f"attacker.example:{port}"], path)[0] in (400, 403)
        assert _request(port, [], path)[0] == 403  # HTTP/1.0 without a Host

    async def websocket(host):
        async with aiohttp.ClientSession() as http:
            try:
                async with http.ws_connect(ws_url(server.url), headers={"Host": host}):
                    return 101
            except aiohttp.WSServerHandshakeError as refused:
                return refused.status

    for host in ("127.attacker.example:{port}", "localhost:{other}", "127.0.0.2:{port}"):
        assert run(websocket(host.format(**fill))) == 403, host
    assert run(websocket(f"127.0.0.1:{port}")) == 101
    assert run(websocket(f"localhost:{port}")) == 101  # another of its names (no Origin: not a browser)
    # nothing logged for any of them: a client's bad request is answered, not reported with a traceback
    assert [r for r in caplog.records if r.levelno >= logging.WARNING] == []


def _malformed_requests(port):
    host = f"Host: 127.0.0.1:{port}\r\n"
    return {"a 100 kB header": f"GET / HTTP/1.1\r\n{host}X-Big: {'a' * 100_000}\r\n\r\n",
            "a 100 kB path": f"GET /{'a' * 100_000} HTTP/1.1\r\n{host}\r\n",
            "5,000 headers": f"GET / HTTP/1.1\r\n{host}" + "".join(f"X-{i}: v\r\n" for i in range(5000)) + "\r\n",
            "not HTTP": "BREW / HTCPCP/1.0\r\n\r\n",
            "a TLS hello": "\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03" + "\x00" * 50,
            "a negative length": f"GET / HTTP/1.1\r\n{host}Content-Length: -5\r\n\r\n",
            "a bad chunk": f"POST / HTTP/1.1\r\n{host}Transfer-Encoding: chunked\r\n\r\nzz\r\n"}


def test_malformed_and_oversized_requests_get_400_and_nothing_is_logged(server, caplog, capfd):
    port = server.server.port

    def status_of(request):
        with socket.create_connection(("127.0.0.1", port), timeout=30) as connection:
            connection.sendall(request.encode("latin-1"))
            return connection.recv(64).split(b"\r\n")[0]

    replies = {name: status_of(request) for name, request in _malformed_requests(port).items()}
    for _ in range(20):  # repeated, as a flood would: still nothing on stderr
        status_of(_malformed_requests(port)["not HTTP"])

    async def scenario():
        async with Tab(server.url) as tab:
            return (await tab.still(await tab.change(type="resize", width=WIDTH, height=HEIGHT)))[1]

    pixels = run(scenario())
    for name, reply in replies.items():
        assert reply.split()[1:2] == [b"400"], (name, reply)
    assert [r for r in caplog.records if r.levelno >= logging.WARNING] == []
    err = capfd.readouterr().err
    assert "Traceback" not in err and "Error handling request" not in err, err[-2000:]
    np.testing.assert_array_equal(pixels, raster.render(expected_scene(), WIDTH, HEIGHT).color)


def test_the_host_names_follow_the_address_listened_on():
    names = host_names("127.0.0.2")
    assert host_allowed("127.0.0.2:8000", names, 8000) and host_allowed("127.0.0.1:8000", names, 8000)
    assert not host_allowed("127.0.0.3:8000", names, 8000) and not host_allowed("127.0.0.2:8001", names, 8000)
    assert host_allowed("[::1]:9", host_names("::1"), 9) and not host_allowed("[::2]:9", host_names("::1"), 9)
    assert host_allowed("viewer.example:8000", host_names("viewer.example"), 8000)
    assert not host_allowed("viewer.example.attacker.example:8000", host_names("viewer.example"), 8000)
    for wildcard in ("0.0.0.0", "::", ""):  # every interface: any name, but still the port
        assert host_allowed("workstation.lan:8000", host_names(wildcard), 8000)
        assert not host_allowed("workstation.lan:8001", host_names(wildcard), 8000)
    assert host_allowed("localhost", host_names("127.0.0.1"), 80)  # a browser leaves out port 80
    # and a server on 127.0.0.2 answers to its own address, not to the other loopback ones it does not name
    with ServerThread(open_input("sphere"), host="127.0.0.2") as other:
        port = other.server.port
        assert _request(port, [f"127.0.0.2:{port}"], f"/?token={other.server.token}", "127.0.0.2")[0] == 200
        assert _request(port, [f"127.0.0.3:{port}"], f"/?token={other.server.token}", "127.0.0.2")[0] == 403


def _redirect_target(text):
    refresh = re.search(r'<meta http-equiv="refresh" content="0;url=([^"]+)">', text)
    return refresh and refresh[1].replace("&amp;", "&")


def test_the_redirect_file_is_private_and_redirects_to_the_url():
    url = "http://127.0.0.1:8123/?token=abc-DEF_123&x=<'\">"
    redirect = RedirectFile(url)
    try:
        folder, path = os.stat(redirect.folder), os.stat(redirect.path)
        assert stat.S_IMODE(folder.st_mode) == 0o700 and stat.S_IMODE(path.st_mode) == 0o600
        assert folder.st_uid == path.st_uid == os.getuid() and stat.S_ISREG(path.st_mode)
        assert redirect.uri == pathlib.Path(redirect.path).as_uri() and "token" not in redirect.uri
        text = pathlib.Path(redirect.path).read_text()
        assert "<'\"" not in text  # the URL is escaped in the page
        assert _redirect_target(text) == url.replace("<", "&lt;").replace(">", "&gt;").replace("'", "&#x27;") \
            .replace('"', "&quot;")
    finally:
        redirect.remove()
    assert not os.path.exists(redirect.folder)
    plain = RedirectFile("http://127.0.0.1:8123/?token=abc")  # a URL raster prints: nothing to escape
    try:
        assert _redirect_target(pathlib.Path(plain.path).read_text()) == "http://127.0.0.1:8123/?token=abc"
    finally:
        plain.remove()


def test_the_redirect_file_is_private_whatever_the_umask_and_in_the_runtime_folder(tmp_path, monkeypatch):
    runtime = tmp_path / "runtime"
    runtime.mkdir(mode=0o700)
    for folder, umask in ((runtime, 0), (tmp_path / "missing", 0o002), (None, 0)):
        if folder is None:
            monkeypatch.delenv("XDG_RUNTIME_DIR", raising=False)
        else:
            monkeypatch.setenv("XDG_RUNTIME_DIR", str(folder))
        previous = os.umask(umask)  # 0: every file made readable by all, unless raster says otherwise
        try:
            redirect = RedirectFile("http://127.0.0.1:8123/?token=abc")
        finally:
            os.umask(previous)
        try:
            where = pathlib.Path(redirect.folder).parent
            # in $XDG_RUNTIME_DIR when it is a folder, else the temporary folder
            assert where == (runtime if folder == runtime else pathlib.Path(tempfile.gettempdir())), (folder, where)
            assert stat.S_IMODE(os.stat(redirect.folder).st_mode) == 0o700, (folder, umask)
            assert stat.S_IMODE(os.stat(redirect.path).st_mode) == 0o600, (folder, umask)
        finally:
            redirect.remove()
        assert not os.path.exists(redirect.folder)


def _processes_whose_command_line_holds(text):
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                if text.encode() in pathlib.Path(f"/proc/{entry}/cmdline").read_bytes():
                    found.append(int(entry))
            except OSError:
                pass  # ended meanwhile
    return found


def test_the_browser_is_started_on_the_redirect_file_never_with_the_token(tmp_path):
    record = tmp_path / "browser-arguments.json"
    fake = tmp_path / "fake-browser"
    # The fake browser records its command line and copies the file it was given while the server runs.
    fake.write_text(f"#!{sys.executable}\nimport json, shutil, sys, urllib.parse\n"
                    "path = urllib.parse.unquote(urllib.parse.urlsplit(sys.argv[1]).path)\n"
                    f"shutil.copy(path, {str(tmp_path / 'seen.html')!r})\n"
                    f"open({str(record) + '.tmp'!r}, 'w').write(json.dumps(sys.argv))\n"
                    f"import os; os.rename({str(record) + '.tmp'!r}, {str(record)!r})\n")
    fake.chmod(0o700)
    env = dict(os.environ, BROWSER=str(fake))
    process = subprocess.Popen([sys.executable, "-m", "raster", "view", "sphere", "--port", "0"], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = process.stdout.readline()
        url = re.search(r"(http://127\.0\.0\.1:\d+/\?token=([\w-]{20,}))", line)
        assert url, line
        token = url[2]
        deadline = time.monotonic() + 60
        while not record.exists():  # the state waited for: the fake browser has run
            assert time.monotonic() < deadline and process.poll() is None, "the browser was not started"
            time.sleep(0.05)
        arguments = json.loads(record.read_text())
        redirect = pathlib.Path(arguments[1].removeprefix("file://"))
        # the browser's command line holds a file, and no process's command line holds the token
        assert len(arguments) == 2 and arguments[1].startswith("file:///") and token not in arguments[1]
        assert _processes_whose_command_line_holds(token) == []
        assert stat.S_IMODE(redirect.stat().st_mode) == 0o600
        assert stat.S_IMODE(redirect.parent.stat().st_mode) == 0o700 and redirect.stat().st_uid == os.getuid()
        assert _redirect_target((tmp_path / "seen.html").read_text()) == url[1]
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=60)
    finally:
        process.kill() if process.poll() is None else None
    assert process.returncode == 0 and "Traceback" not in err, err
    assert not redirect.exists() and not redirect.parent.exists()  # removed when the server stopped


# ---------------------------------------------------------------- connections

class _Transport:
    def __init__(self, name):
        self.name, self.aborted = name, False

    def abort(self):
        self.aborted = True


class _Handler:
    def __init__(self):
        self.calls = []

    def __getattr__(self, name):
        return lambda *args: self.calls.append(name)


def test_the_gate_closes_the_idlest_untrusted_socket_first_and_never_a_held_one():
    said = []
    gate = Gate(3, say=said.append)
    tab, page, idle, fresh = (_Transport(name) for name in ("tab", "page", "idle", "fresh"))
    protocols = {}
    for transport in (tab, page, idle):
        protocols[transport.name] = gate.protocol(_Handler())
        protocols[transport.name].connection_made(transport)
    gate.trust(tab), gate.trust(page)
    with gate.hold(tab):
        protocols["tab"].data_received(b"x")  # the most recently active, and held
        gate.protocol(_Handler()).connection_made(fresh)  # at the cap: the untrusted idle socket goes first
        assert idle.aborted and not page.aborted and not tab.aborted and len(gate) == 3
        assert said and "said once" in said[0]
        newest = _Transport("newest")
        gate.protocol(_Handler()).connection_made(newest)  # then the untrusted fresh one, though newer than page
        assert fresh.aborted and not page.aborted
        protocols["tab"].data_received(b"y")
        gate.trust(newest)
        later = _Transport("later")
        gate.protocol(_Handler()).connection_made(later)  # all trusted: the idlest one not held (page)
        assert page.aborted and not newest.aborted and not tab.aborted
    gate2 = Gate(1, say=said.append)
    held, refused = _Transport("held"), _Transport("refused")
    gate2.protocol(_Handler()).connection_made(held)
    refused_handler = _Handler()
    with gate2.hold(held):
        protocol = gate2.protocol(refused_handler)
        protocol.connection_made(refused)  # every socket held: the new one is refused, its handler never told
        protocol.data_received(b"GET / HTTP/1.1\r\n")
        protocol.connection_lost(None)
    assert refused.aborted and not held.aborted and refused_handler.calls == [] and gate2.closed == 1
    assert len(said) == 2  # once per gate, however many are refused


def test_a_socket_that_does_not_finish_its_request_in_time_is_closed_and_a_tab_stays():
    with ServerThread(open_input(str(SPHERE2)), refine_delay=0.03, request_timeout=0.5) as running:
        port = running.server.port

        def closed_by_server(connection):
            connection.settimeout(30)
            try:
                return connection.recv(1024) == b""  # EOF: the server closed it
            except ConnectionResetError:
                return True

        def trickled_until_closed():
            request = f"GET /viewer.css HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nX-Padding: ".encode() + b"a" * 4000
            with socket.create_connection(("127.0.0.1", port)) as connection:
                for byte in request:  # 0.05 s apart: 200 s in all, far beyond the 0.5 s allowed
                    try:
                        connection.sendall(bytes([byte]))
                    except OSError:  # the server closed it
                        return True
                    time.sleep(0.05)
                return closed_by_server(connection)

        async def scenario():
            async with Tab(running.url) as tab:
                half = socket.create_connection(("127.0.0.1", port))
                half.sendall(f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n".encode())  # never finished
                silent = socket.create_connection(("127.0.0.1", port))  # never says anything
                idle = socket.create_connection(("127.0.0.1", port))  # a whole request, then keeps the socket
                idle.sendall(f"GET /viewer.css HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
                loop = asyncio.get_running_loop()
                results = [await loop.run_in_executor(None, closed_by_server, c) for c in (half, silent)]
                # a request trickled a byte at a time (slowloris): the time counts from the socket's start
                results.append(await loop.run_in_executor(None, trickled_until_closed))
                idle.settimeout(30)
                response = idle.recv(65536)
                results.append(await loop.run_in_executor(None, closed_by_server, idle))
                for connection in (half, silent, idle):
                    connection.close()
                # the tab, open all along, still works
                _, pixels = await tab.still(await tab.change(type="resize", width=WIDTH, height=HEIGHT))
                return results, response, pixels

        results, response, pixels = run(scenario())
    assert results == [True, True, True, True] and response.startswith(b"HTTP/1.1 200")
    np.testing.assert_array_equal(pixels, raster.render(expected_scene(), WIDTH, HEIGHT).color)


MORE = 300  # sockets opened while the tab is open


def _flood_socket(port, i):
    """One idle socket of the flood, of three kinds in turn: silent, half a request (no token), and a whole
    request whose keep-alive socket then idles (its response never read)."""
    connection = socket.create_connection(("127.0.0.1", port), timeout=5)
    with contextlib.suppress(OSError):
        if i % 3 == 1:
            connection.sendall(f"GET /?token=guess{i} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n".encode())
        elif i % 3 == 2:
            connection.sendall(f"GET /viewer.css HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
    return connection


@contextlib.contextmanager
def _file_limit_at_least(count):
    """This process's soft RLIMIT_NOFILE raised to `count` for the block (skipped where the hard limit is
    lower), then restored."""
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if hard != resource.RLIM_INFINITY and hard < count:
        pytest.skip(f"the flood needs {count} file descriptors in this process; the hard RLIMIT_NOFILE is {hard}")
    if soft != resource.RLIM_INFINITY and soft < count:
        resource.setrlimit(resource.RLIMIT_NOFILE, (count, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))


# (the server's RLIMIT_NOFILE, idle sockets): issue 22's example (the usual 1024 and 1,100 sockets), and a
# lower limit, so that the cap follows the limit rather than one number
FLOODS = [(1024, 1100), (256, 700)]


@pytest.mark.slow  # a process and 1,400 sockets: 7 to 15 s each
@pytest.mark.parametrize("limit, flood", FLOODS, ids=[f"{n}-sockets-at-limit-{limit}" for limit, n in FLOODS])
def test_a_flood_of_idle_and_half_sent_sockets_does_not_keep_a_user_out(limit, flood):
    def server_limit():  # in the server's process, before it starts
        resource.setrlimit(resource.RLIMIT_NOFILE, (limit, limit))

    flood_sockets = []
    with _file_limit_at_least(flood + MORE + 200):
        process = subprocess.Popen([sys.executable, "-m", "raster", "view", "sphere", "--no-browser", "--port",
                                    "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                   preexec_fn=server_limit)
        try:
            url = re.search(r"http://127\.0\.0\.1:(\d+)/\?token=[\w-]+", process.stdout.readline())
            assert url, "raster view printed no URL"
            port = int(url[1])
            refused = 0
            for i in range(flood):
                try:
                    flood_sockets.append(_flood_socket(port, i))
                except OSError:  # the server stopped accepting (before the fix: out of file descriptors)
                    refused += 1
                    if refused == 10:
                        break

            async def user():
                async with aiohttp.ClientSession(timeout=aiohttp.ClientTimeout(total=60)) as http:
                    page = await http.get(url[0])
                    status = page.status
                async with Tab(url[0]) as tab:
                    _, pixels = await tab.still(await tab.change(type="resize", width=64, height=48))
                    # more flooding while the tab is open does not close it
                    loop = asyncio.get_running_loop()
                    for i in range(MORE):
                        flood_sockets.append(await loop.run_in_executor(None, _flood_socket, port, i))
                    _, turned = await tab.still(await tab.change(type="orbit", yaw=30.0))
                    return status, pixels, turned

            status, pixels, turned = run(user())
            process.send_signal(signal.SIGINT)
            out, err = process.communicate(timeout=60)
        finally:
            for connection in flood_sockets:
                connection.close()
            process.kill() if process.poll() is None else None
    # what raster render draws for `raster view sphere` at that size, before and after the turn
    template = open_input("sphere")
    camera = template.scene.camera
    expected = raster.render(template.scene, 64, 48).color
    template.scene.camera = camera.orbited(30.0)
    expected_turned = raster.render(template.scene, 64, 48).color
    assert status == 200 and refused == 0
    np.testing.assert_array_equal(pixels, expected)
    np.testing.assert_array_equal(turned, expected_turned)
    assert process.returncode == 0 and "Traceback" not in err, err[-2000:]
    lines = err.splitlines()
    assert len(lines) <= 3, err[-2000:]  # said once, not once a connection (or once a second)


# ---------------------------------------------------------------- frames against raster.render

def test_the_first_still_frame_is_raster_render_of_the_scene_file(server):
    async def scenario():
        tab = await opened(server.url)
        header, pixels = await tab.still()
        await tab.__aexit__()
        return header, pixels

    header, pixels = run(scenario())
    assert (header["width"], header["height"], header["format"]) == (WIDTH, HEIGHT, "raw")
    assert header["triangles"] == 256
    np.testing.assert_array_equal(pixels, raster.render(expected_scene(), WIDTH, HEIGHT).color)


@pytest.mark.parametrize("alpha", [False, True])
def test_each_frame_format_holds_the_pixels_shown(alpha):
    """encoded's fast paths against the plain ones: raw bytes are the colour (alpha 255 unless rendered
    with alpha), the preview JPEG taken from the packed buffer is byte for byte Pillow's JPEG of
    frame.color, and the saved PNG decodes to the colour."""
    import io

    from PIL import Image
    from raster.viewer.frames import JPEG_QUALITY, encoded

    frame = raster.Renderer(WIDTH, HEIGHT, alpha=alpha).render(expected_scene(), aovs=("depth",))
    raw = np.frombuffer(encoded(frame, "color", alpha, "raw"), dtype=np.uint8).reshape(HEIGHT, WIDTH, 4)
    np.testing.assert_array_equal(raw[..., :3], frame.color)
    np.testing.assert_array_equal(raw[..., 3], frame.rgba[..., 3] if alpha else 255)
    assert alpha == (raw[..., 3] < 255).any()
    plain = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(frame.color)).save(plain, "JPEG", quality=JPEG_QUALITY)
    assert encoded(frame, "color", alpha, "jpeg") == plain.getvalue()
    png = iio.imread(encoded(frame, "color", alpha, "png"), extension=".png")
    np.testing.assert_array_equal(png, frame.rgba if alpha else frame.color)
    depth = np.frombuffer(encoded(frame, "depth", alpha, "raw"), dtype=np.uint8).reshape(HEIGHT, WIDTH, 4)
    np.testing.assert_array_equal(depth[..., :3], raster.aovs.AOVS["depth"].display(frame))
    assert (depth[..., 3] == 255).all()


SPHERE1 = raster.primitives.tetra_sphere(1, normals="true")
FACETED = raster.primitives.tetra_sphere(3, normals="face")
CONTROLS = {
    "gouraud": (dict(type="material", object=0, shading="gouraud"), dict(shading="gouraud")),
    "flat": (dict(type="material", object=0, shading="flat"), dict(shading="flat")),
    "phong model": (dict(type="material", object=0, model="phong"), dict(model="phong")),
    "shininess": (dict(type="material", object=0, shininess=4.5), dict(shininess=4.5)),
    "colours": (dict(type="material", object=0, ambient=[0.1, 0.2, 0.3], diffuse=[0.2, 0.6, 1.0],
                     specular=[0.5, 0.5, 0.0]),
                dict(ambient=(0.1, 0.2, 0.3), diffuse=(0.2, 0.6, 1.0), specular=(0.5, 0.5, 0.0))),
    "subdivisions": (dict(type="mesh", object=0, subdivisions=1), dict(mesh=SPHERE1)),
    "face normals": (dict(type="mesh", object=0, normals="face"), dict(mesh=FACETED)),
    "light direction": (dict(type="light", light=0, position=[-1.0, 0.5, 1.0, 0.0]),
                        dict(light=raster.Light(position=(-1, 0.5, 1, 0), ambient=(0.2, 0.2, 0.2), space="camera"))),
    "point light": (dict(type="light", light=0, position=[0.0, 2.0, 2.0, 1.0], attenuation=[1.0, 0.2, 0.05]),
                    dict(light=raster.Light(position=(0, 2, 2, 1), ambient=(0.2, 0.2, 0.2), space="camera",
                                            attenuation=(1.0, 0.2, 0.05)))),
    "light colour": (dict(type="light", light=0, diffuse=[1.0, 0.0, 0.0]),
                     dict(light=raster.Light(position=(1, 1, 1, 0), ambient=(0.2, 0.2, 0.2), space="camera",
                                             diffuse=(1, 0, 0)))),
    "light off": (dict(type="light", light=0, enabled=False), dict(light=False)),
    "orbit": (dict(type="orbit", yaw=30.0), dict(eye=tuple(raster.Camera.perspective(
        eye=(0, 0, 1.5), target=(0, 0, 0), up=(0, 1, 0)).orbited(30.0).eye))),
}


@pytest.mark.parametrize("control", CONTROLS)
def test_each_control_draws_what_raster_render_draws_for_it(server, control):
    message, expected = CONTROLS[control]

    async def scenario():
        async with Tab(server.url) as tab:
            await tab.change(type="resize", width=WIDTH, height=HEIGHT)
            _, before = await tab.still()
            _, after = await tab.still(await tab.change(**message))
            return before, after

    before, after = run(scenario())
    reference = raster.render(expected_scene(**expected), WIDTH, HEIGHT).color
    np.testing.assert_array_equal(after, reference)
    assert not np.array_equal(before, after), "the control changed nothing"


def test_a_light_switched_to_world_space_stays_put_then_stays_behind_as_the_camera_turns(server):
    async def scenario():
        async with Tab(server.url) as tab:
            await tab.change(type="resize", width=WIDTH, height=HEIGHT)
            _, camera_space = await tab.still()
            _, world_space = await tab.still(await tab.change(type="light", light=0, space="world"))
            light = tab.state["lights"][0]
            _, turned = await tab.still(await tab.change(type="orbit", yaw=90.0))
            return camera_space, world_space, light, turned

    camera_space, world_space, light, turned = run(scenario())
    np.testing.assert_array_equal(world_space, camera_space)
    # the eye at (0, 0, 1.5) looking down -z: view space is world space shifted, directions are the same
    assert light["space"] == "world" and np.allclose(light["position"], [1, 1, 1, 0])
    eye = raster.Camera.perspective(eye=(0, 0, 1.5), target=(0, 0, 0), up=(0, 1, 0)).orbited(90.0).eye
    world_light = raster.Light(position=light["position"], ambient=(0.2, 0.2, 0.2), space="world")
    np.testing.assert_array_equal(turned, raster.render(expected_scene(eye=eye, light=world_light), WIDTH,
                                                        HEIGHT).color)


def test_the_aovs_show_depth_normals_and_ids_of_the_frame(server):
    async def scenario():
        async with Tab(server.url) as tab:
            await tab.change(type="resize", width=WIDTH, height=HEIGHT)
            shown = {}
            for aov in ("depth", "normals", "object_id"):
                _, shown[aov] = await tab.still(await tab.change(type="display", aov=aov))
            return shown

    shown = run(scenario())
    frame = raster.render(expected_scene(), WIDTH, HEIGHT, aovs=("normals",))
    drawn = frame.object_id >= 0
    for aov, image in shown.items():
        assert not image[~drawn].any(), f"{aov}: the background is black"
    # depth: nearest white, farther darker (the sphere's centre is nearest)
    depth = shown["depth"][..., 0]
    nearest = np.unravel_index(np.argmin(np.where(drawn, frame.depth, np.inf)), depth.shape)
    assert depth[nearest] == 255 and depth[drawn].min() == 51
    assert np.all(np.diff(depth[HEIGHT // 2, WIDTH // 2:WIDTH // 2 + 20].astype(int)) <= 0)
    expected_normals = np.round(255 * (0.5 * frame.normals + 0.5))
    np.testing.assert_allclose(shown["normals"][drawn], expected_normals[drawn], atol=1)
    assert len(np.unique(shown["object_id"][drawn], axis=0)) == 1 and shown["object_id"][drawn].max() > 0


# ---------------------------------------------------------------- camera moves

def test_zoom_pan_pitch_and_reset_move_the_camera_as_their_names_say():
    with ServerThread(open_input("sphere"), refine_delay=0.03) as sphere:
        async def scenario():
            async with Tab(sphere.url) as tab:
                home = tab.state["camera"]
                seen = {}
                for name, message in (("zoom", dict(type="zoom", factor=0.5)), ("pan", dict(type="pan", x=0.25)),
                                      ("pitch", dict(type="orbit", pitch=30.0)), ("pole", dict(type="orbit", pitch=170.0))):
                    await tab.change(**message)
                    await tab.change(type="display", aov="color")  # answered with the state, camera included
                    seen[name] = tab.state["camera"]
                await tab.change(type="reset")
                return home, seen, tab.state["camera"]

        home, seen, reset = run(scenario())
    eye, target = np.array(home["eye"]), np.array(home["target"])
    distance = np.linalg.norm(eye - target)
    zoomed = seen["zoom"]
    assert np.isclose(np.linalg.norm(np.subtract(zoomed["eye"], zoomed["target"])), distance / 2)
    assert np.isclose(zoomed["near"], home["near"] / 2) and np.isclose(zoomed["far"], home["far"] / 2)
    # pan by a quarter of the view's height: eye and target move together, to the left (the scene follows right)
    panned = seen["pan"]
    view_height = 2 * (distance / 2) * math.tan(math.radians(home["fovy"]) / 2)
    shift = np.subtract(panned["target"], zoomed["target"])
    assert np.allclose(shift, [-0.25 * view_height, 0, 0])
    assert np.allclose(np.subtract(panned["eye"], panned["target"]), np.subtract(zoomed["eye"], zoomed["target"]))
    # pitch: the eye rises 30 degrees above the target, at the same distance
    offset = np.subtract(seen["pitch"]["eye"], seen["pitch"]["target"])
    assert np.isclose(math.degrees(math.asin(offset[1] / np.linalg.norm(offset))), 30.0)
    assert np.isclose(np.linalg.norm(offset), distance / 2)
    # past the pole it stops 1 degree short of straight above
    offset = np.subtract(seen["pole"]["eye"], seen["pole"]["target"])
    assert np.isclose(math.degrees(math.asin(offset[1] / np.linalg.norm(offset))), 89.0)
    assert reset == home


# ---------------------------------------------------------------- bad input, several tabs, motion

BAD_MESSAGES = {
    "not JSON": "{type: zoom",
    "not an object": "[1, 2]",
    "no type": '{"factor": 2}',
    "unknown type": '{"type": "explode"}',
    "missing field": '{"type": "zoom"}',
    "unknown field": '{"type": "zoom", "factor": 2, "speed": 3}',
    "a string for a number": '{"type": "zoom", "factor": "2"}',
    "a boolean for a number": '{"type": "zoom", "factor": true}',
    "NaN": '{"type": "zoom", "factor": NaN}',
    "infinity": '{"type": "orbit", "yaw": 1e999}',
    "zoom out of range": '{"type": "zoom", "factor": 0}',
    "size out of range": '{"type": "resize", "width": 100000, "height": 100}',
    "a float size": '{"type": "resize", "width": 100.5, "height": 100}',
    "no such object": '{"type": "material", "object": 3, "shading": "flat"}',
    "negative object": '{"type": "material", "object": -1, "shading": "flat"}',
    "unknown shading": '{"type": "material", "object": 0, "shading": "toon"}',
    "negative shininess": '{"type": "material", "object": 0, "shininess": -1}',
    "a colour of two": '{"type": "material", "object": 0, "diffuse": [1, 0]}',
    "a negative colour": '{"type": "material", "object": 0, "diffuse": [1, -0.5, 0]}',
    "nothing to change": '{"type": "material", "object": 0}',
    "too many subdivisions": '{"type": "mesh", "object": 0, "subdivisions": 12}',
    "vertex normals on a sphere": '{"type": "mesh", "object": 0, "normals": "vertex"}',
    "no such light": '{"type": "light", "light": 1, "enabled": false}',
    "w of 0.5": '{"type": "light", "light": 0, "position": [1, 1, 1, 0.5]}',
    "zero attenuation": '{"type": "light", "light": 0, "attenuation": [0, 0, 0]}',
    "unknown space": '{"type": "light", "light": 0, "space": "tangent"}',
    "unknown aov": '{"type": "display", "aov": "albedo"}',
    "samples not offered": '{"type": "display", "samples": 3}',
    "too long": '{"type": "reset", "t": 1' + " " * MAX_MESSAGE + "}",
    "too deep": "[" * 30000 + "]" * 30000,
}


def test_bad_messages_get_an_error_and_change_nothing(server):
    async def scenario():
        async with Tab(server.url) as tab:
            await tab.change(type="resize", width=WIDTH, height=HEIGHT)
            _, before = await tab.still()
            state = tab.state
            replies = {}
            for name, text in BAD_MESSAGES.items():
                await tab.send_text(text)
                replies[name] = (await tab.next("error", timeout=10))["message"]
            await tab.ws.send_bytes(b"\x00\x01")
            replies["binary"] = (await tab.next("error", timeout=10))["message"]
            await tab.send(type="display", aov="color")  # the tab still works, with its state as it was
            after_state = await tab.next("state")
            _, after = await tab.still()
            return replies, before, after, state, after_state

    replies, before, after, state, after_state = run(scenario())
    for name, reply in replies.items():
        assert reply and "internal error" not in reply, (name, reply)
    assert "unknown field 'speed'" in replies["unknown field"] or "speed" in replies["unknown field"]
    assert "(0 to 0)" in replies["no such object"]
    assert "shininess" in replies["negative shininess"]
    assert "attenuation" in replies["zero attenuation"]
    assert "not valid JSON" in replies["not JSON"]
    np.testing.assert_array_equal(after, before)
    for key in ("objects", "lights", "camera", "width", "height"):
        assert after_state[key] == state[key], key


# Every field of every message, valid (the battery's starting points); checked complete against MESSAGES.
VALID = {
    "resize": dict(width=64, height=48), "orbit": dict(yaw=1.5, pitch=-2.0), "pan": dict(x=0.1, y=-0.1),
    "zoom": dict(factor=1.5), "reset": {},
    "material": dict(object=0, shading="flat", model="phong", shininess=5.0, ambient=[0.1, 0.2, 0.3],
                     diffuse=[0.5, 0.5, 0.5], specular=[1.0, 1.0, 1.0], double_sided=True, base_color=[0.9, 0.5, 0.2],
                     metallic=0.5, roughness=0.25, emissive=[0.0, 0.1, 0.0]),
    "mesh": dict(object=0, subdivisions=2, normals="face"),
    "light": dict(light=0, enabled=True, kind="directional", position=[1.0, 1.0, 1.0, 0.0], space="world",
                  ambient=[0.1, 0.1, 0.1], diffuse=[1.0, 1.0, 1.0], specular=[1.0, 1.0, 1.0],
                  attenuation=[1.0, 0.1, 0.0], shadows=False),
    "display": dict(aov="depth", samples=2), "ack": dict(seq=1), "save_image": {}, "save_scene": {},
}
COMMON = dict(t=12.5, preview=False, input=7)
# Valid JSON numbers no float holds (401 digits, 10^500 negative, beyond Python's 4,300-digit conversion
# limit, exponents past 1.8e308), alone and nested in lists and objects.
HUGE = ["1" + "0" * 400, "-1" + "0" * 500, "9" * 5000, "1e400", "-1E+400", "123456789e999"]
NESTED = ["[{}]", "[[{}]]", '{{"a": {}}}', "[1, {}]"]


def _huge_messages(huge_values=HUGE, nested=NESTED):
    """(name, text) of every message with one field, or one element of a list field, made huge."""
    for kind, fields in VALID.items():
        for field, value in {**fields, **COMMON}.items():
            places = [None] + (list(range(len(value))) if isinstance(value, list) else [])
            for place in places:
                for huge in huge_values:
                    for shape in ["{}"] + (list(nested) if place is None else []):
                        message = {"type": kind, **fields}
                        if place is None:
                            message[field] = "@"
                        else:
                            message[field] = [*value[:place], "@", *value[place + 1:]]
                        text = json.dumps(message).replace('"@"', shape.format(huge))
                        yield f"{kind}.{field}{'' if place is None else f'[{place}]'} = {shape.format(huge)[:12]}", text


def test_the_battery_of_messages_covers_every_field_and_its_examples_are_valid():
    assert set(VALID) == set(MESSAGES)
    for kind, (required, optional) in MESSAGES.items():
        assert set(VALID[kind]) == set(required) | set(optional), kind
        parse(json.dumps({"type": kind, **VALID[kind], **COMMON}))


def test_a_huge_or_odd_number_in_any_field_is_a_message_error():
    count = 0
    for name, text in _huge_messages():
        with pytest.raises(MessageError) as refused:
            parse(text)
        field = name.split(" = ")[0].split("[")[0]
        assert field in str(refused.value) or field.split(".")[1] in ("t", "preview", "input"), (name, refused.value)
        count += 1
    assert count > 1000


def test_huge_numbers_get_error_replies_and_the_tab_keeps_working(server, capfd):
    # every field and list element, with a 401-digit integer and one beyond conversion (the parse test above
    # has the whole battery)
    texts = [text for name, text in _huge_messages((HUGE[0], HUGE[2]), NESTED[:1])]

    async def scenario():
        async with Tab(server.url) as tab:
            await tab.change(type="resize", width=WIDTH, height=HEIGHT)
            _, before = await tab.still()
            replies = []
            for text in texts:
                await tab.send_text(text)
                replies.append((await tab.next("error", timeout=30))["message"])
            _, after = await tab.still(await tab.change(type="material", object=0, shading="flat"))
            return replies, before, after

    replies, before, after = run(scenario())
    assert len(replies) == len(texts) and not any("internal error" in reply for reply in replies)
    np.testing.assert_array_equal(before, raster.render(expected_scene(), WIDTH, HEIGHT).color)
    np.testing.assert_array_equal(after, raster.render(expected_scene(shading="flat"), WIDTH, HEIGHT).color)
    err = capfd.readouterr().err
    assert "Traceback" not in err and "OverflowError" not in err, err[-2000:]


def test_two_tabs_have_their_own_views(server):
    async def scenario():
        first, second = await opened(server.url), await opened(server.url, width=96, height=72)
        try:
            _, flat = await first.still(await first.change(type="material", object=0, shading="flat"))
            _, untouched = await second.still()
            # the first tab's change did not reach the second, which still draws
            _, turned = await second.still(await second.change(type="orbit", yaw=45.0))
            return flat, untouched, turned, second.state["objects"][0]["material"]["shading"]
        finally:
            await first.__aexit__()
            await second.__aexit__()

    flat, untouched, turned, second_shading = run(scenario())
    np.testing.assert_array_equal(flat, raster.render(expected_scene(shading="flat"), WIDTH, HEIGHT).color)
    np.testing.assert_array_equal(untouched, raster.render(expected_scene(96, 72), 96, 72).color)
    assert second_shading == "phong" and not np.array_equal(turned, untouched)


def test_dragging_gives_coarse_jpeg_frames_then_a_full_size_png_without_asking():
    # A budget of 0 s cannot be met at any size: while moving, frames come at the smallest scale.
    with ServerThread(open_input(str(SPHERE2)), preview_budget=0.0, refine_delay=0.05) as slow:
        async def scenario():
            async with Tab(slow.url) as tab:
                await tab.change(type="resize", width=WIDTH, height=HEIGHT)
                await tab.still()
                version = await tab.change(type="orbit", yaw=10.0, preview=True, t=1234.5)
                moving, _ = await tab.next("frame")
                still, _ = await tab.still(version)
                return moving, still

        moving, still = run(scenario())
    assert moving["preview"] and moving["format"] == "jpeg" and moving["input_t"] == 1234.5
    assert (moving["width"], moving["height"]) == (WIDTH // 4, HEIGHT // 4)
    assert (moving["full_width"], moving["full_height"]) == (WIDTH, HEIGHT)
    assert not still["preview"] and (still["width"], still["height"]) == (WIDTH, HEIGHT)


def test_a_page_that_falls_behind_gets_only_the_newest_frame():
    # No frame is sent on a timer here (a page that stops acknowledging gets one every ack_timeout): what the
    # server sends follows only from the messages.
    with ServerThread(open_input(str(SPHERE2)), refine_delay=0.03, ack_timeout=3600.0) as running:
        async def scenario():
            async with Tab(running.url, ack=False) as tab:
                await tab.change(type="resize", width=WIDTH, height=HEIGHT)
                first, _ = await tab.next("frame")
                for _ in range(30):  # the page is busy: none of these frames is acknowledged yet
                    await tab.change(type="orbit", yaw=1.0)
                # answered in order: once this change's state comes, all 30 turns have been applied
                version = await tab.change(type="display", aov="color")
                await tab.send(type="ack", seq=first["seq"])
                newest, _ = await tab.next("frame")
                return first, newest, version, len(tab.frames)

        first, newest, version, received = run(scenario())
    assert newest["seq"] == first["seq"] + 1 and newest["version"] == version
    assert received == 2


# ---------------------------------------------------------------- saving

@pytest.mark.slow  # raster render in a process of its own
def test_save_scene_is_a_scene_file_raster_render_draws_to_the_same_pixels(server, tmp_path):
    async def scenario():
        async with Tab(server.url) as tab:
            for message in (dict(type="resize", width=WIDTH + 3, height=HEIGHT - 1), dict(type="orbit", yaw=21.0),
                            dict(type="orbit", pitch=-17.0), dict(type="zoom", factor=0.8), dict(type="pan", x=0.05),
                            dict(type="material", object=0, shading="gouraud", shininess=7.25),
                            dict(type="mesh", object=0, subdivisions=2, normals="face"),
                            dict(type="light", light=0, position=[0.3, 1.7, 2.0, 1.0], attenuation=[1.0, 0.1, 0.02]),
                            dict(type="light", light=0, space="world")):
                await tab.change(**message)
            _, shown = await tab.still()
            await tab.send(type="save_scene")
            saved = await tab.next("file")
            await tab.send(type="save_image")
            header, image = await tab.next("image")
            return shown, saved, header, image

    shown, saved, header, image = run(scenario())
    assert saved["filename"] == "shaded_sphere2-view.toml"
    path = tmp_path / saved["filename"]
    path.write_text(saved["text"])
    assert tomllib.loads(saved["text"])["render"] == dict(width=WIDTH + 3, height=HEIGHT - 1, background=[1.0] * 3)
    out = tmp_path / "rendered.png"
    result = subprocess.run([sys.executable, "-m", "raster", "render", str(path), "-o", str(out), "--quiet"],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    np.testing.assert_array_equal(iio.imread(out)[..., :3], shown)
    assert header["filename"] == "shaded_sphere2.png"
    np.testing.assert_array_equal(iio.imread(image, extension=".png")[..., :3], shown)


def test_a_mesh_file_opens_framed_and_can_switch_to_face_normals(tmp_path):
    with ServerThread(open_input(str(KNOT)), refine_delay=0.03) as knot:
        async def scenario():
            async with Tab(knot.url) as tab:
                await tab.change(type="resize", width=WIDTH, height=HEIGHT)
                _, smooth = await tab.still()
                _, faceted = await tab.still(await tab.change(type="mesh", object=0, normals="face"))
                return smooth, faceted, await tab.save_scene(), tab.state

        smooth, faceted, text, state = run(scenario())
    assert state["objects"][0]["normal_modes"] == ["auto", "vertex", "face"]
    mesh = tomllib.loads(text)["objects"][0]["mesh"]
    assert mesh == {"path": str(KNOT), "asset": True, "normals": "face", "crease_angle": 30.0}
    path = tmp_path / "knot.toml"
    path.write_text(text)
    scene, width, height = raster.load_scene(path)
    np.testing.assert_array_equal(raster.render(scene, width, height).color, faceted)
    assert not np.array_equal(smooth, faceted)
    drawn = (faceted != 255).any(axis=2)
    rows, columns = np.flatnonzero(drawn.any(axis=1)), np.flatnonzero(drawn.any(axis=0))
    # framed: the whole knot in view, away from the edges, filling much of the height
    assert rows[0] > 0 and rows[-1] < HEIGHT - 1 and columns[0] > 0 and columns[-1] < WIDTH - 1
    assert rows[-1] - rows[0] > HEIGHT / 3


@pytest.mark.slow  # a server drawing shadow maps frame after frame: 2-3 s
def test_a_lights_shadows_switch_off_and_on_and_are_saved(tmp_path):
    shadows_scene = ROOT / "scenes" / "shadows.toml"
    with ServerThread(open_input(str(shadows_scene)), refine_delay=0.03) as running:
        async def scenario():
            async with Tab(running.url) as tab:
                await tab.change(type="resize", width=WIDTH, height=HEIGHT)
                _, with_shadows = await tab.still()
                _, without = await tab.still(await tab.change(type="light", light=0, shadows=False))
                # another change to the light keeps its shadow settings (the lamp's softness 2)
                await tab.change(type="light", light=1, diffuse=[0.6, 0.5, 0.3])
                await tab.send(type="save_scene")
                return with_shadows, without, (await tab.next("file"))["text"], tab.state

        with_shadows, without, text, state = run(scenario())
    assert [light["shadows"] for light in state["lights"]] == [False, True]
    scene, _, _ = raster.load_scene(shadows_scene)
    np.testing.assert_array_equal(raster.render(scene, WIDTH, HEIGHT).color, with_shadows)
    scene.lights[0].shadows = False
    np.testing.assert_array_equal(raster.render(scene, WIDTH, HEIGHT).color, without)
    assert not np.array_equal(with_shadows, without)
    saved = tomllib.loads(text)["lights"]
    assert [(light["shadows"], light["shadow_softness"]) for light in saved] == [(False, 1.0), (True, 2.0)]


# ---------------------------------------------------------------- the view, its saved scene and raster render

def _rows(matrix):
    return "[" + ", ".join("[" + ", ".join(repr(float(v)) for v in row) + "]" for row in matrix) + "]"


def _write_stl(path, positions, faces):
    """An ASCII STL (normals left zero: readers compute them from the winding)."""
    path.write_text("solid box\n" + "".join(
        "facet normal 0 0 0\nouter loop\n" + "".join(f"vertex {x!r} {y!r} {z!r}\n" for x, y, z in positions[face].tolist())
        + "endloop\nendfacet\n" for face in faces) + "endsolid box\n")


def _write_obj(path, positions, faces):
    path.write_text("".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in positions.tolist())
                    + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces.tolist()))


LOOK = raster.Camera.perspective(eye=(2.4, 1.7, 3.6), target=(0.1, -0.2, 0.0), up=(0.0, 1.0, 0.0))
GL_POSE = LOOK.world_from_camera  # OpenGL axes
CV_POSE = GL_POSE @ np.diag([1.0, -1.0, -1.0, 1.0])  # OpenCV axes: y down, looking down +z
PLACED = 'eye = [2.4, 1.7, 3.6]\ntarget = [0.1, -0.2, 0.0]\nup = [0.0, 1.0, 0.0]\n'
CAMERAS = {
    "perspective": 'fovy = 40.0\n' + PLACED,
    "fixed-aspect": 'fovy = 35.0\naspect = 2.1\n' + PLACED,
    "orthographic": 'projection = "orthographic"\nleft = -2.3\nright = 1.7\nbottom = -1.6\ntop = 1.3\n'
                    'near = 0.1\nfar = 20.0\n' + PLACED,
    "mirrored": 'projection = "orthographic"\nleft = 2.0\nright = -2.0\nbottom = -1.5\ntop = 1.5\n'
                'near = -10.0\nfar = 10.0\n' + PLACED,
    "frustum": 'projection = "frustum"\nleft = -0.06\nright = 0.09\nbottom = -0.05\ntop = 0.045\nnear = 0.1\n'
               'far = 30.0\n' + PLACED,
    "pose": f'pose = {_rows(GL_POSE)}\nfovy = 50.0\nnear = 0.5\nfar = 40.0\n',
    "intrinsics": f'intrinsics = {{ fx = 110.0, fy = 100.0, cx = 52.5, cy = 31.0 }}\npose = {_rows(CV_POSE)}\n'
                  'near = 0.5\nfar = 30.0\n',
    "intrinsics-opengl": 'intrinsics = { fx = 220.0, fy = 230.0, cx = 90.0, cy = 80.0, width = 192, height = 144 }\n'
                         f'convention = "opengl"\npose = {_rows(GL_POSE)}\n',
}
LIGHTS = """
[[lights]]
position = [1.0, 2.0, 3.0, 1.0]
diffuse = [0.9, 0.85, 0.8]
specular = [0.7, 0.7, 0.7]
attenuation = [1.0, 0.05, 0.01]

[[lights]]
position = [-0.3, 0.4, 1.0, 0.0]
ambient = [0.15, 0.15, 0.15]
space = "camera"
"""
OBJECTS = """
[[objects]]
mesh = "box.obj"
rotate = [1.0, 1.0, 0.0, 30.0]

[objects.material]
diffuse = [0.8, 0.3, 0.2]
specular = [0.5, 0.5, 0.5]
shininess = 12.0

[[objects]]
mesh = { primitive = "torus", major_segments = 20, minor_segments = 10 }
translate = [0.0, -0.9, 0.0]
scale = 0.8

[objects.material]
shading = "gouraud"
"""
MESH_OPTIONS = """
[[objects]]
mesh = { path = "box.obj", normals = "vertex" }
translate = [-1.3, 0.0, 0.0]

[[objects]]
mesh = { path = "box.obj", normals = "face" }

[[objects]]
mesh = { path = "box.obj", crease_angle = 100.0 }
translate = [1.3, 0.0, 0.0]

[[objects]]
mesh = { path = "three.glb", asset = true, normals = "vertex" }
scale = 0.5
translate = [0.0, 0.7, -1.0]

[objects.material]
specular = [0.3, 0.3, 0.3]

[[objects]]
mesh = "three.glb"
scale = 0.4
translate = [0.0, -1.2, 0.0]
"""
TEXTURES = """
[[objects]]
mesh = { path = "two.obj", asset = true }
translate = [-1.5, -0.5, 0.0]

[[objects]]
mesh = { path = "two.obj", asset = true }
translate = [-1.5, -1.7, 0.0]

[objects.material]
shininess = 9.0

[[objects]]
mesh = "quad.obj"
translate = [0.5, -0.5, 0.0]

[objects.material]
diffuse_texture = "quadrants.png"

[objects.material.texture]
filter = "nearest"
wrap = "mirror"
"""
PBR = """
[[objects]]
mesh = { primitive = "uv_sphere" }
translate = [-1.2, 0.6, 0.0]

[objects.material]
kind = "pbr"
base_color = [0.9, 0.5, 0.2]
metallic = 0.3
roughness = 0.4
base_color_texture = "quadrants.png"

[objects.material.texture]
filter = "nearest"

[[objects]]
mesh = { primitive = "uv_sphere" }
translate = [1.2, 0.6, 0.0]

[objects.material]
kind = "pbr"
base_color_texture = "quadrants.png"
roughness = 0.5

[[objects]]
mesh = { path = "three.glb", asset = true }
scale = 0.5
translate = [-1.0, -0.8, 0.0]

[objects.material]
roughness = 0.25

[[objects]]
mesh = { path = "three.glb", asset = true }
scale = 0.5
translate = [1.0, -0.8, 0.0]
"""
SETTINGS = """
[[objects]]
mesh = { primitive = "tetra_sphere", subdivisions = 2, normals = "face" }

[[objects]]
mesh = { primitive = "torus", major_segments = 12, minor_segments = 6 }
rotate = [1.0, 0.0, 0.0, 70.0]
"""
FORMATS = """
[[objects]]
mesh = { path = "tetra.ply", normals = "face" }
translate = [-1.2, 0.0, 0.0]

[[objects]]
mesh = "brick.stl"
rotate = [0.0, 1.0, 0.0, 20.0]

[[objects]]
mesh = { path = "block.off", asset = true, crease_angle = 10.0, normals = "vertex" }
translate = [1.2, 0.0, 0.0]

[[objects]]
mesh = { path = "faces.ply", asset = true }
translate = [0.0, 1.0, -0.5]
"""
ODD_NAME = 'odd "name"\n[render]\nwidth = 1 #'  # a scene file name that would inject TOML if written raw
# other characters a TOML comment cannot hold raw, and some it can (a tab, a line separator, a backslash)
ODD_NAME_2 = "cr\rdel\x7fesc\x1b\ttab\u2028ls\\back ünï"
ODD_MESH = 'box "odd"\\\n#[x] = 1.obj'


def _case_files(folder):
    """{case: (input path, the size the viewer shows it at)}: scene files for every camera kind, every mesh
    option and the render settings, and mesh files given as INPUT."""
    _write_obj(folder / "box.obj", BOX, BOX_FACES)  # no normals: "auto" creases it, "vertex" smooths it
    _write_obj(folder / ODD_MESH, BOX, BOX_FACES)
    (folder / "quad.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 2 0\nvt 2 2\nvt 0 2\n"
                                     "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n")  # uv up to 2: the wrap shows
    write_two_material_obj(folder)  # two.obj, two.mtl, quadrants.png
    write_colored_ply(folder / "tetra.ply")  # vertex colours
    write_face_colored_ply(folder / "faces.ply")
    _write_stl(folder / "brick.stl", BOX, BOX_FACES)
    (folder / "block.off").write_text(f"OFF\n{len(BOX)} {len(BOX_FACES)} 0\n"
                                    + "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in BOX.tolist())
                                    + "".join(f"3 {a} {b} {c}\n" for a, b, c in BOX_FACES.tolist()))
    write_three_meshes_glb(folder / "three.glb")
    render = '[render]\nwidth = {}\nheight = {}\nbackground = [0.9, 0.95, 1.0]\n'
    cases = {}

    def scene(name, text, size=(96, 72)):
        path = folder / f"{name}.toml"
        path.write_text(render.format(*size) + text)
        cases[name] = (path, size)

    for name, camera in CAMERAS.items():
        scene(name, f"\n[camera]\n{camera}" + LIGHTS + OBJECTS)
    scene("mesh-options", f"\n[camera]\n{CAMERAS['perspective']}" + LIGHTS + MESH_OPTIONS, (160, 120))
    scene("textures", f"\n[camera]\n{CAMERAS['perspective']}" + LIGHTS + TEXTURES, (160, 120))
    scene("settings", 'samples = 4\ncolor_space = "srgb"\nalpha = true\n'
          f"\n[camera]\n{CAMERAS['orthographic']}" + LIGHTS + SETTINGS)
    scene("formats", f"\n[camera]\n{CAMERAS['fixed-aspect']}" + LIGHTS + FORMATS, (160, 120))
    scene("pbr", f"\n[camera]\n{CAMERAS['perspective']}" + LIGHTS + PBR, (160, 120))
    for odd in (ODD_NAME, ODD_NAME_2):
        scene(odd, f"\n[camera]\n{CAMERAS['perspective']}" + LIGHTS
              + f"\n[[objects]]\nmesh = {json.dumps(ODD_MESH)}\n")
    # mesh files as `raster view FILE` opens them, in each format
    for name in ("box.obj", "two.obj", "three.glb", "tetra.ply", "faces.ply", "brick.stl", "block.off"):
        cases[name] = (folder / name, (512, 512))  # raster render's size for a mesh file
    return cases


MOVES = [dict(type="orbit", yaw=25.0), dict(type="orbit", pitch=-12.0), dict(type="zoom", factor=0.85),
         dict(type="pan", x=0.04, y=-0.03)]


def _view(path, size, changes=(), up="y"):
    """The viewer's full-size frame of `path` at `size` and its saved scene, before and after MOVES and
    `changes` (`up`: a mesh file's up axis, raster view --up)."""
    with ServerThread(open_input(str(path), up), size=size, refine_delay=0.01) as running:
        async def scenario():
            async with Tab(running.url) as tab:
                _, home = await tab.still(await tab.change(type="resize", width=size[0], height=size[1]))
                home_text = await tab.save_scene()
                for message in [*MOVES, *changes]:
                    await tab.change(**message)
                _, moved = await tab.still()
                return home, home_text, moved, await tab.save_scene(), tab.state

        return run(scenario())


def _render_all(paths, out):
    """`raster render` (its own code, in this process) of every path into out/."""
    status = raster_main(["render", *map(str, paths), "-o", f"{out}/", "--quiet"])
    assert status == 0
    return {pathlib.Path(p).stem if not str(p).endswith(".toml") else pathlib.Path(p).name[:-5]: iio.imread(
        out / f"{pathlib.Path(p).stem}.png") for p in paths}


@pytest.mark.slow  # every camera and mesh option viewed, saved and rendered: 3-6 s
def test_the_view_its_saved_scene_and_raster_render_agree_for_every_camera_and_mesh_option(tmp_path):
    warnings.simplefilter("ignore", raster.AssetWarning)
    cases = _case_files(tmp_path)
    changes = {"mesh-options": [dict(type="mesh", object=4, normals="face")],  # an asset's parts, all three
               "textures": [dict(type="material", object=4, shininess=3.0)],  # the textured quad keeps its texture
               "formats": [dict(type="mesh", object=1, normals="face"), dict(type="mesh", object=2, normals="auto")],
               "brick.stl": [dict(type="mesh", object=0, normals="vertex")],
               "tetra.ply": [dict(type="material", object=0, shading="flat")],
               # PBR edits, a PBR object made a Material, a glTF asset's parts edited alike (with and without
               # the input's own table); a mesh file's glTF parts, double-sided in the view, edited
               "pbr": [dict(type="material", object=0, metallic=0.8, base_color=[0.2, 0.6, 0.9]),
                       dict(type="material", object=1, shading="phong"),
                       *(dict(type="material", object=k, emissive=[0.2, 0.0, 0.1]) for k in (2, 3, 4)),
                       *(dict(type="material", object=k, roughness=0.6, double_sided=False) for k in (5, 6, 7))],
               "three.glb": [dict(type="mesh", object=1, normals="auto"),
                             *(dict(type="material", object=k, metallic=0.2) for k in (0, 1, 2))],
               "two.obj": [dict(type="material", object=0, diffuse=[0.2, 0.9, 0.4]),
                           dict(type="material", object=1, diffuse=[0.2, 0.9, 0.4])]}
    shown, saved, states = {}, [], {}
    for name, (path, size) in cases.items():
        home, home_text, moved, moved_text, states[name] = _view(path, size, changes.get(name, ()))
        shown[name] = (home, moved)
        for kind, text in (("home", home_text), ("moved", moved_text)):
            document = tomllib.loads(text)  # each saved file is TOML, whatever the names in it
            assert set(document) == {"render", "camera", "lights", "objects"}, name
            assert (document["render"]["width"], document["render"]["height"]) == size
            saved_path = tmp_path / f"saved-{kind}-{len(saved)}.toml"
            saved_path.write_text(text)
            saved.append((name, kind, saved_path))
    rendered = _render_all([path for path, _ in cases.values()] + [p for _, _, p in saved], tmp_path / "out")
    for name, (path, size) in cases.items():
        original = rendered[path.name[:-5] if path.suffix == ".toml" else path.stem]
        assert original.shape[:2] == size[::-1] and original.shape[2] == (4 if name == "settings" else 3)
        np.testing.assert_array_equal(shown[name][0], original, err_msg=f"{name}: the view is not raster render's")
        assert not np.array_equal(shown[name][0], shown[name][1]), f"{name}: the moves changed nothing"
    for name, kind, path in saved:
        np.testing.assert_array_equal(rendered[path.stem], shown[name][kind == "moved"],
                                      err_msg=f"{name}: raster render of the {kind} saved scene")
    # an asset's normals change together, as its scene-file entry has one; a mesh file's are "auto"
    assert [o["normals"] for o in states["mesh-options"]["objects"][3:6]] == ["face"] * 3
    assert states["box.obj"]["objects"][0]["normals"] == "auto"
    assert states["settings"]["samples"] == 4
    pbr = [o["material"] for o in states["pbr"]["objects"]]
    assert [m["shading"] for m in pbr] == ["pbr", "phong"] + ["pbr"] * 6
    assert pbr[0]["metallic"] == 0.8 and pbr[0]["base_color"] == [0.2, 0.6, 0.9] and pbr[0]["roughness"] == 0.4
    assert [m["roughness"] for m in pbr[2:]] == [0.25] * 3 + [0.6] * 3


@pytest.mark.slow  # viewed, saved and rendered: about 1 s
def test_a_z_up_file_viewed_with_up_z_is_raster_render_s_frame_and_its_saved_scene_too(tmp_path):
    import trimesh

    trimesh.creation.cone(0.5, 2.0).export(tmp_path / "cone.stl")  # along +z
    home, home_text, _, _, _ = _view(tmp_path / "cone.stl", (512, 512), up="z")
    (tmp_path / "saved.toml").write_text(home_text)
    assert raster_main(["render", str(tmp_path / "cone.stl"), "--up", "z", "-o", str(tmp_path / "cone.png"),
                        "--quiet"]) == 0
    assert raster_main(["render", str(tmp_path / "saved.toml"), "-o", str(tmp_path / "saved.png"), "--quiet"]) == 0
    np.testing.assert_array_equal(home, iio.imread(tmp_path / "cone.png"))
    np.testing.assert_array_equal(home, iio.imread(tmp_path / "saved.png"))
    with pytest.raises(raster.RasterValueError, match="--up z frames a mesh file, and sphere is not one"):
        open_input("sphere", "z")


@pytest.mark.slow  # every camera viewed, saved and rendered: about 2 s
def test_at_another_size_the_view_and_raster_render_of_its_saved_scene_agree_for_every_camera(tmp_path):
    # The frame's aspect differs from the one the input's window was made for (wider, then taller): the
    # saved camera is the one the view used, so its render is the view's frame, before and after moves.
    warnings.simplefilter("ignore", raster.AssetWarning)
    cases = _case_files(tmp_path)
    saved, shown = [], {}
    for name in CAMERAS:
        for size in ((130, 70), (60, 90)):
            home, home_text, moved, moved_text, _ = _view(cases[name][0], size)
            for kind, frame, text in (("home", home, home_text), ("moved", moved, moved_text)):
                path = tmp_path / f"resized-{len(saved)}.toml"
                path.write_text(text)
                saved.append(path)
                shown[path.stem] = (f"{name} at {size[0]}x{size[1]}, {kind}", frame)
    rendered = _render_all(saved, tmp_path / "out")
    for stem, (what, frame) in shown.items():
        np.testing.assert_array_equal(rendered[stem], frame, err_msg=f"{what}: raster render of the saved scene")


def test_a_saved_scene_says_the_mesh_options_the_view_used_and_escapes_every_name(tmp_path):
    warnings.simplefilter("ignore", raster.AssetWarning)
    cases = _case_files(tmp_path)
    _, box_text, _, _, _ = _view(*cases["box.obj"])
    assert tomllib.loads(box_text)["objects"][0]["mesh"] == {"path": str(tmp_path / "box.obj"), "asset": True,
                                                            "normals": "auto", "crease_angle": 30.0}
    _, options_text, _, _, _ = _view(*cases["mesh-options"])
    meshes = [o["mesh"] for o in tomllib.loads(options_text)["objects"]]
    assert [(m.get("normals"), m.get("crease_angle"), m.get("asset", False)) for m in meshes] == [
        ("vertex", 30.0, False), ("face", 30.0, False), ("auto", 100.0, False), ("vertex", 30.0, True),
        ("auto", 30.0, False)]
    _, odd_text, _, _, _ = _view(*cases[ODD_NAME])
    first = odd_text.splitlines()[0]
    assert first.startswith("# ") and "\\u000a" in first and '"' not in first.replace('\\"', "")
    assert tomllib.loads(odd_text)["objects"][0]["mesh"]["path"] == str(tmp_path / ODD_MESH)
    # control characters (CR, DEL, ESC) a TOML comment cannot hold, a tab and a line separator: escaped in the
    # comment, which reads back (as a TOML string) as the name; the downloaded files' names have none of them
    with ServerThread(open_input(str(cases[ODD_NAME_2][0])), refine_delay=0.01) as running:
        async def scenario():
            async with Tab(running.url) as tab:
                text = await tab.save_scene()
                await tab.send(type="save_image")
                image, _ = await tab.next("image")
                return text, tab.files[-1]["filename"], image["filename"]

        odd_text, scene_name, image_name = run(scenario())
    tomllib.loads(odd_text)
    first = odd_text.splitlines()[0]
    written = first[2:first.index(", saved by raster view")]
    assert first.isprintable() and tomllib.loads(f'name = "{written}"')["name"] == ODD_NAME_2
    safe = "cr_del_esc__tab_ls_back ünï"  # each unprintable character and separator as "_"
    assert (scene_name, image_name) == (f"{safe}-view.toml", f"{safe}.png")


def test_pbr_edits_stay_pbr_and_the_lecture_s_fields_make_a_material_which_pbr_undoes(tmp_path):
    from raster.viewer.state import ViewState

    warnings.simplefilter("ignore", raster.AssetWarning)
    write_three_meshes_glb(tmp_path / "three.glb")
    (tmp_path / "scene.toml").write_text('[[objects]]\nmesh = { path = "three.glb", asset = true }\n'
                                         '[[objects]]\nmesh = { primitive = "tetra_sphere" }\n')
    state = ViewState(open_input(str(tmp_path / "scene.toml")))

    def apply(**fields):
        state.apply(parse(json.dumps(dict(type="material", **fields))))
        return state.objects[fields["object"]].material

    k = next(i for i, o in enumerate(state.objects) if o.name == "tile")  # textured, metallic 0, roughness 0.5
    tile = state.objects[k].material
    edited = apply(object=k, metallic=0.25, roughness=0.75, base_color=[0.5, 0.5, 0.5], emissive=[0.1, 0.2, 0.3],
                   double_sided=True)
    assert isinstance(edited, raster.PBRMaterial) and edited is not tile and tile.metallic == 0.0
    assert (edited.metallic, edited.roughness, edited.double_sided) == (0.25, 0.75, True)
    assert edited.base_color.tolist() == [0.5, 0.5, 0.5, 1.0] and edited.emissive.tolist() == [0.1, 0.2, 0.3]
    assert edited.base_color_texture is tile.base_color_texture is not None  # maps kept
    lecture = apply(object=k, shininess=12.0)  # the lecture's field: its nearest Material, with the change
    assert type(lecture) is raster.Material and lecture.shininess == 12.0
    assert np.allclose(lecture.diffuse, 0.5 * 0.75)  # base colour (1 - metallic) of the edited one
    assert apply(object=k, shading="pbr") is edited  # back to the PBR material as it was last edited
    described = state.describe()["objects"]
    assert described[k]["material"]["metallic"] == 0.25 and "pbr" in described[k]["shadings"]
    assert "pbr" not in described[3]["shadings"]  # the lecture's sphere has no glTF material
    for fields, message in ((dict(object=3, metallic=0.5), r"material.metallic: object 3 is drawn by the "
                                                           r"lecture's Material \(shading 'phong'\), which has no "
                                                           r"metallic$"),
                            (dict(object=3, shading="pbr"), r"'pbr' draws an object's own glTF material; object 3 "
                                                            r"has none"),
                            (dict(object=k, shininess=3.0, roughness=0.5), r"shininess and roughness in one message"),
                            (dict(object=k, shading="pbr", model="phong"), r"a PBR material has no model"),
                            (dict(object=k, shading="flat", metallic=0.1), r"which has no metallic; give shading "
                                                                           r"'pbr' first")):
        before = [o.material for o in state.objects]
        with pytest.raises(MessageError, match=message):
            apply(**fields)
        assert [o.material for o in state.objects] == before  # nothing changed
    with pytest.raises(MessageError, match=r"metallic must be in \[0, 1\]"):
        parse(json.dumps(dict(type="material", object=2, metallic=1.5)))


def test_the_parts_of_one_asset_given_different_colours_cannot_be_saved_as_one_entry(tmp_path):
    warnings.simplefilter("ignore", raster.AssetWarning)
    path = write_two_material_obj(tmp_path)
    with ServerThread(open_input(str(path)), refine_delay=0.01) as running:
        async def scenario():
            async with Tab(running.url) as tab:
                await tab.change(type="material", object=0, diffuse=[0.1, 0.2, 0.3])
                await tab.send(type="save_scene")
                refused = await tab.next(("error", "file"))
                await tab.change(type="material", object=1, diffuse=[0.1, 0.2, 0.3])
                return refused, await tab.save_scene()

        refused, text = run(scenario())
    assert refused["type"] == "error" and "parts of one asset" in refused["message"]
    assert "diffuses differ" in refused["message"]
    assert tomllib.loads(text)["objects"][0]["material"]["diffuse"] == [0.1, 0.2, 0.3]


# ---------------------------------------------------------------- the command

def _start(*arguments):
    process = subprocess.Popen([sys.executable, "-m", "raster", "view", *arguments], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    return process


@pytest.mark.slow  # raster view in a process of its own
def test_raster_view_prints_a_loopback_url_with_a_token_and_stops_on_ctrl_c():
    process = _start("sphere", "--no-browser", "--port", "0")
    try:
        line = process.stdout.readline()
        match = re.search(r"(http://127\.0\.0\.1:(\d+)/\?token=([\w-]{20,}))", line)
        assert match, line
        url = match[1]

        async def scenario():
            async with aiohttp.ClientSession() as http:
                assert (await http.get(url)).status == 200
                assert (await http.get(url.split("?")[0])).status == 403
            async with Tab(url) as tab:
                return tab.state["name"], tab.state["objects"][0]["subdivisions"]

        assert run(scenario()) == ("sphere", 3)
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=60)
    finally:
        process.kill() if process.poll() is None else None
    assert process.returncode == 0, err
    assert "stopping" in out and "Traceback" not in err


@pytest.mark.slow  # raster view in a process of its own, compiling cold
def test_ctrl_c_stops_raster_view_at_once_while_it_compiles_for_the_first_time(tmp_path):
    # A cold cache: the server compiles the renderer in its render thread as soon as it listens (minutes on a
    # busy machine). Ctrl-C must not wait for that: before, the process ended 217 s after it here.
    process = subprocess.Popen([sys.executable, "-m", "raster", "view", "sphere", "--no-browser", "--port", "0"],
                               env=dict(os.environ, XDG_CACHE_HOME=str(tmp_path / "cold-cache")),
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert "serving sphere at http://127.0.0.1:" in process.stdout.readline()
        notice = process.stderr.readline()  # the state waited for: the first compile has begun
        assert notice.startswith("raster: compiling"), notice
        process.send_signal(signal.SIGINT)
        # far less than the compile takes; only a process that waits for the compile runs into it
        out, err = process.communicate(timeout=30)
    finally:
        process.kill() if process.poll() is None else None
    assert process.returncode == 0 and "Traceback" not in err, err
    assert "stopping" in out and "left unfinished" in out, out


@pytest.mark.slow  # five processes of raster view: 5 to 15 s
def test_raster_view_warns_before_listening_beyond_loopback_and_reports_bad_input():
    # 192.0.2.1 (TEST-NET-1) is no address of this machine: the warning comes, then binding fails, no traffic.
    result = subprocess.run([sys.executable, "-m", "raster", "view", "sphere", "--no-browser", "--host", "192.0.2.1"],
                            capture_output=True, text=True, timeout=120)
    assert "warning: listening on 192.0.2.1" in result.stderr
    assert result.returncode == 1 and "cannot listen on 192.0.2.1:0" in result.stderr
    for arguments, status, message in ((["no_such_thing"], 1, "not a primitive"),
                                       (["sphere", "--width", "100"], 2, "--width and --height together"),
                                       (["sphere", "--port", "70000"], 2, "port number"),
                                       ([str(ROOT / "scenes")], 1, "is a folder")):
        result = subprocess.run([sys.executable, "-m", "raster", "view", *arguments, "--no-browser"],
                                capture_output=True, text=True, timeout=120)
        assert result.returncode == status and message in result.stderr, (arguments, result.stderr)


def test_the_static_files_are_package_data():
    # A non-editable install ships what pyproject's package-data names: every file the server reads.
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    patterns = config["package-data"]["raster.viewer"]
    static = ROOT / "raster" / "viewer" / "static"
    files = sorted(p.name for p in static.iterdir())
    assert files == ["index.html", "viewer.css", "viewer.js"]
    assert all(any(pathlib.PurePath("static", name).match(pattern) for pattern in patterns) for name in files)
    assert "raster.viewer" in config["packages"]


def test_a_scene_built_in_python_can_be_viewed_but_not_saved_as_a_scene_file():
    from raster.viewer.inputs import template_from_scene

    scene = expected_scene(WIDTH, HEIGHT)
    with ServerThread(template_from_scene(scene, WIDTH, HEIGHT), refine_delay=0.03) as python_scene:
        async def scenario():
            async with Tab(python_scene.url) as tab:
                _, pixels = await tab.still(await tab.change(type="display", aov="color"))
                await tab.send(type="save_scene")
                error = await tab.next("error")
                refused = await tab.next("state")
                await tab.send(type="mesh", object=0, subdivisions=1)
                return pixels, error["message"], (await tab.next("error"))["message"], refused

        pixels, save_error, mesh_error, state = run(scenario())
    np.testing.assert_array_equal(pixels, raster.render(scene, WIDTH, HEIGHT).color)
    assert not state["savable"] and "built in Python" in save_error
    assert "no subdivision level" in mesh_error

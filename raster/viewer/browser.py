"""Opening the browser on the viewer without putting its token on a command line (as Jupyter does).

A command line is readable by every local user (/proc/PID/cmdline, ps), so the tokened URL is
never given to the browser as an argument. `RedirectFile(url)` writes a small HTML page that
sends the browser on to `url` (a meta refresh, and a link) into a folder of its own made by
tempfile.mkdtemp (mode 0700, in $XDG_RUNTIME_DIR when it is set, else the temporary folder),
as a file of mode 0600 created exclusively (O_EXCL, O_NOFOLLOW): only its owner can read either.
Its `uri` (file:///...) is what the browser is started with; `remove()` deletes the file and its
folder (the server does when it stops). `open_browser(url)` writes one and starts the user's
browser on it (Python's webbrowser, which honours $BROWSER) on a background thread, so a slow
browser start does not hold up the server; it returns the RedirectFile.
"""

import html
import os
import pathlib
import tempfile
import threading
import webbrowser

REDIRECT_NAME = "open.html"
PAGE = """<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="referrer" content="no-referrer">
<meta http-equiv="refresh" content="0;url={url}">
<title>raster view</title>
</head>
<body>
<p>Opening raster view. If nothing happens, <a href="{url}">open it here</a>.</p>
</body>
</html>
"""


class RedirectFile:
    """A page only its owner can read that redirects to `url` (see the module docstring)."""

    def __init__(self, url):
        runtime = os.environ.get("XDG_RUNTIME_DIR")
        folder = runtime if runtime and os.path.isdir(runtime) and os.access(runtime, os.W_OK) else None
        self.folder = tempfile.mkdtemp(prefix="raster-view-", dir=folder)  # mode 0700
        self.path = os.path.join(self.folder, REDIRECT_NAME)
        flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
        descriptor = os.open(self.path, flags, 0o600)
        try:
            os.fchmod(descriptor, 0o600)  # whatever the umask
            os.write(descriptor, PAGE.format(url=html.escape(url, quote=True)).encode("utf-8"))
        finally:
            os.close(descriptor)

    @property
    def uri(self):
        return pathlib.Path(self.path).as_uri()

    def remove(self):
        for remove, path in ((os.unlink, self.path), (os.rmdir, self.folder)):
            try:
                remove(path)
            except FileNotFoundError:
                pass
            except OSError:
                break  # something else was put in the folder: leave it


def open_browser(url):
    """Start the browser on a RedirectFile to `url`; returns the file (remove it when the server stops)."""
    redirect = RedirectFile(url)
    threading.Thread(target=webbrowser.open, args=(redirect.uri,), daemon=True, name="raster-view-browser").start()
    return redirect

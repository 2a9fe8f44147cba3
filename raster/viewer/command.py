"""`raster view INPUT`: the command line of the viewer (raster/cli.py calls these two functions).

  raster view INPUT [--port 0] [--host 127.0.0.1] [--no-browser] [--width W --height H] [--up AXIS] [--debug]

`add_view_parser(commands)` adds the subcommand to raster's argparse
subparsers; `run_view(args)` opens INPUT (inputs.py) and serves it
(server.serve) until Ctrl-C, returning the exit status: 0 once stopped, 1 when
the server cannot listen. A bad INPUT raises the RasterError that cli.main
reports. aiohttp is imported only here, when the command runs.
"""

import sys

def add_view_parser(commands):
    """Add `view` to the subparsers `commands` of raster's parser."""
    from ..cli.options import integer
    from ..model.framing import UP_AXES
    from .protocol import MAX_SIZE, MIN_SIZE

    view = commands.add_parser(
        "view", help="turn, light and shade a scene interactively in the browser",
        description="Serve INPUT (a scene file, a mesh file or a primitive: `raster view sphere` is the lecture's "
                    "sphere) as an interactive page on this machine, print its URL and open it in the browser. "
                    "Ctrl-C stops the server.")
    view.add_argument("input", metavar="INPUT", help="scene file (.toml), mesh file, or primitive name (sphere, "
                                                     "tetra_sphere, icosphere, uv_sphere, box, plane, torus)")
    view.add_argument("--port", type=integer(0, 65535, "a port number"), default=0, help="port to listen on (default 0: a free one)")
    view.add_argument("--host", default="127.0.0.1",
                      help="address to listen on (default 127.0.0.1: this machine only)")
    view.add_argument("--no-browser", action="store_true", help="print the URL but do not open a browser")
    view.add_argument("--width", type=integer(MIN_SIZE, MAX_SIZE), help="render at this width instead of following the window")
    view.add_argument("--height", type=integer(MIN_SIZE, MAX_SIZE), help="render at this height instead of following the window")
    view.add_argument("--up", choices=UP_AXES, default="y",
                      help="a mesh file's up axis, as raster render's --up (z for STL and CAD files; default y)")
    view.add_argument("--debug", action="store_true", help="show the traceback of an error")
    return view


def run_view(args, out=sys.stdout):
    """Run `raster view` with parsed `args`; returns the exit status."""
    from .inputs import open_input
    from .server import is_loopback, serve

    if (args.width is None) != (args.height is None):
        print("raster view: give --width and --height together (or neither, to follow the window)",
              file=sys.stderr)
        return 2
    template = open_input(args.input, args.up)
    if not is_loopback(args.host):
        print(f"raster view: warning: listening on {args.host}, not only this machine: anyone who can reach it "
              "and has the URL with its token can drive the viewer", file=sys.stderr)
    size = (args.width, args.height) if args.width is not None else None
    try:
        return serve(template, args.host, args.port, size, open_browser=not args.no_browser, out=out)
    except OSError as exc:
        print(f"raster view: cannot listen on {args.host}:{args.port}: {exc.strerror or exc}", file=sys.stderr)
        return 1

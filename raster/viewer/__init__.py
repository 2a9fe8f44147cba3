"""raster view: the lecture's spheres, and any scene, turned and lit interactively in a browser.

  inputs.py       INPUT (scene file, mesh file, primitive) -> Template: the scene every tab starts from
  protocol.py     the WebSocket messages: each one from the browser checked before it touches state
  state.py        one tab's view (orbit camera, materials, meshes, lights, AOV) -> FrameSpec
  frames.py       FrameSpec -> raster.Frame -> the image shown -> JPEG / PNG
  scenewriter.py  the view -> a scene file that `raster render` draws to the same pixels
  server.py       aiohttp: the token, the page and its static files, one Session per tab, frames off the loop
  command.py      `raster view` on the command line
  static/         index.html, viewer.js, viewer.css: the page, no build step, nothing from the network

Built on raster's public API (Scene, Renderer, Camera, Light, Material, Mesh,
primitives, load_scene, load_mesh, the errors) and a few internals: the kernel
and reflection-model names of raster.pipeline.kernels (the protocol's choices),
raster.io.scenefile.PRIMITIVES (the primitive names INPUT may be),
raster.io.inputs.read_input and raster.pipeline.limits.MAX_SCENE_FILE_BYTES (a
scene file read as `raster render` reads it) and raster.cli.options.integer
(the command's number options). Importing this package is cheap: aiohttp is
imported when the server is.
"""

from .command import add_view_parser, run_view

__all__ = ["add_view_parser", "run_view"]

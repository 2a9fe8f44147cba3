"""The peers `python -m bench` times raster against, one module each, all with one contract.

  llvmpipe  bench/peer.py           Mesa's llvmpipe through moderngl on EGL, raster's lighting in GLSL
  pixerise  bench/peer_pixerise.py  pixerise, a NumPy + Numba scanline renderer, on one core
  pyrender  bench/peer_pyrender.py  pyrender's OffscreenRenderer on llvmpipe through EGL (PyOpenGL)

A peer class is built with no arguments and raises PeerUnavailable, saying why in one line, when its
library or driver is missing. It has `name`, `version` (what exactly is timed: package versions, the GL
renderer), `threads` (the cores it draws on) and `compares_colour` (whether it shades as raster does, so
that colour differences mean something; otherwise only coverage is compared).
`prepare(scene, width, height, samples=1, color_space="linear")` converts or uploads a raster.Scene once,
untimed, for frames drawn as raster.Renderer(width, height, samples=samples, color_space=color_space)
draws them, and returns a prepared scene, or raises PeerCannotDraw naming what of the scene (or of the
options) is outside the peer's model. A prepared scene has
  render()      one whole frame, clear + draw + read back: the colour image (H, W, 3) uint8, row 0 at
                the top (it may be a buffer the next call overwrites)
  object_ids()  which object each pixel (its centre) shows, (H, W) int32, -1 for background (an untimed
                pass)
  notes         what of this scene the peer draws differently, beyond its module's docstring (strings)
  release()     frees what prepare made
"""

from .peer import Peer, PeerCannotDraw, PeerUnavailable
from .peer_pixerise import PixerisePeer
from .peer_pyrender import PyrenderPeer

PEERS = {peer.name: peer for peer in (Peer, PixerisePeer, PyrenderPeer)}

__all__ = ["PEERS", "PeerCannotDraw", "PeerUnavailable"]

"""The benchmark harness: standard scenes, the peers and the comparison command.

  bench/scenes.py         the standard scenes (and the sweeps the plots use)
  bench/peers.py          the peers and the contract each keeps: llvmpipe, pixerise, pyrender
  bench/peer.py           the same scenes drawn by llvmpipe through moderngl on EGL
  bench/peer_pixerise.py  ... by pixerise, a NumPy + Numba scanline renderer
  bench/peer_pyrender.py  ... by pyrender's OffscreenRenderer on llvmpipe
  bench/test_bench.py     pytest-benchmark suite: whole frames, each pipeline stage, each peer's frames
  bench/__main__.py       `python -m bench`: our frames against the peers', one table
"""

"""The benchmark harness: standard scenes, the llvmpipe peer and the comparison command.

  bench/scenes.py      the standard scenes (and the sweeps the plots use)
  bench/peer.py        the same scenes drawn by llvmpipe through moderngl on EGL
  bench/test_bench.py  pytest-benchmark suite: whole frames and each pipeline stage
  bench/__main__.py    `python -m bench`: our frames against the peer's, one table
"""

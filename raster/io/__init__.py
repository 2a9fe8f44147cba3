"""Files in and out: input files read under raster's bounds (inputs.py), scene files (scenefile.py) and the
writers of images, AOVs and animations, each file whole or not at all (output.py)."""

"""Renderer: runs the pipeline's stages over a scene and returns a Frame.

The stages (raster/pipeline/, each module's entry point):
  the scene, packed (model/scene.py)
  -> "vertex"       vertex.transform (and vertex.light for vertex-lit objects)
  -> "clip_setup"   clip.project, clip.set_up
  -> "binning"      binning.bin_triangles
  -> "shadow_maps"  shadows.ShadowCache.pack: each shadow-casting light's maps, drawn by renderers of
                    their own (Renderer.depth_map: the three stages above, then tiles.draw_depth)
  -> "tiles"        tiles.draw: each band's tiles rasterized (rasterize.py) and shaded (shading.py)
                    into the framebuffer's images (framebuffer.py)
  -> Frame (image.py).

A Renderer is tied to one width x height and keeps its buffers between
frames: the output pool, and scratch arrays sized by the scene that grow when
a larger scene comes and are reused otherwise. Python only validates and
orchestrates; every loop runs in a compiled stage, on every core
(parallel.py).
"""

import threading
import warnings

import numpy as np

from . import surface
from .aovs import AOV_TABLE, canonical, drawn_for
from .pipeline import clip, tiles, unproject, vertex
from .pipeline.binning import bin_triangles
from .errors import RasterTypeError, RenderError
from .pipeline.framebuffer import Framebuffer
from .pipeline.memory import check_memory, render_bytes
from .image import Frame
from .pipeline.layout import Bins, Projected, Setup, Vertices
from .pipeline.limits import BIN_CHUNKS, TILE
from .pipeline.parallel import num_threads
from .model.material import texture_maps
from .model.scene import Scene
from .pipeline.kernels import VERTEX_LIT
from .pipeline.light_kinds import KINDS
from .pipeline.shading import Shaded
from .pipeline.shadows import ShadowCache
from .pipeline.rasterize import sample_offsets
from .settings import check_alpha, check_color_space, check_samples
from .pipeline.tiles import band_scratch
from .validate import show


def _srgb_decoded(value):
    """An sRGB-encoded channel in [0, 1] as linear light (IEC 61966-2-1)."""
    return value / 12.92 if value <= 0.04045 else ((value + 0.055) / 1.055) ** 2.4


# A texel's 8-bit value as linear colour, as stored (linear) or as sRGB decodes it
DECODE = {"linear": np.arange(256) / 255.0, "srgb": np.array([_srgb_decoded(v / 255.0) for v in range(256)])}
# A PBRMaterial's maps, as glTF says whatever the output: base colour and emission sRGB, the others linear
PBR_DECODE = np.ascontiguousarray(np.stack([DECODE["srgb"], DECODE["linear"]]))


def _fixed(name, get):
    """A Renderer setting fixed when it is made (its buffers are sized and laid out by it)."""
    def refuse(self, value):
        raise RenderError(f"Renderer {name} is fixed when the renderer is made (its buffers are made for it); got "
                          f"{name} = {show(value)!r}: make a new Renderer for other settings")
    return property(get, refuse)


class Renderer:
    """Renders scenes at width x height, reusing its buffers from frame to frame.

    A renderer owns its output images (a small pool: a returned Frame never changes) and scratch arrays
    sized by the largest scene it has drawn, so rendering frame after frame allocates nothing new. Its
    settings are fixed when it is made: make another renderer for another size or setting.

    Parameters
    ----------
    width, height : int
        The image size in pixels, 1 to 32,768 each (the rasterizer's fixed-point range).
    samples : {1, 2, 4, 8, 16}
        Samples per pixel. 1 is the lecture's one sample per pixel; more is multisample anti-aliasing
        at the standard sample positions (``rasterize.SAMPLE_POSITIONS``): coverage and depth per
        sample, each face shaded once per pixel at its centre, the pixel's colour the average of its
        samples' colours, each clamped to [0, 1] first.
    color_space : {"linear", "srgb"}
        ``"linear"`` writes round(255 clamp(c)), the lecture's; ``"srgb"`` keeps the lighting in linear
        light, encodes the output with the sRGB transfer function and decodes diffuse textures from sRGB.
    alpha : bool
        For compositing: an edge pixel's colour is that of its covered samples only, and background
        pixels are black (``frame.alpha`` 0). Otherwise a pixel's colour is the average over the pixel,
        background included. ``frame.alpha`` is the coverage either way.

    Attributes
    ----------
    width, height, samples, color_space, alpha
        The settings, read-only.

    Raises
    ------
    RenderError
        A size, ``samples`` or ``color_space`` out of range; a renderer whose output images cannot fit in
        the memory available; assigning a setting after the renderer is made.
    RasterTypeError
        A size or ``samples`` that is not an integer, ``alpha`` that is not a bool.

    See Also
    --------
    render : one frame with a renderer of its own.

    Notes
    -----
    Depth, object ids and normals are those of the pixel centre whatever the samples, so turning
    anti-aliasing on changes no AOV. A renderer may be shared by threads: each render holds it for the
    whole frame, so renders of one renderer run one at a time (use a renderer per thread to render in
    parallel).

    Examples
    --------
    >>> import raster
    >>> scene = raster.Scene(lights=[raster.Light(position=(1, 1, 1, 0))], background=(1, 1, 1))
    >>> scene.add(raster.primitives.icosphere(2), raster.Material(diffuse=(1.0, 0.5, 0.2)))
    0
    >>> camera = scene.frame()          # a camera that sees the whole sphere
    >>> renderer = raster.Renderer(64, 48, samples=4)
    >>> frame = renderer.render(scene)
    >>> frame.color.shape, frame.color.dtype
    ((48, 64, 3), dtype('uint8'))
    >>> int(frame.object_id[24, 32]), int(frame.object_id[0, 0])    # the sphere at the centre; background
    (0, -1)
    >>> frame.color[0, 0].tolist()                                   # the background colour, white
    [255, 255, 255]
    """

    def __init__(self, width, height, samples=1, color_space="linear", alpha=False):
        self._framebuffer = Framebuffer(width, height)
        self._samples = check_samples(samples)
        self._color_space = check_color_space(color_space)
        self._alpha = check_alpha(alpha)
        # held for a whole render: the buffers below are one frame's at a time (see `render`)
        self._lock = threading.RLock()
        self._owner = None  # the state of the stages() whose stage last wrote the buffers
        self._offsets = sample_offsets(self.samples)
        # the sample positions' reach into a pixel, for the set-up triangles' pixel bounds
        self._extent = (int(self._offsets.min()), int(self._offsets.max()))
        tiles_x = (self.width + TILE - 1) // TILE
        tile_count = tiles_x * ((self.height + TILE - 1) // TILE)
        self._counts = np.zeros((BIN_CHUNKS, tile_count), dtype=np.int64)
        self._bins = Bins(np.zeros(tile_count + 1, dtype=np.int64), np.zeros(1024, dtype=np.int32))
        # the amodal masks' bins, one object's faces at a time: the frame's bins stay for a rerun of "tiles"
        self._mask_bins = Bins(np.zeros(tile_count + 1, dtype=np.int64), np.zeros(1024, dtype=np.int32))
        self._mask_bands = None  # tiles.BandScratch of one layer, the pixel centre: the masks' coverage
        self._scratch = {}
        self._bands = None  # tiles.BandScratch, made for the number of threads of the first frame
        self._shadows = ShadowCache()
        self._checked = (0, 0, 0)

    width = _fixed("width", lambda self: self._framebuffer.width)
    height = _fixed("height", lambda self: self._framebuffer.height)
    samples = _fixed("samples", lambda self: self._samples)
    color_space = _fixed("color_space", lambda self: self._color_space)
    alpha = _fixed("alpha", lambda self: self._alpha)

    def __reduce__(self):
        # a copy is a new renderer of the same settings: buffers and locks are not copied
        return Renderer, (self.width, self.height, self.samples, self.color_space, self.alpha)

    def _buffer(self, name, shape, dtype):
        """A scratch array of at least shape[0] rows, grown (doubling) when too small; returns a view.

        Made again when its rows' shape changes (the number of shadow-casting lights): a view of rows of
        another shape would let a kernel index past the array.
        """
        array = self._scratch.get(name)
        if array is not None and (array.shape[1:] != tuple(shape[1:]) or array.dtype != dtype):
            array = None
        if array is None or array.shape[0] < shape[0]:
            rows = max(shape[0], 2 * array.shape[0] if array is not None else 0, 1)
            array = np.empty((rows,) + tuple(shape[1:]), dtype=dtype)
            self._scratch[name] = array
        return array[:shape[0]]

    def _buffers(self, cls, rows, **columns):
        """A `cls` of scratch arrays named after its fields, each `rows` long: columns[field] = (shape, dtype)."""
        return cls(**{name: self._buffer(f"{cls.__name__}.{name}", (rows,) + shape, dtype)
                      for name, (shape, dtype) in columns.items()})

    def render(self, scene, aovs=(), normals=None):
        """Draw `scene` into a new Frame.

        Parameters
        ----------
        scene : Scene
            What to draw: its camera, lights, background and objects, as they are now.
        aovs : sequence of str
            The AOVs to make beside those every frame has (color, alpha, depth, object_id): names or
            aliases of rows of ``raster.aovs.AOV_TABLE``, e.g. ``("normals",)``, or ``("mask",)`` for
            each object's amodal mask (a depth-only pass an object over the frame's own set-up
            triangles). Naming one every frame has is allowed.
        normals : bool, optional
            Deprecated: ``normals=True`` is ``aovs=("normals",)`` (a DeprecationWarning).

        Returns
        -------
        Frame
            The colour, alpha, depth and object-id images (and the AOVs asked for: ``frame.mask`` is
            (objects, H, W) bool), row 0 at the top. Its arrays are its own: a later render does not
            change them.

        Raises
        ------
        RasterTypeError
            `scene` is not a Scene, `aovs` not a sequence of names, or `normals` not a bool.
        RasterValueError
            The scene's coordinates in eye or clip space could exceed raster's range (10^60), or a
            textured material's mesh has no uv.
        RenderError
            A name in `aovs` that is no AOV; the buffers the scene needs would not fit in the memory
            available (said in bytes before anything is allocated).

        Examples
        --------
        >>> import raster
        >>> scene = raster.Scene(lights=[raster.Light()])
        >>> scene.add(raster.primitives.box())
        0
        >>> camera = scene.frame()
        >>> frame = raster.Renderer(32, 32).render(scene, aovs=("normals",))
        >>> frame.normals.shape, frame.normals.dtype
        ((32, 32, 3), dtype('float32'))
        >>> frame.normals[0, 0].tolist()        # zero where nothing was drawn
        [0.0, 0.0, 0.0]
        """
        aovs = _asked_one_view(_asked(aovs, normals, "Renderer.render"), "Renderer.render")
        with self._lock:
            frame = None
            for _, stage in self.stages(scene, aovs=aovs):
                frame = stage()
            return frame

    def stages(self, scene, aovs=(), normals=None):
        """The pipeline for `scene` as a list of (name, run) pairs, in order; `render` runs them all.

        Each ``run()`` executes one stage on what the earlier ones left in the renderer's buffers, and
        may be called again on its own (the benchmark harness times every stage this way): ``"vertex"``,
        ``"clip_setup"``, ``"binning"``, ``"shadow_maps"`` (each shadow-casting light's maps, drawn or kept
        from the last frame) and ``"tiles"``, which rasterizes and shades tile by tile and returns the
        Frame.

        Parameters
        ----------
        scene : Scene
            The scene, packed when the stages are made.
        aovs, normals
            As for `render`.

        Returns
        -------
        list of (str, callable)
            ``[("vertex", run), ("clip_setup", run), ("binning", run), ("shadow_maps", run), ("tiles", run)]``.

        Raises
        ------
        RenderError
            From a ``run()``: its earlier stages have not run since, or another render of this renderer
            came between, or the scene's shadow-casting lights changed since the stages were made.

        Examples
        --------
        >>> import raster
        >>> scene = raster.Scene()
        >>> scene.add(raster.primitives.icosphere(1))
        0
        >>> stages = raster.Renderer(16, 16).stages(scene)
        >>> [name for name, run in stages]
        ['vertex', 'clip_setup', 'binning', 'shadow_maps', 'tiles']
        >>> for name, run in stages:
        ...     result = run()
        >>> result
        <Frame 16x16, ... pixels drawn>
        """
        if not isinstance(scene, Scene):
            raise RasterTypeError(f"Renderer.render scene must be a raster.Scene; got {type(scene).__name__}")
        aovs = _asked_one_view(_asked(aovs, normals, "Renderer.stages"), "Renderer.stages")
        width, height = self.width, self.height
        with self._lock:
            self._check_memory(scene, aovs)
        geometry = scene.pack_geometry()
        near, far = scene.camera.near, scene.camera.far
        transforms, materials, lights = scene.pack_frame(width, height)
        textures = scene.pack_textures()
        shadow_lights = int(lights.shadow.max(initial=-1)) + 1
        state = {"done": -1}
        names = ("vertex", "clip_setup", "binning", "shadow_maps", "tiles")

        def guarded(k, work):
            """Stage k, run holding the renderer, once the stages before it have left their buffers."""
            def stage():
                with self._lock:
                    if k > 0 and (self._owner is not state or state["done"] < k - 1):
                        raise RenderError(f"Renderer stage {names[k]!r}: its earlier stages must run first, with "
                                          f"no other render of this renderer between (its buffers hold one "
                                          f"frame at a time); run this render's stages again from "
                                          f"{names[0]!r}")
                    self._owner = state
                    # what the later stages left is stale once an earlier one writes its buffers again
                    state["done"] = k - 1
                    result = work()
                    state["done"] = k
                    return result
            return stage

        def vertex_stage():
            state["vertices"] = vertices = self._transform(geometry, transforms, shadow_lights)
            if np.isin(materials.kernel, VERTEX_LIT).any():
                vertex.light(geometry, materials, lights, vertices)

        def clip_and_setup():
            state["setup"] = self._set_up(geometry, state["vertices"].clip, materials.double_sided)

        def binning():
            state["bins"] = self._bin(state["setup"])

        def shadow_maps():
            shadows, _ = self._shadows.pack(scene, geometry, scene.camera.view_from_world,
                                            scene.camera.clip_from_view(width, height),
                                            lambda size: Renderer(size, size))
            if len(shadows.first) != shadow_lights and len(geometry.positions):
                # the maps are drawn from the scene as it is now, the lights were packed by stages(): the
                # kernels would index maps that are not there
                raise RenderError("Renderer: the scene's shadow-casting lights changed between Renderer.stages and "
                                  "its 'shadow_maps' stage; call stages again")
            state["shadows"] = shadows

        def tiles_stage():
            outputs = self._framebuffer.outputs(drawn_for(aovs))
            frame = Shaded(geometry, materials, lights, textures, state["shadows"], scene.background,
                           DECODE[self.color_space], PBR_DECODE, self.color_space == "srgb", self.alpha, near, far)
            tiles.draw(state["bins"], frame, state["vertices"], state["setup"], outputs, self._band_scratch())
            images = {aov.attribute: getattr(outputs, aov.attribute) if aov.always or aov.name in aovs else None
                      for aov in AOV_TABLE if aov.drawn}
            if "mask" in aovs:
                images["mask"] = self._amodal_masks(geometry, state["setup"], len(scene.objects))
            if "object_coordinates" in aovs:
                images["object_coordinates"] = surface.object_coordinates(outputs.depth, outputs.object_id, scene)
            if "uv" in aovs:
                images["uv"] = surface.texture_coordinates(outputs.object_id, outputs.face_id,
                                                           state["vertices"].eye_position, geometry.faces, scene)
            if outputs.face_id.size:  # the packed face, as the kernels wrote it: its object's own row of Mesh.faces
                face_start = np.searchsorted(geometry.face_object, np.arange(len(scene.objects)))
                unproject.local_faces(outputs.object_id, face_start, outputs.face_id)
            return Frame(**images)

        works = (vertex_stage, clip_and_setup, binning, shadow_maps, tiles_stage)
        return [(name, guarded(k, work)) for k, (name, work) in enumerate(zip(names, works))]

    def _transform(self, geometry, transforms, shadow_lights=0):
        """The vertex stage's transforms: a layout.Vertices in this renderer's buffers."""
        count = len(geometry.positions)
        vertices = self._buffers(
            Vertices, count, clip=((4,), np.float64), eye_position=((3,), np.float64),
            eye_normal=((3,), np.float64), lit=((2, 3), np.float64), lit_specular=((2, 3), np.float64),
            lit_shadow=((2, shadow_lights, 3), np.float64), lit_shadow_specular=((2, shadow_lights, 3), np.float64))
        vertex.transform(geometry, transforms, vertices)
        return vertices

    def _set_up(self, geometry, clip_positions, double_sided):
        """Clip and set-up of every face: a layout.Setup in this renderer's buffers."""
        width, height = self.width, self.height
        vertex_count, face_count = len(geometry.positions), len(geometry.faces)
        projected = self._buffers(Projected, vertex_count, outcode=((), np.int32), screen=((2,), np.int64),
                                  window_z=((), np.float64))
        clip.project(clip_positions, width, height, projected)
        setup = self._buffers(
            Setup, face_count, tri_xy=((6,), np.int32), tri_z=((3,), np.float64), tri_bbox=((4,), np.int32),
            tri_face=((), np.int32), face_count=((), np.int32), face_clipped=((), np.uint8),
            face_back=((), np.uint8), face_bary=((3, 3), np.float64), fan_start=((), np.int64))

        def grow(setup, rows):
            # the raster-triangle arrays grow to hold the fans after the F per-face slots
            return setup._replace(**{name: self._grown(f"Setup.{name}", getattr(setup, name), rows)
                                     for name in ("tri_xy", "tri_z", "tri_bbox", "tri_face")})
        return clip.set_up(clip_positions, projected, geometry, double_sided, width, height, setup, self._extent,
                           grow)

    def _bin(self, setup):
        self._bins = bin_triangles(setup, self.width, self.height, self._counts, self._bins)
        return self._bins

    def _band_scratch(self):
        """The threads' band buffers, made (again) when the number of threads grows."""
        threads = min(num_threads(), -(-self.height // TILE))
        if self._bands is None or len(self._bands.zbuf) < threads:
            self._bands = band_scratch(threads, self.width, self._offsets)
        return self._bands

    def _amodal_masks(self, geometry, setup, objects):
        """(objects, H, W) bool: each object's coverage of the pixel centres as if nothing hid it, from the
        frame's set-up triangles, one object's faces binned and rasterized at a time (depth only)."""
        masks = np.zeros((objects, self.height, self.width), dtype=np.bool_)
        counts = np.bincount(geometry.face_object, minlength=objects)
        starts = np.concatenate([[0], np.cumsum(counts)])  # an object's faces are contiguous (pack_geometry)
        threads = min(num_threads(), -(-self.height // TILE))
        if self._mask_bands is None or len(self._mask_bands.zbuf) < threads:
            self._mask_bands = band_scratch(threads, self.width, sample_offsets(1))
        distance = self._buffer("mask_distance", (self.height, self.width), np.float32)
        for o in range(objects):
            if counts[o]:
                self._mask_bins = bin_triangles(setup, self.width, self.height, self._counts, self._mask_bins,
                                                (int(starts[o]), int(starts[o + 1])))
                tiles.draw_depth(self._mask_bins, setup, distance, self._mask_bands, (False, 0.0, 1.0))
                np.less(distance, np.inf, out=masks[o])
        return masks

    def depth_map(self, geometry, transforms, out, projection):
        """Draw packed geometry depth only, every face front or back: what shadow maps are made of.

        Parameters
        ----------
        geometry : layout.Geometry
            Packed meshes (``Scene.pack_geometry``).
        transforms : layout.Transforms
            Their ``clip_from_object`` for the map's view.
        out : numpy.ndarray
            (height, width) float32, filled with the nearest surface's distance along the view axis,
            inf where there is none.
        projection : tuple
            ``(perspective, near, far)`` of the projection the geometry was seen through.
        """
        with self._lock:
            self._owner = None  # no stages() may continue on what this leaves in the buffers
            vertices = self._transform(geometry, transforms)
            setup = self._set_up(geometry, vertices.clip, np.ones(int(geometry.face_object.max(initial=-1)) + 1,
                                                                  dtype=np.bool_))
            bins = self._bin(setup)
            tiles.draw_depth(bins, setup, out, self._band_scratch(), projection)

    def _check_memory(self, scene, aovs):
        """Refuse, before packing or allocating anything, a scene whose buffers would not fit in memory.

        Checked only when the scene (or its shadow maps) is larger than what this renderer last drew,
        since its buffers are reused otherwise.
        """
        vertices = sum(len(o.mesh.positions) for o in scene.objects)
        faces = scene.triangle_count
        shadow_maps = [(KINDS[light.kind].shadow_maps, light.shadow_resolution) for light in scene.lights
                       if light.shadows]
        shadow_texels = sum(maps * resolution ** 2 for maps, resolution in shadow_maps)
        if vertices <= self._checked[0] and faces <= self._checked[1] and shadow_texels <= self._checked[2]:
            return
        meshes = [o.mesh for o in scene.objects]
        textured = any(texture_maps(o.material) for o in scene.objects)  # uv packed only then
        attributes = (16 * (textured and any(m.uv is not None for m in meshes))
                      + 24 * any(m.colors is not None for m in meshes))
        textures = {id(t): t for o in scene.objects for _, t in texture_maps(o.material)}
        texels = sum(t.texels.nbytes for t in textures.values())
        needed = render_bytes(self.width, self.height, vertices, faces, faces, objects=len(scene.objects),
                              lights=len(scene.lights), aovs=drawn_for(aovs), attributes=attributes, texels=texels,
                              samples=self.samples, shadow_maps=shadow_maps)
        check_memory(needed, f"a {self.width}x{self.height} render of {faces:,} faces and {vertices:,} vertices")
        self._checked = (vertices, faces, shadow_texels)

    def _grown(self, name, view, rows):
        """`view`'s scratch array with room for `rows` rows, keeping the rows already written."""
        array = self._scratch[name]
        if array.shape[0] < rows:
            grown = np.empty((max(rows, 2 * array.shape[0]),) + array.shape[1:], dtype=array.dtype)
            grown[:view.shape[0]] = view
            self._scratch[name] = array = grown
        return array[:rows]


def render(scene, width, height, normals=None, samples=1, color_space="linear", alpha=False, *, aovs=()):
    """Render `scene` once at width x height, with a renderer of its own.

    Parameters
    ----------
    scene : Scene
        What to draw.
    width, height : int
        The image size in pixels.
    normals : bool, optional
        Deprecated: ``normals=True`` is ``aovs=("normals",)`` (a DeprecationWarning).
    samples, color_space, alpha
        As for `Renderer`.
    aovs : sequence of str
        As for `Renderer.render`.

    Returns
    -------
    Frame
        The rendered images.

    Raises
    ------
    RasterError
        What `Renderer` and `Renderer.render` raise.

    See Also
    --------
    Renderer : keeps its buffers between frames: use one to render many.

    Examples
    --------
    >>> import raster
    >>> scene = raster.Scene(background=(0.0, 0.0, 1.0))
    >>> raster.render(scene, 8, 4).color[0, 0].tolist()    # nothing added: all background
    [0, 0, 255]
    """
    aovs = _asked(aovs, normals, "render")
    return Renderer(width, height, samples, color_space, alpha).render(scene, aovs=aovs)


def _asked_one_view(aovs, where):
    """`aovs`, refused (RenderError) when one needs two views (flow)."""
    from .aovs import AOVS

    for name in aovs:
        if AOVS[name].views:
            raise RenderError(f"{where}: the {name} AOV is made from two views, not by one render: use "
                              f"raster.flow(frame, scene_a, scene_b) (raster dataset and raster render "
                              f"--frames N write it for each view)")
    return aovs


def _asked(aovs, normals, where):
    """The canonical names of the AOVs asked for (aovs.canonical), with the deprecated `normals` flag: a
    DeprecationWarning pointing at the caller of `where`. A bool for `aovs` is an old positional `normals`."""
    if isinstance(aovs, (bool, np.bool_)) and normals is None:
        aovs, normals = (), aovs
    if normals is not None:
        if not isinstance(normals, (bool, np.bool_)):
            raise RasterTypeError(f"{where} normals must be True or False; got {show(normals)!r}")
        warnings.warn(f"{where}: normals={bool(normals)} is deprecated; ask for aovs=(\"normals\",) instead, or "
                      f"leave it out", DeprecationWarning, stacklevel=3)
    asked = canonical(aovs, f"{where} aovs", RenderError)
    return canonical(asked + ("normals",), f"{where} aovs", RenderError) if normals else asked



site_name: raster
site_description: A CPU tile rasterizer in Python, compiled with Numba, that shades as OpenGL does.
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.details
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_root_heading: true
            show_root_full_path: false
            show_source: false
            show_signature_annotations: false
            separate_signature: true
            merge_init_into_class: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 2
            docstring_section_style: table
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Guide:
      - Scenes, meshes and materials: guide/scenes.md
      - Cameras: guide/cameras.md
      - "Images: anti-aliasing, alpha, sRGB": guide/images.md
      - Shadows: guide/shadows.md
      - Assets, textures and vertex colours: guide/assets.md
      - Scene files: scene-files.md
      - Command line: cli.md
      - Viewer: viewer.md
      - Datasets: datasets.md
      - "Dataset formats: nerfstudio": formats/nerfstudio.md
      - "Dataset formats: COLMAP": formats/colmap.md
      - "Dataset formats: NeRF-synthetic": formats/nerf_synthetic.md
      - "Dataset formats: BOP": formats/bop.md
      - "Dataset formats: COCO": formats/coco.md
  - Library API:
      - Overview: api/index.md
      - Renderer and Frame: api/renderer.md
      - Scene: api/scene.md
      - Mesh and primitives: api/mesh.md
      - Material and Texture: api/material.md
      - Light: api/light.md
      - Camera: api/camera.md
      - Assets and scene files: api/files.md
      - Errors: api/errors.md
      - raster.dataset: api/dataset.md
  - Reference:
      - The lighting contract: lighting.md
      - Errors and limits: errors-and-limits.md
      - Performance: performance.md
  - Contributing:
      - Architecture: architecture.md
      - Fuzzing log: fuzzing.md
      - Contributing: contributing.md

"""The documentation's promises that code can check without building the site.

The README stays a front page (at most 300 lines) whose second quick-start command is what CI runs; every
page of docs/ is in mkdocs.yml's nav (mkdocs build --strict, which CI runs after the tests, checks that too,
and every link and anchor, but needs the docs extra); every relative link of the README and the pages
resolves; every file, table and stage a page names exists as named; every public name has its entry in the
API reference, a numpydoc docstring, and examples that run.
"""

import doctest
import inspect
import re
import tempfile
from pathlib import Path

import pytest

import raster
import raster.dataset
from raster import Renderer, Scene, primitives

REPOSITORY = Path(__file__).resolve().parent.parent
DOCS = REPOSITORY / "docs"
README = (REPOSITORY / "README.md").read_text()
PAGES = sorted(DOCS.rglob("*.md"))
MAX_README_LINES = 300
# raster.dataset's public functions and classes, as its docstring names them (its __all__ also holds the
# command line's plumbing, add_dataset_parser and run_dataset, and the COLUMNS constant)
DATASET_API = ("render", "load_index", "read_spec", "Spec", "SpecError", "DatasetError", "Summary")
# a relative link of a markdown page: [text](target), not an absolute URL or an anchor of the same page
LINK = re.compile(r"\]\((?!https?://|#|mailto:)([^)\s]+)\)")
# a file of the repository named in backquotes
NAMED_FILE = re.compile(r"`((?:raster|tests|bench|scenes|docs)/[\w./-]+\.(?:py|toml|js|md|png|json)|\.ci/run)`")
# "`NAME` in `raster/x/y.py`": a table (or function) said to live in a module
NAME_IN_MODULE = re.compile(r"`([A-Za-z_][\w.]*)` in `(raster/[\w/]+)\.py`")


def nav_pages():
    """The pages mkdocs.yml's nav lists (its `Title: path.md` entries), relative to docs/."""
    text = (REPOSITORY / "mkdocs.yml").read_text()
    nav = text[text.index("\nnav:\n"):]
    return {match for match in re.findall(r":\s*([\w./-]+\.md)\s*$", nav, re.M)}


def test_the_readme_is_a_front_page_of_at_most_300_lines():
    lines = README.count("\n")
    assert lines <= MAX_README_LINES, f"README.md has {lines} lines: move the details to a page of docs/"
    for title in ("Quick start", "Library API", "Command line", "Documentation"):
        assert f"\n## {title}\n" in README


def test_ci_runs_the_readmes_second_quick_start_command_verbatim_then_builds_the_docs_strictly():
    quick_start = README[README.index("\n## Quick start\n"):]
    commands = re.search(r"```\n(.*?)```", quick_start, re.S)[1].splitlines()
    assert len(commands) == 2
    ci = (REPOSITORY / ".ci" / "run").read_text().splitlines()
    assert commands[1] in ci
    builds = [line for line in ci if "mkdocs build" in line]
    assert builds and all("--strict" in line for line in builds)
    assert ci.index(commands[1]) < ci.index(builds[0]), "the docs are built after the tests"


def test_every_page_of_docs_is_in_the_nav_and_every_nav_entry_is_a_page():
    pages = {page.relative_to(DOCS).as_posix() for page in PAGES}
    listed = nav_pages()
    assert pages - listed == set(), "pages left out of mkdocs.yml's nav"
    assert listed - pages == set(), "nav entries without a page"


@pytest.mark.parametrize("page", [REPOSITORY / "README.md"] + PAGES, ids=lambda p: p.relative_to(REPOSITORY).as_posix())
def test_every_relative_link_resolves_to_a_file(page):
    for target in LINK.findall(page.read_text()):
        path = target.split("#")[0]
        if path:
            assert (page.parent / path).exists(), f"{page.name} links to {target}, which does not exist"


@pytest.mark.parametrize("page", [REPOSITORY / "README.md"] + PAGES, ids=lambda p: p.relative_to(REPOSITORY).as_posix())
def test_every_file_a_page_names_exists(page):
    for name in NAMED_FILE.findall(page.read_text()):
        assert (REPOSITORY / name).exists(), f"{page.name} names {name}, which does not exist"


def test_every_table_the_pages_place_in_a_module_is_there():
    found = 0
    for page in PAGES:
        for name, module in NAME_IN_MODULE.findall(page.read_text()):
            target = __import__(module.replace("/", "."), fromlist=["_"])
            for part in name.split("."):
                assert hasattr(target, part), f"{page.name}: `{name}` is not in {module}.py"
                target = getattr(target, part)
            found += 1
    assert found >= 10  # the architecture page's registries and recipes


def test_the_architecture_pages_stage_list_is_the_renderers():
    text = (DOCS / "architecture.md").read_text()
    line = text.split("<!-- stages:", 1)[1].splitlines()[1]
    documented = re.findall(r"`(\w+)`", line)
    scene = Scene()
    scene.add(primitives.box())
    assert documented == [name for name, _ in Renderer(8, 8).stages(scene)]


def test_every_public_name_has_its_entry_in_the_api_reference():
    entries = set(re.findall(r"^::: ([\w.]+)", "\n".join(p.read_text() for p in (DOCS / "api").glob("*.md")), re.M))
    public = {f"raster.{name}" for name in raster.__all__ if name != "dataset"}
    public |= {f"raster.dataset.{name}" for name in DATASET_API}
    assert public - entries == set()


def _public_callables():
    """(qualified name, object) of every public class, function and method of the API."""
    objects = [(f"raster.{name}", getattr(raster, name)) for name in raster.__all__ if name != "dataset"]
    objects += [(f"raster.dataset.{name}", getattr(raster.dataset, name)) for name in DATASET_API]
    for name, obj in list(objects):
        if inspect.ismodule(obj):  # raster.primitives
            objects.remove((name, obj))
            objects += [(f"{name}.{n}", f) for n, f in inspect.getmembers(obj, inspect.isfunction)
                        if f.__module__ == obj.__name__ and not n.startswith("_")]
        elif inspect.isclass(obj) and not issubclass(obj, (Exception, Warning)):
            objects += [(f"{name}.{n}", f) for n, f in vars(obj).items()
                        if not n.startswith("_") and (inspect.isfunction(f) or isinstance(f, classmethod))]
    return objects


PUBLIC_CALLABLES = _public_callables()


@pytest.mark.parametrize("name, obj", PUBLIC_CALLABLES, ids=[name for name, _ in PUBLIC_CALLABLES])
def test_public_docstrings_are_numpydoc(name, obj):
    function = obj.__func__ if isinstance(obj, classmethod) else obj
    docstring = inspect.getdoc(function) or ""
    assert docstring, f"{name} has no docstring"
    if inspect.isclass(function) and issubclass(function, (Exception, Warning)):
        return  # an error class: its summary says when it is raised
    signature = inspect.signature(function)
    parameters = [p for p in signature.parameters if p not in ("self", "cls")]
    if inspect.isclass(function) and not parameters:
        return
    if parameters:
        # a class's fields may be its Attributes (a NamedTuple, a dataclass)
        sections = ("Parameters", "Attributes") if inspect.isclass(function) else ("Parameters",)
        assert any(f"\n{s}\n{'-' * len(s)}\n" in docstring for s in sections), f"{name}: no Parameters section"
        for parameter in parameters:
            assert re.search(rf"^(\S+, )*{parameter}(, \S+)*( :|$)", docstring, re.M), \
                f"{name}: parameter {parameter} is not documented"
    if not inspect.isclass(function) and re.search(r"\breturn \S", inspect.getsource(function)):
        assert "\nReturns\n-------\n" in docstring, f"{name}: no Returns section"
    public_name = name.count(".") == 1 or name.startswith(("raster.primitives.", "raster.dataset."))
    if public_name:  # the names a user imports: each shows how it is used
        assert "\nExamples\n--------\n>>> " in docstring, f"{name}: no Examples section"


def _run_examples(objects, tmp_path, monkeypatch):
    """Run the examples of the docstrings of `objects` [(qualified name, object)]; returns how many ran."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # the examples' temporary files go here
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = {}
    for qualified, obj in objects:
        for test in finder.find(obj, qualified, globs={}):
            if test.examples:
                tests[test.name] = test
    failures = []
    for name in sorted(tests):
        output = []
        result = runner.run(tests[name], out=output.append, clear_globs=True)
        if result.failed:
            failures.append("".join(output))
    assert not failures, "\n".join(failures)
    return len(tests)


def test_the_docstrings_examples_run(tmp_path, monkeypatch):
    objects = [(f"raster.{name}", getattr(raster, name)) for name in raster.__all__ if name != "dataset"]
    assert _run_examples(objects, tmp_path, monkeypatch) >= 30  # 35 docstrings have examples


@pytest.mark.slow  # each renders a small dataset: about 6 s in all
def test_the_dataset_docstrings_examples_run(tmp_path, monkeypatch):
    objects = [(f"raster.dataset.{name}", getattr(raster.dataset, name)) for name in DATASET_API]
    assert _run_examples(objects, tmp_path, monkeypatch) >= 5


def test_the_first_render_of_getting_started_runs_verbatim(tmp_path, monkeypatch):
    page = (DOCS / "getting-started.md").read_text()
    example = re.search(r"## A first render from Python\n.*?```python\n(.*?)```", page, re.S)[1]
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(example, "getting-started.md", "exec"), namespace)
    frame = namespace["frame"]
    assert frame.color.shape == (480, 640, 3)
    assert frame.object_id[240, 320] == 0 and frame.object_id[0, 0] == -1
    assert (tmp_path / "first.png").stat().st_size > 0

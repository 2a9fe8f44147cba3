"""Paths of a dataset run: the files a spec's globs match, each input's folder in OUT, and the check that
every path written stays inside OUT.

`expand(pattern)` -> [path]: what glob.glob(pattern, recursive=True) matches (the same wildcards, `**` for
any depth, hidden names matched only by a pattern that starts with a dot), sorted, but never walking a
folder twice: a directory reached again through a symbolic link (`a -> .`, a loop, or two links to one
folder) is not descended into again, so a link loop ends the walk instead of hanging it.

`output_names(paths, reserved)` -> [name]: each input's folder in OUT, a relative path with "/" and no
"." or ".." component: the file's name without its suffix, unless several inputs share it; then their
paths from the folder they have in common (without the suffix, or with it if that still clashes). A name
in `reserved` (the files OUT keeps at its top) clashes too. Names never start above OUT, whatever the
inputs' paths ("../elsewhere/model.obj").

`inside(root, relative)` -> the absolute path of `relative` under `root`, once it is known to resolve
inside `root`: its folder, with every symbolic link resolved, is `root` or below it (`root` resolved
too). Otherwise OutsideError, naming the path and where it leads. A writer calls it before each file, so
a folder swapped for a link to elsewhere is refused even mid-run. The file itself may be a link: raster's
writers rename over it, never write through it.
"""

import fnmatch
import os

from .errors import OutsideError


def _hidden(name):
    return name.startswith(".")


def _entries(folder):
    """Sorted (name, DirEntry) of a folder; none when it cannot be listed (as glob skips it)."""
    try:
        with os.scandir(folder) as scan:
            return sorted(((entry.name, entry) for entry in scan), key=lambda item: item[0])
    except OSError:
        return []


def _is_dir(entry):
    try:
        return entry.is_dir()  # follows a link: a link to a folder is walked, once (see _walk)
    except OSError:
        return False


def _walk(folder, parts, seen, found):
    """Append to `found` the paths under `folder` that match the pattern components `parts`."""
    if not parts:
        found.append(folder)
        return
    head, rest = parts[0], parts[1:]
    if head == "**":
        try:
            status = os.stat(folder)
        except OSError:
            return
        # each real folder is walked once for the same remaining pattern: a link loop ends here
        key = (status.st_dev, status.st_ino, len(rest))
        if key in seen:
            return
        seen.add(key)
        if rest:
            _walk(folder, rest, seen, found)
        else:
            found.append(folder)  # "dir/**" matches the folder's whole tree, itself included
        for name, entry in _entries(folder):
            if _hidden(name):
                continue
            if _is_dir(entry):
                _walk(os.path.join(folder, name), parts, seen, found)
            elif not rest:
                found.append(os.path.join(folder, name))
    elif has_magic(head):
        for name, entry in _entries(folder):
            if _hidden(name) and not head.startswith("."):
                continue
            if fnmatch.fnmatchcase(name, head) and (not rest or _is_dir(entry)):
                _walk(os.path.join(folder, name), rest, seen, found)
    else:
        path = os.path.join(folder, head)
        if (os.path.lexists(path) if not rest else os.path.isdir(path)):
            _walk(path, rest, seen, found)


def has_magic(text):
    """Whether a path holds a wildcard (*, ? or [)."""
    return any(c in text for c in "*?[")


def expand(pattern):
    """The paths an absolute glob `pattern` matches (see the module docstring), sorted, each once."""
    if not has_magic(pattern):
        return [pattern] if os.path.lexists(pattern) else []
    parts = pattern.split(os.sep)
    first = next(i for i, part in enumerate(parts) if has_magic(part))
    root = os.sep.join(parts[:first]) or (os.sep if pattern.startswith(os.sep) else os.curdir)
    if not os.path.isdir(root):
        return []
    # "a/**/**/b" means "a/**/b"
    rest = [part for i, part in enumerate(parts[first:]) if part != "**" or i == 0 or parts[first + i - 1] != "**"]
    found = []
    _walk(root, [p for p in rest if p != ""], set(), found)
    return sorted(dict.fromkeys(found))


def output_names(paths, reserved=()):
    """Each input's folder in OUT, for the inputs' absolute `paths` (see the module docstring)."""
    paths = [os.path.abspath(p) for p in paths]
    stems = [os.path.splitext(os.path.basename(p))[0] for p in paths]
    names = list(stems)
    for stem in set(stems):
        group = [i for i, s in enumerate(stems) if s == stem]
        if len(group) < 2 and stem not in reserved:
            continue
        relative = _relative([paths[i] for i in group])
        short = [os.path.splitext(r)[0] for r in relative]
        unique = len(set(short)) == len(short) and not set(short) & set(reserved)
        for i, r, s in zip(group, relative, short):
            names[i] = s if unique else r
    # what still clashes ("model.obj" of model.obj.ply beside model.obj and model.ply) gets its whole path from
    # the inputs' common folder, which no two inputs share
    clashing = {name for name in names if names.count(name) > 1 or name in reserved}
    if clashing:
        relative = _relative(paths)
        names = [r if name in clashing else name for name, r in zip(names, relative)]
    for name in names:
        parts = name.split("/")
        if os.path.isabs(name) or any(part in ("", ".", "..") for part in parts):
            raise OutsideError(f"an input's folder in OUT would be {name!r}, not a path inside OUT")
    return names


def _relative(paths):
    """The paths from their common folder (the folder of the files when all share it), with /."""
    folders = [os.path.dirname(p) for p in paths]
    common = os.path.commonpath(folders) if len(set(folders)) > 1 else folders[0]
    return [os.path.relpath(p, common).replace(os.sep, "/") for p in paths]


def inside(root, relative):
    """`root` joined with `relative` (with /), once its folder resolves inside `root`; else OutsideError."""
    path = os.path.join(root, *relative.split("/"))
    real_root = os.path.realpath(root)
    real = os.path.realpath(os.path.dirname(path))
    if real != real_root and not real.startswith(real_root.rstrip(os.sep) + os.sep):
        raise OutsideError(f"refusing to write {path}: its folder resolves to {real}, outside "
                           f"{real_root} (a symbolic link in the dataset's folder points out of it)")
    return path

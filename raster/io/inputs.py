"""Input files: only regular files are read, and never more of one than a bound.

`read_input(path, kind, limit)` returns the bytes of the file at `path`, or raises InputError,
whose message names the path and says what it is instead ("is a FIFO (named pipe), not a regular
file", "is a folder, not a mesh file", "is 9,000,000 bytes; a scene file may be at most ...").
A FIFO, a device (/dev/zero, a terminal), a socket or a folder is refused before anything is read:
opening a FIFO cannot block (O_NONBLOCK), and the kind is checked again on the opened descriptor,
so a path swapped between the check and the open is refused too. At most `limit` bytes are read,
so a file that grows while it is read (or whose size says less than it holds) is refused rather
than read without end.

`file_limit()` is the bound for mesh and image files and the files a mesh file references (buffers,
materials, textures): what parsing them may take must fit in the memory the system has available.
`trimesh_resolver(path, kind, limit)` is what trimesh is given to read a mesh file's references
(a glTF buffer or image uri, an OBJ's mtllib and map_Kd), so that they go through read_input too; which
file a reference reads is references.resolve's rule, the one --ship-inputs ships by.
"""

import functools
import os
import stat

from ..errors import RasterValueError
from . import references
from ..pipeline.memory import available_memory
from ..pipeline.limits import PARSE_BYTES_PER_FILE_BYTE

KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
         (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


class InputError(RasterValueError):
    """A path that is not a readable regular file within its size bound; callers re-raise it as their own
    error (SceneFileError, MeshFileError, TextureError). `reason` is the message without the path."""

    def __init__(self, path, reason, missing=False):
        self.path, self.reason, self.missing = path, reason, missing
        super().__init__(f"no such file: {path}" if missing else f"{path} {reason}")


def _not_regular(mode, kind):
    """The reason a file of st_mode `mode` is refused, or None for a regular file."""
    if stat.S_ISREG(mode):
        return None
    what = next((name for test, name in KINDS if test(mode)), "not a regular file")
    if what == "a folder":
        return f"is a folder, not {kind}"
    return f"is {what}, not a regular file"


def _too_big(size, kind, limit):
    return f"is {size:,} bytes; {kind} may be at most {limit:,} bytes here"


def read_input(path, kind, limit, before_reading=None):
    """The bytes of the regular file at `path` (at most `limit` of them); `kind` names it in messages ("a mesh file").

    before_reading(): called once the file is known to be a regular file, before a byte is read (a
    check of the path that should not cost a read, such as its suffix).
    """
    path = os.fspath(path)
    try:
        before = os.stat(path)
    except FileNotFoundError:
        raise InputError(path, "", missing=True) from None
    except OSError as exc:
        raise InputError(path, f"cannot be read: {exc.strerror}") from None
    # Checked before opening, so that a device is never opened (opening some has effects of its own) ...
    reason = _not_regular(before.st_mode, kind)
    if reason:
        raise InputError(path, reason)
    try:
        descriptor = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY | os.O_CLOEXEC)
    except OSError as exc:
        raise InputError(path, f"cannot be read: {exc.strerror}") from None
    with open(descriptor, "rb", buffering=0) as file:
        # ... and again on what was opened, in case the path was replaced in between.
        opened = os.fstat(descriptor)
        reason = _not_regular(opened.st_mode, kind)
        if reason:
            raise InputError(path, reason)
        if before_reading is not None:
            before_reading()
        if opened.st_size > limit:
            raise InputError(path, _too_big(opened.st_size, kind, limit))
        try:
            data = file.read(limit + 1)
        except OSError as exc:
            raise InputError(path, f"cannot be read: {exc.strerror}") from None
    if len(data) > limit:  # a file that grew while it was read, or one whose size says less (/proc's)
        raise InputError(path, f"has more than {limit:,} bytes (its size said {opened.st_size:,}); {kind} may be "
                               f"at most {limit:,} bytes here")
    return data


def file_limit():
    """The most bytes a mesh or image file (or a file a mesh file references, or an archive's contents) may
    have: parsing takes up to PARSE_BYTES_PER_FILE_BYTE times the file's size, which must fit in the memory
    available. Where that is unknown (not Linux) the bound is 2^40 bytes, none in practice."""
    available = available_memory()
    return 2**40 if available is None else available // PARSE_BYTES_PER_FILE_BYTE


@functools.cache
def _resolver_class():
    from trimesh.resolvers import FilePathResolver

    class Resolver(FilePathResolver):
        """trimesh's resolver of files beside a mesh file, each read with read_input."""

        def __init__(self, source, kind, limit):
            super().__init__(source)
            self.kind, self.limit = kind, limit

        def get(self, name):
            # what FilePathResolver.get reads (references.resolve follows its rule), read with read_input
            reference = references.resolve(self.parent, name)
            if reference.path is not None:
                return read_input(reference.path, self.kind, self.limit)
            if reference.reason.startswith("outside"):
                raise ValueError(f"{name!r} is {reference.reason}")
            raise FileNotFoundError(name)

        def namespaced(self, namespace):
            return Resolver(os.path.join(self.parent, namespace), self.kind, self.limit)

    return Resolver


def trimesh_resolver(path, kind, limit):
    """A trimesh resolver for the files `path` references (see the module docstring)."""
    return _resolver_class()(path, kind, limit)

"""Writing files whole or not at all: every file pendviz writes (outputs, the derivation and
kernel caches, the asymptotics cache) goes through a temporary file in the same folder that is
renamed over the target only once complete, so a failure or an interrupt never leaves a
half-written file nor destroys an older one."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

from .errors import InputError

__all__ = [
    "Elsewhere",
    "write_atomic",
    "write_text_atomic",
    "write_bytes_atomic",
    "check_folder",
    "save_document",
    "json_text",
    "load_document",
]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


class Elsewhere:
    """What a writer given to :func:`write_atomic` returns to have its file renamed to ``path``
    instead of the target (e.g. an interrupted writer's whole part, beside an older file).

    Parameters
    ----------
    path : Path
        Where the file goes instead.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)


def write_atomic(path: str | Path, write: Callable[[Path], object]) -> Path:
    """Call ``write(tmp)`` to fill a temporary file beside ``path``, then rename it to ``path``
    (mode 0666 less the umask, like a plainly created file), or where ``write`` says by returning
    an :class:`Elsewhere`; anything else it returns is ignored. On any error, or KeyboardInterrupt,
    the temporary file is removed and ``path`` is left as it was. Returns where the file went.

    Parameters
    ----------
    path : str or Path
        The file to write.
    write : callable
        ``write(tmp)`` fills the temporary file.

    Returns
    -------
    Path
        Where the file went.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=path.suffix or ".tmp")
    except OSError as e:
        raise InputError(f"cannot write {str(path)!r}: {e.strerror or e}") from None
    os.close(fd)
    try:
        dest = write(Path(tmp))
        target = dest.path if isinstance(dest, Elsewhere) else path
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
        return target
    except OSError as e:  # a full disk, a vanished folder: one line, the old file kept
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise InputError(f"cannot write {str(path)!r}: {e.strerror or e}") from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_text_atomic(path: str | Path, text: str) -> None:
    """:func:`write_atomic` of a text file (UTF-8).

    Parameters
    ----------
    path : str or Path
        The file to write.
    text : str
        Its contents.

    Returns
    -------
    None
    """
    write_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """:func:`write_atomic` of a binary file.

    Parameters
    ----------
    path : str or Path
        The file to write.
    data : bytes
        Its contents.

    Returns
    -------
    None
    """
    write_atomic(path, lambda tmp: tmp.write_bytes(data))


def check_folder(folder: Path, *, create: bool = False) -> Path:
    """Check, before any work, that outputs can be written in ``folder`` (``create``: make it
    if missing, as for the default ``recordings/``); :class:`InputError` naming what is in the way.

    Parameters
    ----------
    folder : Path
        Where outputs go.
    create : bool
        Make it if missing.

    Returns
    -------
    Path
        ``folder``.
    """
    blocking = next((f for f in (folder, *folder.parents) if f.exists() and not f.is_dir()), None)
    if blocking is not None:
        raise InputError(f"output folder {str(folder)!r}: {str(blocking)!r} is a file; allowed: a folder")
    if create and not folder.exists():
        folder.mkdir(parents=True)
    if not folder.is_dir():
        raise InputError(f"output folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise InputError(f"output folder {str(folder)!r} is not writable")
    return folder


def save_document(path: str | Path, document: Callable[[], dict], table: Callable[[], str] | None = None) -> Path:  # type: ignore[type-arg]
    """Write a result by ``path``'s suffix, atomically: ``.json`` the ``document()`` (finite
    numbers only: a NaN or an infinity is written as null), ``.csv`` the ``table()``; anything
    else is an :class:`InputError`. Returns the path.

    Parameters
    ----------
    path : str or Path
        ``.json`` or ``.csv``.
    document : callable
        Makes the JSON document.
    table : callable, optional
        Makes the CSV text (None: CSV is refused).

    Returns
    -------
    Path
        ``path``.
    """

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".csv" and table is not None:
        write_text_atomic(path, table())
        return path
    if suffix != ".json":
        allowed = ".json, .csv" if table is not None else ".json"
        raise InputError(f"{str(path)!r} has an unknown format; allowed: {allowed}")

    write_text_atomic(path, json_text(document()))
    return path


def json_text(doc: object, *, indent: int | None = 1, ensure_ascii: bool = True) -> str:
    """``doc`` as JSON with finite numbers only: a NaN or an infinity (which JSON has not; Python
    would write ``NaN``, which other readers refuse) becomes null.

    Parameters
    ----------
    doc : object
        Plain data (dicts, lists, numbers, strings).
    indent : int, optional
        JSON indentation (None: one line).
    ensure_ascii : bool
        Escape non-ASCII characters.

    Returns
    -------
    str
        The JSON text.
    """
    import json
    import math

    def finite(x: object) -> object:
        if isinstance(x, float) and not math.isfinite(x):
            return None
        if isinstance(x, dict):
            return {k: finite(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [finite(v) for v in x]
        return x

    try:
        return json.dumps(doc, indent=indent, allow_nan=False, ensure_ascii=ensure_ascii)
    except ValueError:  # a non-finite number somewhere
        return json.dumps(finite(doc), indent=indent, allow_nan=False, ensure_ascii=ensure_ascii)


def load_document(path: str | Path, schema: str, required: str) -> dict:  # type: ignore[type-arg]
    """The JSON document at ``path`` written with ``schema`` (or before documents were versioned:
    none, but the key ``required``); :class:`InputError` naming the file otherwise.

    Parameters
    ----------
    path : str or Path
        The JSON file.
    schema : str
        The document's schema name.
    required : str
        A key an unversioned document of this kind holds.

    Returns
    -------
    dict
        The document.
    """
    import json

    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except OSError as e:
        raise InputError(f"cannot read {str(path)!r}: {e.strerror or e}") from None
    except ValueError:
        raise InputError(f"{str(path)!r} is not JSON; allowed: a document written by pendviz") from None
    name, _, version = schema.rpartition("/")
    found = doc.get("schema") if isinstance(doc, dict) else None
    if not isinstance(doc, dict) or (found is None and required not in doc):
        raise InputError(f"{str(path)!r} is no {name} document (no {required!r})")
    if found is not None:
        found_name, _, found_version = str(found).rpartition("/")
        if found_name != name or not found_version.isdigit() or int(found_version) > int(version):
            raise InputError(f"{str(path)!r} holds {found!r}; allowed: {name} up to version {version}")
    return doc

"""The file under the MCAP sink: every write checked, so a write that fails (a full disk, a
file-size limit) stops the run with one clear error instead of a flood of the Foxglove SDK's own
(its writer gets this Python file object, not a path). Rerun's writer keeps its own file: the room
check before each piece (:mod:`pendviz.record._room`) keeps it from failing."""

from __future__ import annotations

import io
import logging
from pathlib import Path


class WriteFailed(Exception):
    """A sink could not write its file.

    Parameters
    ----------
    path : Path
        The file.
    error : OSError
        The operating system's reason (its ``strerror`` is the message's end).
    """

    def __init__(self, path: Path, error: OSError) -> None:
        self.path, self.error = path, error
        super().__init__(f"cannot write {path}: {error.strerror or error}")


class CheckedFile(io.RawIOBase):
    """A binary file that keeps the first write error (``failed``) and refuses writes after it."""

    def __init__(self, path: Path) -> None:
        super().__init__()
        self.path = Path(path)
        self._f = open(self.path, "wb")  # noqa: SIM115 (closed in close())
        self.failed: WriteFailed | None = None

    def writable(self) -> bool:
        return True

    def seekable(self) -> bool:
        return True

    def write(self, data: bytes | bytearray | memoryview) -> int:  # type: ignore[override]
        if self.failed is not None:
            raise self.failed.error
        try:
            self._f.write(data)
            return len(data)
        except OSError as e:
            self.failed = WriteFailed(self.path, e)
            raise

    def seek(self, offset: int, whence: int = 0) -> int:
        return self._f.seek(offset, whence)

    def tell(self) -> int:
        return self._f.tell()

    def flush(self) -> None:
        if self.failed is None and not self._f.closed:
            try:
                self._f.flush()
            except OSError as e:
                self.failed = WriteFailed(self.path, e)
                raise

    def check(self) -> None:
        """Raise the write error, if any."""
        if self.failed is not None:
            raise self.failed

    def close(self) -> None:
        if not self._f.closed:
            try:
                self._f.close()  # flushes: may fail on a full disk
            except OSError as e:
                self.failed = self.failed or WriteFailed(self.path, e)
        super().close()


class _DropWriteErrors(logging.Filter):
    """The Foxglove SDK logs every message it cannot write; the sink reports the first failure."""

    def filter(self, record: logging.LogRecord) -> bool:
        return not record.getMessage().startswith("error logging message: McapError")


def quiet_foxglove_write_errors() -> None:
    logger = logging.getLogger("foxglove.log_sink_set")
    if not any(isinstance(f, _DropWriteErrors) for f in logger.filters):
        logger.addFilter(_DropWriteErrors())

"""Inputs that cannot hang or exhaust memory, outputs that are whole or absent.

- read_regular(): an input file (scene, camera path, heightmap, glTF, its buffers and images) is
  a regular file, read once, at most `limit` bytes: a FIFO, /dev/zero or a terminal is refused
  before any read (opened non-blocking, checked with fstat), not waited on or read without end.
- inside(): a resource a scene file names resolves (symlinks followed) inside the allowed folders.
- atomic_output() / atomic_dir(): a file or folder is written under a temporary name beside the
  target and renamed into place only when complete; on any error, SIGINT or SIGTERM the temporary
  is removed. Temporaries are named `.NAME.atoll-PID-XXXX.tmp`: after a SIGKILL (which nothing
  can catch) the next write beside them removes those whose process is gone.
- signals_as_errors(): SIGTERM and SIGHUP raise Interrupted (a KeyboardInterrupt, as SIGINT
  does) so that the cleanup above runs; later signals are ignored while it does.
"""

from __future__ import annotations

import errno
import os
import re
import shutil
import signal
import stat
import sys
import tempfile
import threading
from contextlib import contextmanager
from pathlib import Path

from .errors import UsageError

_TEMP = re.compile(r"^\.(?P<name>.*)\.atoll-(?P<pid>\d+)-[A-Za-z0-9_]+\.tmp$")


def kind_of(mode: int) -> str:
    for test, what in ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a directory")):
        if test(mode):
            return what
    return "not a regular file"



def read_regular(path: str | Path, shown: str, limit: int, length: int | None = None) -> bytes:
    """The bytes of a regular file (the first `length` of them if given), refusing anything else,
    or a file over `limit` bytes, with one UsageError line that starts with `shown`."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except ValueError as e:   # an embedded NUL
        raise UsageError(f"{shown}: not a usable file name ({e})") from None
    except FileNotFoundError:
        raise UsageError(f"{shown}: no such file") from None
    except OSError as e:
        raise UsageError(f"{shown}: cannot read it ({e.strerror or e})") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise UsageError(f"{shown}: {kind_of(st.st_mode)}, expected a regular file")
        want = st.st_size if length is None else length
        if want > limit:
            raise UsageError(f"{shown}: {want} bytes, more than the {limit} allowed")
        if length is not None and st.st_size < length:
            raise UsageError(f"{shown}: {st.st_size} bytes, expected at least {length}")
        os.set_blocking(fd, True)
        chunks, got = [], 0
        while got < want:                       # a file that grows while read stops at its size
            b = os.read(fd, min(want - got, 1 << 24))
            if not b:
                break
            chunks.append(b)
            got += len(b)
        return b"".join(chunks)
    except OSError as e:
        raise UsageError(f"{shown}: cannot read it ({e.strerror or e})") from None
    finally:
        os.close(fd)


def check_regular(path: str | Path, shown: str, limit: int) -> int:
    """Refuse what read_regular() would, without reading: the file's size."""
    try:
        st = os.stat(path)
    except ValueError as e:   # an embedded NUL
        raise UsageError(f"{shown}: not a usable file name ({e})") from None
    except FileNotFoundError:
        raise UsageError(f"{shown}: no such file") from None
    except OSError as e:
        raise UsageError(f"{shown}: cannot read it ({e.strerror or e})") from None
    if not stat.S_ISREG(st.st_mode):
        raise UsageError(f"{shown}: {kind_of(st.st_mode)}, expected a regular file")
    if st.st_size > limit:
        raise UsageError(f"{shown}: {st.st_size} bytes, more than the {limit} allowed")
    return st.st_size


def inside(path: Path, roots: list[Path]) -> bool:
    """Whether `path`, symlinks resolved, lies in one of `roots` (resolved too)."""
    p = Path(os.path.realpath(path))
    return any(p.is_relative_to(Path(os.path.realpath(r))) for r in roots)


# ------------------------------------------------------------------ outputs


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:       # EPERM: someone else's live process
        return True
    return True


def clean_stale(folder: Path, name: str | None = None) -> None:
    """Remove the temporaries of dead processes beside a target (for `name`, or all)."""
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return
    for e in entries:
        m = _TEMP.match(e.name)
        if not m or (name is not None and m.group("name") != name) or _alive(int(m.group("pid"))):
            continue
        try:
            if e.is_dir(follow_symlinks=False):
                shutil.rmtree(e.path, ignore_errors=True)
            else:
                os.unlink(e.path)
        except OSError:
            pass


def _prefix(name: str) -> str:
    return f".{name}.atoll-{os.getpid()}-"


def _readable(path: str, mode: int) -> None:
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, mode & ~umask)   # mkstemp/mkdtemp make 0600/0700: an output is as readable as any


@contextmanager
def atomic_output(path: str | Path):
    """Yield a temporary path beside `path`; when the block ends without an error it is renamed
    into place, else removed: a crash or a signal never leaves a partial output."""
    path = Path(path)
    check_interrupt()
    clean_stale(path.parent, path.name)
    fd, tmp = tempfile.mkstemp(prefix=_prefix(path.name), suffix=".tmp", dir=path.parent)
    try:
        os.close(fd)
        yield Path(tmp)
        check_interrupt()
        _readable(tmp, 0o666)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


_LAST = ("frame.json", "index.html")   # what says a capture is complete: moved in last


def _merge(src: Path, dst: Path) -> None:
    dst.mkdir(exist_ok=True)
    entries = sorted(src.iterdir(), key=lambda p: (p.name in _LAST, p.name))
    for e in entries:
        if e.is_dir() and not e.is_symlink():
            _merge(e, dst / e.name)
        else:
            os.replace(e, dst / e.name)


@contextmanager
def atomic_dir(out: str | Path):
    """Yield an empty temporary folder beside `out`; when the block ends without an error it
    becomes `out` (renamed into place; into an existing non-empty folder its files are moved in,
    frame.json and index.html last), else it is removed, with any parent folder made for it."""
    out = Path(os.path.abspath(out))
    made = []
    for q in reversed(out.parents):
        if not q.exists():
            q.mkdir()
            made.append(q)
    clean_stale(out.parent, out.name)
    try:
        tmp = Path(tempfile.mkdtemp(prefix=_prefix(out.name), suffix=".tmp", dir=out.parent))
    except OSError:   # a folder that exists in one we may not write: the temporary goes inside it
        if not out.is_dir():
            raise
        clean_stale(out)
        tmp = Path(tempfile.mkdtemp(prefix=_prefix(out.name), suffix=".tmp", dir=out))
    try:
        yield tmp
        check_interrupt()
        _readable(str(tmp), 0o777)
        try:
            if out.is_symlink() or tmp.parent == out:   # a link to a folder: filled, not replaced
                raise OSError(errno.EEXIST, "a symbolic link, or the temporary inside")
            os.rename(tmp, out)             # absent, or an empty folder: replaced at once
        except OSError as e:
            if e.errno not in (errno.ENOTEMPTY, errno.EEXIST, errno.EBUSY) or not out.is_dir():
                raise
            _merge(tmp, out)
            shutil.rmtree(tmp, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        for q in reversed(made):
            try:
                q.rmdir()
            except OSError:
                pass
        raise


# ------------------------------------------------------------------ signals


class Interrupted(KeyboardInterrupt):
    """SIGTERM or SIGHUP (SIGINT raises a plain KeyboardInterrupt): unwinds like Ctrl-C."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


_SIGNALS = tuple(getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n))
_pending: list[int] = []   # a signal that came while wgpu's code ran: raised at the next check_interrupt()


def _in_wgpu(frame) -> bool:
    """Whether the interrupted code is wgpu's (maybe a cffi callback, which would swallow the
    exception: print it and return, the run going on as if nothing had happened)."""
    import wgpu

    root = os.path.dirname(wgpu.__file__)
    while frame is not None:
        if frame.f_code.co_filename.startswith(root):
            return True
        frame = frame.f_back
    return False


def check_interrupt() -> None:
    """Raise the signal that came while wgpu's code ran (Renderer methods and every atomic
    write call this: a frame interrupted on the GPU side ends there)."""
    if _pending:
        signum = _pending.pop()
        raise KeyboardInterrupt() if signum == signal.SIGINT else Interrupted(signum)


@contextmanager
def signals_as_errors():
    """SIGINT, SIGTERM and SIGHUP raise in the main thread (the first one: the rest are ignored
    until the block ends, so the cleanup it starts runs to its end)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        for s in _SIGNALS:
            signal.signal(s, signal.SIG_IGN)
        if "wgpu" in sys.modules and _in_wgpu(frame):
            _pending[:] = [signum]
            return
        raise KeyboardInterrupt() if signum == signal.SIGINT else Interrupted(signum)

    old = {s: signal.getsignal(s) for s in _SIGNALS}
    for s in _SIGNALS:
        signal.signal(s, handler)
    try:
        yield
        check_interrupt()   # one that came in the last wgpu call: the command did not finish cleanly
    finally:
        _pending.clear()
        for s, h in old.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)


def signal_number(e: KeyboardInterrupt) -> int:
    return getattr(e, "signum", signal.SIGINT)


def check_out_dir(path: str | Path, option: str = "--out") -> Path:
    """Before any work: `path` is a folder or can be made one (a symlink loop, a dangling link, a
    file in the way or an unwritable parent are refused now, not after the render)."""
    try:
        return _check_out_dir(path, option)
    except ValueError as e:   # an embedded NUL
        raise UsageError(f"{option} {path}: not a usable name ({e})") from None


def _check_out_dir(path, option: str) -> Path:
    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        st = None
        if os.path.lexists(p):
            raise UsageError(f"{option} {path}: a symbolic link to nothing") from None
    except OSError as e:   # ELOOP, ENOTDIR, ENAMETOOLONG, EACCES
        raise UsageError(f"{option} {path}: {e.strerror or e}") from None
    if st is not None and not stat.S_ISDIR(st.st_mode):
        raise UsageError(f"{option} {path}: exists and is not a directory")
    folder = p if st is not None else None
    for q in ([] if folder else Path(os.path.abspath(p)).parents):
        try:
            qs = os.stat(q)
        except FileNotFoundError:
            if os.path.lexists(q):
                raise UsageError(f"{option} {path}: {q} is a symbolic link to nothing") from None
            continue
        except OSError as e:
            raise UsageError(f"{option} {path}: {q}: {e.strerror or e}") from None
        if not stat.S_ISDIR(qs.st_mode):
            raise UsageError(f"{option} {path}: {q} is not a directory")
        folder = q
        break
    try:   # write permission bits lie to root (and about /proc): create and remove a real file
        fd, tmp = tempfile.mkstemp(prefix=_prefix("probe"), suffix=".tmp", dir=folder)
        os.close(fd)
        os.unlink(tmp)
    except OSError as e:
        raise UsageError(f"{option} {path}: not writable ({e.strerror or e})") from None
    return p


class _GuardedStream:
    """sys.stdout whose write errors (a closed pipe, /dev/full) raise StdoutError, and which
    then drops what is left, so that the interpreter's exit flush does not print a traceback."""

    def __init__(self, stream):
        self._stream = stream

    def _guard(self, fn, *a):
        try:
            return fn(*a)
        except OSError as e:
            try:
                devnull = os.open(os.devnull, os.O_WRONLY)
                os.dup2(devnull, self._stream.fileno())
                os.close(devnull)
            except (OSError, ValueError, AttributeError):
                pass
            from .errors import AtollError

            raise AtollError(f"standard output: {e.strerror or e}") from None

    def write(self, text):
        return self._guard(self._stream.write, text)

    def flush(self):
        return self._guard(self._stream.flush)

    def __getattr__(self, name):
        return getattr(self._stream, name)


@contextmanager
def guarded_stdout():
    import sys

    old = sys.stdout
    sys.stdout = _GuardedStream(old)
    try:
        yield
        sys.stdout.flush()
    finally:
        sys.stdout = old


@contextmanager
def open_image(source):
    """PIL's Image.open without its DecompressionBombWarning on stderr: callers check the size
    from the header themselves (PIL still refuses past twice its pixel limit)."""
    import warnings

    from PIL import Image

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", Image.DecompressionBombWarning)
        with Image.open(source) as im:
            yield im

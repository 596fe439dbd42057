"""numba's on-disk kernel cache: loaded cheaply, and shared by several processes at once (parallel warm-up,
``serve --workers N``).

Loading. Before each cache look-up numba refreshes its whole target context: it imports and installs every
typing and lowering registry (numba.cpython.*, numba.np.*, typed containers, jitclass: 0.18 s of CPU, once per
process), which compiling needs and loading does not. A loaded kernel needs numba's runtime (NRT) and the C
symbols of the context (registered when it is created), so ``install`` makes a look-up initialise only the
runtime (and numba.cpython.hashing, whose import registers the hash secret's symbols); a cache miss compiles,
and numba's compiler refreshes the context itself first. A new process that only loads kernels saves the 0.18 s.

numba writes each cache file atomically (a temporary file, then ``os.replace``), but adding an entry is a
read-modify-write of the function's index (``.nbi``) followed by writing a data file (``.nbc``) whose number
is picked from that index. Two processes adding signatures of the same function at once can lose an index
entry (a later miss: harmless) or pick the same number, so that the index maps one signature to the machine
code of another (a wrong call). Two processes that miss the same kernel also both compile it, each for the
whole compile time. ``install`` closes both gaps with POSIX advisory locks (``fcntl.flock``) in the cache
folder:

- every cache write holds ``.glyphmask-write.lock`` exclusively (writes take milliseconds), every read holds
  it shared, so an index and its data file are seen together;
- a process that misses a signature takes that signature's compile lock before compiling; a second process
  missing it waits for the first and then loads its result from the cache instead of compiling it again. A
  waiter gives up after ``COMPILE_WAIT_S`` and compiles itself (a stuck holder cannot stall a server), and a
  holder's locks end with its process, however it ends.

Where ``fcntl`` is missing (Windows) no locks are installed: numba's own behaviour, every process compiling
what it misses.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import time

__all__ = ["COMPILE_WAIT_S", "install"]

#: How long a process waits for another one compiling the same kernel before compiling it itself (s).
COMPILE_WAIT_S = 300.0

_installed = False


def _lock_file(path: str):
    return os.open(path, os.O_RDWR | os.O_CREAT, 0o666)


@contextlib.contextmanager
def _flock(path: str, mode: int):
    import fcntl

    try:
        fd = _lock_file(path)
    except OSError:  # read-only cache folder: nothing can be written there anyway
        yield
        return
    try:
        fcntl.flock(fd, mode)
        yield
    finally:
        os.close(fd)  # closing releases the lock


def install() -> None:
    """Patch numba's cache classes (once per process; before any kernel compiles or loads)."""
    global _installed
    if _installed:
        return
    _installed = True
    from numba.core import caching, dispatcher
    from numba.core.runtime import rtsys

    def load_only(self, sig, target_context):  # numba's Cache.load_overload without target_context.refresh()
        rtsys.initialize(target_context)
        import numba.cpython.hashing  # noqa: F401  (its import adds the hash secret's symbols to LLVM)

        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)

    caching.Cache.load_overload = load_only  # type: ignore[method-assign]  # patching numba on purpose
    try:
        import fcntl
    except ImportError:
        return
    file_cls, cache_cls = caching.IndexDataCacheFile, caching.Cache
    save, load = file_cls.save, file_cls.load
    load_overload, save_overload = cache_cls.load_overload, cache_cls.save_overload
    compile_ = dispatcher.Dispatcher.compile
    holding: dict[tuple[int, str], int] = {}  # (id(cache), repr(sig)) -> the compile lock's descriptor

    def write_lock(self) -> str:
        return os.path.join(self._cache_path, ".glyphmask-write.lock")

    def locked_save(self, key, data):
        with _flock(write_lock(self), fcntl.LOCK_EX):
            return save(self, key, data)

    def locked_load(self, key):
        with _flock(write_lock(self), fcntl.LOCK_SH):
            return load(self, key)

    def compile_lock_path(self, sig, target_context) -> str:
        key = self._index_key(sig, target_context.codegen())
        digest = hashlib.blake2b(repr(key).encode(), digest_size=8).hexdigest()
        return os.path.join(self._cache_path, f"{self._cache_file._index_name}.{digest}.compiling")

    def waiting_load_overload(self, sig, target_context):
        cres = load_overload(self, sig, target_context)
        if cres is not None or not self._enabled:
            return cres
        try:
            fd = _lock_file(compile_lock_path(self, sig, target_context))
        except OSError:
            return None
        deadline = time.monotonic() + COMPILE_WAIT_S
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:  # another process compiles it now
                if time.monotonic() > deadline:
                    os.close(fd)
                    return None
                time.sleep(0.05)
        cres = load_overload(self, sig, target_context)  # it may have finished meanwhile
        if cres is not None:
            os.close(fd)
            return cres
        holding[(id(self), repr(sig))] = fd  # ours to compile: released once saved (or failed)
        return None

    def release(self, sig) -> None:
        fd = holding.pop((id(self), repr(sig)), None)
        if fd is not None:
            os.close(fd)

    def releasing_save_overload(self, sig, data):
        try:
            return save_overload(self, sig, data)
        finally:
            release(self, sig)

    def releasing_compile(self, sig):
        try:
            return compile_(self, sig)
        finally:
            cache = getattr(self, "_cache", None)
            if cache is not None:
                release(cache, sig)

    file_cls.save, file_cls.load = locked_save, locked_load  # type: ignore[method-assign]  # patching numba on purpose
    # patching numba on purpose:
    cache_cls.load_overload, cache_cls.save_overload = waiting_load_overload, releasing_save_overload  # type: ignore[method-assign]
    dispatcher.Dispatcher.compile = releasing_compile  # type: ignore[method-assign]  # patching numba on purpose

"""Context: worker threads, log and progress callbacks, cancellation and the memory limit."""
from __future__ import annotations

import logging
import threading
from typing import Any, Callable, List, Optional

from ._ffi import ffi, lib
from ._handle import Handle
from .errors import CancelledError, check, error_for

#: A progress callback: (stage, fraction in [0, 1]) -> truthy to cancel (None/False continues).
ProgressCallback = Callable[[str, float], Optional[bool]]
#: A log callback: (level, message); levels are the `logging` module's.
LogCallback = Callable[[int, str], None]

_LEVELS = {lib.LG_LOG_DEBUG: logging.DEBUG, lib.LG_LOG_INFO: logging.INFO,
           lib.LG_LOG_WARNING: logging.WARNING, lib.LG_LOG_ERROR: logging.ERROR}
_logger = logging.getLogger("lightgraph")


class _Callbacks:
    """What the C callbacks reach through their `user` pointer. Kept apart from the Context so
    the handle does not make a reference cycle; exceptions raised by a callback are kept here
    and re-raised by the call that was cancelled because of them."""

    def __init__(self) -> None:
        self.log: Optional[LogCallback] = None
        self.progress: Optional[ProgressCallback] = None
        self.error: Optional[BaseException] = None
        self.lock = threading.Lock()


@ffi.def_extern()
def lg_py_log(user, level, message):  # noqa: D401 - called by the library
    callbacks = ffi.from_handle(user)
    text = ffi.string(message).decode("utf-8", "replace")
    try:
        if callbacks.log is not None:
            callbacks.log(_LEVELS.get(level, logging.INFO), text)
    except BaseException:  # a log callback must never take the library down
        _logger.exception("lightgraph log callback failed")


@ffi.def_extern()
def lg_py_progress(user, stage, fraction):
    callbacks = ffi.from_handle(user)
    if callbacks.progress is None:
        return 0
    try:
        return 1 if callbacks.progress(ffi.string(stage).decode(), float(fraction)) else 0
    except BaseException as error:  # cancel, and re-raise from the call that was stopped
        with callbacks.lock:
            if callbacks.error is None:
                callbacks.error = error
        return 1


class Context(Handle):
    """A library context. Every object and call takes one (`context=`); the default context
    (`Context.default()`) uses all hardware threads and logs through the `lightgraph` logger.

    Args:
        threads: worker threads (0 = all hardware threads).
        progress: called as progress(stage, fraction); return True to cancel the call, which
            then raises CancelledError. An exception raised inside it cancels too, and is raised
            by the cancelled call.
        log: called as log(level, message) with `logging` levels; default: the `lightgraph` logger.
        log_level: the minimum level passed on (a `logging` level).
        memory_limit: bytes a graph, bake, volume or light caches may plan to keep (0 = no limit).
        color_config: path of the OpenColorIO config colours are managed by (None: $OCIO, else
            the built-in one). Lights and scenes made afterwards convert their colours into its
            working space (the scene_linear role); see `set_color_config`.
    """

    _default: Optional["Context"] = None
    _default_lock = threading.Lock()

    def __init__(self, threads: int = 0, progress: Optional[ProgressCallback] = None,
                 log: Optional[LogCallback] = None, log_level: int = logging.WARNING,
                 memory_limit: int = 0, color_config: Optional[str] = None):
        out = ffi.new("lg_context**")
        check(lib.lg_context_create(out))
        super().__init__(out[0], lib.lg_context_release)
        self._callbacks = _Callbacks()
        self._user = ffi.new_handle(self._callbacks)
        self.threads = threads
        self.set_log(log if log is not None else self._to_logger, log_level)
        self.set_progress(progress)
        if memory_limit:
            self.memory_limit = memory_limit
        if color_config is not None:
            self.set_color_config(color_config)

    @staticmethod
    def _to_logger(level: int, message: str) -> None:
        _logger.log(level, message)

    @classmethod
    def default(cls) -> "Context":
        """The shared context used when a call is given none."""
        with cls._default_lock:
            if cls._default is None or cls._default.closed:
                cls._default = cls()
            return cls._default

    @property
    def threads(self) -> int:
        return self._threads

    @threads.setter
    def threads(self, value: int) -> None:
        check(lib.lg_context_set_threads(self.cdata, value))
        self._threads = value

    @property
    def memory_limit(self) -> int:
        return getattr(self, "_memory_limit", 0)

    @memory_limit.setter
    def memory_limit(self, value: int) -> None:
        check(lib.lg_context_set_memory_limit(self.cdata, value))
        self._memory_limit = value

    def set_color_config(self, path: Optional[str]) -> None:
        """Loads the OpenColorIO config at `path` (None or "": $OCIO, else the built-in one).
        Objects made afterwards convert their colours into its working space; objects made
        before keep theirs, and a scene refuses lights of another working space."""
        self.call(lib.lg_context_set_color_config, self.cdata, str(path or "").encode())

    @property
    def color_config(self) -> str:
        """Where the colour config came from: its path, or "built-in"."""
        source = ffi.new("const char**")
        self.call(lib.lg_context_color_config, self.cdata, source, ffi.NULL)
        return ffi.string(source[0]).decode()

    @property
    def working_space(self) -> str:
        """The colour space renders happen in: the config's scene_linear role (e.g. "ACEScg")."""
        space = ffi.new("const char**")
        self.call(lib.lg_context_color_config, self.cdata, ffi.NULL, space)
        return ffi.string(space[0]).decode()

    def color_names(self, kind: str, display: Optional[str] = None) -> List[str]:
        """The config's names of one kind: "spaces", "displays", "views" (of `display`, default
        the config's default display) or "looks", in the config's order."""
        kinds = {"spaces": lib.LG_COLOR_SPACES, "displays": lib.LG_COLOR_DISPLAYS,
                 "views": lib.LG_COLOR_VIEWS, "looks": lib.LG_COLOR_LOOKS}
        if kind not in kinds:
            raise ValueError(f"kind is {kind!r}; expected one of {', '.join(kinds)}")
        which = ffi.NULL if display is None else display.encode()
        count = ffi.new("size_t*")
        self.call(lib.lg_color_name_count, self.cdata, kinds[kind], which, count)
        name = ffi.new("const char**")
        names = []
        for index in range(count[0]):
            self.call(lib.lg_color_name, self.cdata, kinds[kind], which, index, name)
            names.append(ffi.string(name[0]).decode())
        return names

    def set_progress(self, progress: Optional[ProgressCallback]) -> None:
        """Sets (or clears, with None) the progress callback. Not while a call runs."""
        self._callbacks.progress = progress
        fn = lib.lg_py_progress if progress is not None else ffi.NULL
        check(lib.lg_context_set_progress_callback(self.cdata, fn, self._user))

    def set_log(self, log: Optional[LogCallback], level: int = logging.WARNING) -> None:
        """Sets (or clears, with None) the log callback and its minimum `logging` level."""
        self._callbacks.log = log
        lg_level = max((lg for lg, py in _LEVELS.items() if py <= level), default=lib.LG_LOG_DEBUG)
        fn = lib.lg_py_log if log is not None else ffi.NULL
        check(lib.lg_context_set_log_callback(self.cdata, fn, self._user, lg_level))

    def call(self, function: Callable[..., int], *args: Any) -> None:
        """Calls a library function that takes this context (the GIL is released meanwhile) and
        raises on failure; an exception raised by a callback during the call is raised here."""
        status = function(*args)
        if status == lib.LG_OK:
            return
        error = error_for(status)
        with self._callbacks.lock:
            callback_error, self._callbacks.error = self._callbacks.error, None
        if callback_error is not None and isinstance(error, CancelledError):
            raise callback_error
        raise error


def resolve(context: Optional[Context]) -> Context:
    return context if context is not None else Context.default()

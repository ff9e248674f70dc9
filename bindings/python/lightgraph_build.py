"""cffi builder of `lightgraph._ffi`, in API (out-of-line) mode.

The declarations are taken from `include/lightgraph.h` itself, and the generated extension
#includes that same header, so the C compiler checks every declaration cffi uses against the
real one: a binding that disagrees with the library does not build.

Where the library is found, in order: $LIGHTGRAPH_DIR (an install prefix with include/ and
lib/), `pkg-config lightgraph`, then the source tree this package sits in (include/ and the
CMake build directory $LIGHTGRAPH_BUILD_DIR, default build/).
"""
import os
import re
import shlex
import subprocess
from pathlib import Path

from cffi import FFI

HERE = Path(__file__).resolve().parent
TREE = HERE.parent.parent


def _pkg_config(*args):
    try:
        out = subprocess.run(["pkg-config", *args, "lightgraph"], check=True, capture_output=True, text=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return shlex.split(out.stdout)


def locate_library():
    """(include_dirs, library_dirs) of liblightgraph."""
    prefix = os.environ.get("LIGHTGRAPH_DIR")
    if prefix:
        prefix = Path(prefix)
        libdirs = [d for d in (prefix / "lib", prefix / "lib64") if d.is_dir()]
        return [str(prefix / "include")], [str(d) for d in libdirs] or [str(prefix / "lib")]
    cflags, libs = _pkg_config("--cflags"), _pkg_config("--libs")
    if cflags is not None and libs is not None:
        return [f[2:] for f in cflags if f.startswith("-I")], [f[2:] for f in libs if f.startswith("-L")]
    build = Path(os.environ.get("LIGHTGRAPH_BUILD_DIR", TREE / "build"))
    return [str(TREE / "include")], [str(build)]


def header_declarations(header_text):
    """The header reduced to what cffi's cdef parser takes: no preprocessor logic, no LG_API,
    integer macros as `#define NAME ...` (their values come from the compiler)."""
    text = re.sub(r"/\*.*?\*/", "", header_text, flags=re.S)
    lines, skipping = [], 0
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("#ifdef __cplusplus"):
            skipping += 1
            continue
        if skipping:
            if stripped.startswith("#endif"):
                skipping -= 1
            continue
        define = re.match(r"#\s*define\s+(LG_[A-Z0-9_]+)\s+(-?\d+)\b", stripped)
        if define:
            lines.append(f"#define {define.group(1)} ...")
            continue
        if stripped.startswith("#"):
            continue
        lines.append(line.replace("LG_API ", ""))
    return "\n".join(lines)


CALLBACKS = """
extern "Python" void lg_py_log(void* user, int32_t level, const char* message);
extern "Python" int32_t lg_py_progress(void* user, const char* stage, double fraction);
"""

include_dirs, library_dirs = locate_library()
header = next((Path(d) / "lightgraph.h" for d in include_dirs if (Path(d) / "lightgraph.h").is_file()), None)
if header is None:
    raise RuntimeError(f"lightgraph.h not found in {include_dirs}: build the library first or set LIGHTGRAPH_DIR")

ffibuilder = FFI()
ffibuilder.cdef(header_declarations(header.read_text()) + CALLBACKS)
ffibuilder.set_source(
    "lightgraph._ffi",
    "#include <lightgraph.h>",
    include_dirs=include_dirs,
    library_dirs=library_dirs,
    libraries=["lightgraph"],
    # The extension finds the library where it was built against, without LD_LIBRARY_PATH.
    runtime_library_dirs=library_dirs,
)

if __name__ == "__main__":
    ffibuilder.compile(verbose=True)

"""Writes the C source of `lightgraph._ffi`, the binding's cffi extension in API (out-of-line) mode.

The declarations are taken from `include/lightgraph.h` itself, and the generated source
#includes that same header, so the C compiler checks every declaration cffi uses against the
real one: a binding that disagrees with the library does not build.

CMake runs this (bindings/python/CMakeLists.txt, during `pip install`) and compiles the result:

    python lightgraph_build.py --header include/lightgraph.h --emit lightgraph_ffi.c
"""
import argparse
import re
from pathlib import Path

from cffi import FFI

# The Python functions the library calls back (lightgraph.context).
CALLBACKS = """
extern "Python" void lg_py_log(void* user, int32_t level, const char* message);
extern "Python" int32_t lg_py_progress(void* user, const char* stage, double fraction);
"""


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


def make_builder(header: Path) -> FFI:
    builder = FFI()
    builder.cdef(header_declarations(header.read_text()) + CALLBACKS)
    builder.set_source("lightgraph._ffi", "#include <lightgraph.h>")
    return builder


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--header", type=Path, required=True, help="lightgraph.h")
    parser.add_argument("--emit", type=Path, required=True, help="the C file to write")
    args = parser.parse_args()
    if not args.header.is_file():
        parser.error(f"{args.header}: no such header")
    make_builder(args.header).emit_c_code(str(args.emit))


if __name__ == "__main__":
    main()

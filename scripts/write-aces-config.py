#!/usr/bin/env python3
"""Writes the ACES CG config in the version OpenColorIO 2.1 (Debian 12's) reads, for the tests.

usage: write-aces-config.py OUT.ocio

PyPI's opencolorio (in .venv) carries the Academy's configs built in; the one for OCIO 2.1 is
`cg-config-v1.0.0_aces-v1.3_ocio-v2.1`. Its serialisation lists as inactive some display spaces
that only later versions define, and OCIO 2.1 warns about each on every load: the list is cut to
the spaces the file defines. Nothing else changes, so the file is the studio config as shipped.
"""
import sys

import PyOpenColorIO as ocio

CONFIG = "cg-config-v1.0.0_aces-v1.3_ocio-v2.1"


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    config = ocio.Config.CreateFromBuiltinConfig(CONFIG)
    defined = {space.getName() for space in config.getColorSpaces(ocio.SEARCH_REFERENCE_SPACE_ALL,
                                                                   ocio.COLORSPACE_ALL)}
    defined |= set(config.getNamedTransformNames(ocio.NAMEDTRANSFORM_ALL))
    inactive = [name.strip() for name in config.getInactiveColorSpaces().split(",") if name.strip()]
    kept = list(dict.fromkeys(name for name in inactive if name in defined))
    config.setInactiveColorSpaces(", ".join(kept))
    config.validate()
    config.serialize(sys.argv[1])


if __name__ == "__main__":
    main()

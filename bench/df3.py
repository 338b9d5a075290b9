#!/usr/bin/env python3
"""Command line of `dsrbench.df3`: convert a raw volume to POV-Ray's df3 density file.

    bench/df3.py IN.raw OUT.df3 --dims NX,NY,NZ [--dtype u8] [--endian little]
                 [--header-bytes 0] [--range LO,HI]

See `bench/dsrbench/df3.py` for the format and the value mapping.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from dsrbench.df3 import main  # noqa: E402

if __name__ == "__main__":
    main()

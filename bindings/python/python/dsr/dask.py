"""``dsr animate ... --scheduler URL`` and ``dsr render ... --scheduler URL``:
the CLI's work handed to an existing Dask scheduler.

``python -m dsr.dask animate SCENE.toml -o OUT [--orbit N] ...`` connects
a ``dask.distributed.Client`` to ``--scheduler`` and runs ``dsr.animate``
(one task per frame) or ``dsr.render_tiles`` (one task per tile) with it.
The flags are the CLI's; see ``dsr animate --help``. Install with
``pip install './bindings/python[dask]'``.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

from . import _animate
from ._dsr import Scene

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="dsr", description="dsr on a Dask cluster")
    sub = p.add_subparsers(dest="command", required=True)
    a = sub.add_parser("animate")
    a.add_argument("scene")
    a.add_argument("-o", "--output", required=True)
    a.add_argument("--orbit", type=int)
    a.add_argument("--elevation", type=float)
    a.add_argument("--iso-sweep")
    a.add_argument("--fps", type=float, default=24.0)
    r = sub.add_parser("render")
    r.add_argument("input")
    r.add_argument("-o", "--output", required=True)
    r.add_argument("--tile", type=int, default=1024)
    for s in (a, r):
        s.add_argument("--scheduler", required=True)
        s.add_argument("--width", type=int)
        s.add_argument("--height", type=int)
        s.add_argument("--samples", type=int)
        s.add_argument("-q", "--quiet", action="store_true")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        from dask.distributed import Client
    except ImportError as e:
        print(f"dsr: error: --scheduler needs Dask: pip install './bindings/python[dask]' ({e})", file=sys.stderr)
        return 2
    try:
        scene = Scene.load(args.scene if args.command == "animate" else args.input)
        image = {k: getattr(args, k) for k in ("width", "height", "samples") if getattr(args, k) is not None}
        if image:
            scene.set_image(**image)
        with Client(args.scheduler) as client:
            if args.command == "animate":
                sweep = None
                if args.iso_sweep is not None:
                    a, b, n = args.iso_sweep.split(":")
                    sweep = (float(a), float(b), int(n))
                n = _animate.animate(
                    scene,
                    args.output,
                    orbit=args.orbit,
                    elevation=args.elevation,
                    iso_sweep=sweep,
                    fps=args.fps,
                    client=client,
                    progress=not args.quiet,
                )
                if not args.quiet:
                    print(f"dsr: {n} frames to {args.output}", file=sys.stderr)
            else:
                _animate.render_tiles(
                    scene, scene.width, scene.height, args.tile, client=client, path=args.output
                )
    except KeyboardInterrupt:
        print("dsr: cancelled (Ctrl-C)", file=sys.stderr)
        return 130
    except (ValueError, OSError, RuntimeError, TimeoutError) as e:
        print(f"dsr: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

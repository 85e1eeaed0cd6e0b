"""The `atoll` command: render | capture | passes. Thin: parses, checks, calls the API.

Every failure the user can fix prints one line, `atoll: error: ...`, and exits non-zero.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from pathlib import Path

from .errors import AtollError, UsageError


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse prints usage + message; we print one line
        from .cli_help import did_you_mean

        raise UsageError(did_you_mean(self, message))


def _triple(text: str) -> tuple[float, float, float]:
    try:
        parts = tuple(float(p) for p in text.split(","))
    except ValueError:
        parts = ()
    if len(parts) != 3 or not all(abs(p) < 1e7 for p in parts):
        raise argparse.ArgumentTypeError(f"expected X,Y,Z in metres, got {text!r}")
    return parts


def _names(text: str) -> tuple[str, ...]:
    return tuple(n.strip() for n in text.split(",") if n.strip())


def _shorthands() -> list:
    """(pass, setting, Setting) for every pass setting with a command-line flag."""
    from .frame.frame import build_passes

    return [(p.name, k, st) for p in build_passes() for k, st in p.settings.items() if st.flag]


def _add_frame_options(p: argparse.ArgumentParser) -> None:
    first = len(p._actions)
    p.add_argument("--scene", default=None, metavar="FILE.toml",
                   help="a scene file (terrain, objects, lights, sun, weather, cameras); options given "
                        "here win over its values")
    p.add_argument("--assets", default=None, metavar="DIR",
                   help="a folder the scene file's heightmap and glTF files may also come from (by default "
                        "they must lie in the scene file's own folder)")
    p.add_argument("--width", type=int, default=1280, help="output width in pixels (default 1280)")
    p.add_argument("--height", type=int, default=720, help="output height in pixels (default 720)")
    p.add_argument("--seed", type=int, default=1, help="island seed (default 1)")
    p.add_argument("--time", default="17:00", help="local solar time HH:MM (default 17:00)")
    p.add_argument("--latitude", type=float, default=12.0, help="degrees north (default 12)")
    p.add_argument("--day", type=int, default=172, help="day of the year (default 172, midsummer)")
    p.add_argument("--camera", default=None, help="camera preset: overview (default), beach, summit, sea")
    p.add_argument("--eye", type=_triple, default=None, help="camera position X,Y,Z (with --look-at)")
    p.add_argument("--look-at", type=_triple, default=None, help="point the camera looks at X,Y,Z")
    p.add_argument("--disable", type=_names, default=(), help="passes to switch off, comma-separated")
    p.add_argument("--exposure", type=float, default=1.0, help="exposure multiplier (default 1)")
    p.add_argument("--seconds", type=float, default=0.0,
                   help="animation time in seconds (wind, waves, clouds; default 0)")
    p.add_argument("--preset", default=None, metavar="QUALITY",
                   help="quality preset: low, medium, high, very_high (default: medium on the software "
                        "adapter, very_high on a GPU)")
    p.add_argument("--set", action="append", default=[], metavar="PASS.KEY=VALUE",
                   help="override a pass parameter (repeatable; `atoll passes` lists them)")
    fx = p.add_argument_group("camera effects, snow and the HUD")
    fx.add_argument("--camera-velocity", type=_triple, default=None, metavar="VX,VY,VZ",
                    help="camera velocity in m/s over the frame time: motion blur from the movement")
    fx.add_argument("--camera-from", type=_triple, default=None, metavar="X,Y,Z",
                    help="last frame's eye position, looking at the same point (a pan): motion blur")
    for pass_name, key, st in _shorthands():   # settings that declare a flag (graph/declare.py Setting)
        fx.add_argument(f"--{st.flag}", type=float, default=None, metavar=st.metavar,
                        help=f"{st.doc} (--set {pass_name}.{key}; {st.describe()}, default {st.default:g})")
    fx.add_argument("--snow", type=float, default=0.0, metavar="AMOUNT", help="snow cover 0..10 (default 0)")
    fx.add_argument("--frozen-sea", action="store_true", help="the sea as ice (with --snow)")
    fx.add_argument("--hud", action="store_true", help="draw the HUD (compass, bars, ammo, a line of text)")
    fx.add_argument("--weapon", choices=("on", "off"), default="off",
                    help="the first-person weapon (own depth range, weapon_mask for camera effects; default off)")
    fx.add_argument("--timings", action="store_true", help="overlay each pass's GPU ms of the previous frame")
    p.add_argument("--clutter", type=int, default=0, metavar="N",
                   help="scatter N distinct boulders (~1000 triangles each) over the island: the report's "
                        "scale is --clutter 2000 (default 0)")
    p.add_argument("--adapter", default=None, choices=None,
                   help="auto (default: a GPU, else lavapipe), gpu or cpu; also ATOLL_ADAPTER")
    from .cli_help import group_frame_options

    group_frame_options(p, first)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="atoll", description="The Crysis frame, re-created on WebGPU: a procedural island.")
    parser.add_argument("--version", action="version", version=f"atoll {__import__('atoll').__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    r = sub.add_parser("render", help="render the island to a PNG")
    r.add_argument("--out", default="out/island.png", help="PNG to write (default out/island.png)")
    _add_frame_options(r)
    c = sub.add_parser("capture", help="render and write every resource of the frame, with frame.json")
    c.add_argument("--out", required=True, help="directory to write")
    c.add_argument("--report", action="store_true",
                   help="also write DIR/index.html: the frame pass by pass, self-contained, opens offline")
    c.add_argument("--no-npy", action="store_true",
                   help="PNGs and frame.json only: no raw NAME.npy per resource (a tenth of the size)")
    _add_frame_options(c)
    v = sub.add_parser("view", help="open a window: fly over the island, switch effects, inspect buffers")
    v.add_argument("--scale", type=float, default=1.0, help="render at this fraction of the window size (0.25..1)")
    v.add_argument("--frames", type=int, default=None, help="close after N frames (for timing runs)")
    v.add_argument("--screenshots", default="out", help="folder for screenshots, key P (default out)")
    v.add_argument("--stats", default=None, metavar="PATH", help="on close, write the viewer's median timings as JSON")
    _add_frame_options(v)
    sub.add_parser("passes", help="list the frame's passes and what each reads and writes")
    b = sub.add_parser("bench", help="time the frame pass by pass over N frames")
    b.add_argument("--frames", type=int, default=20, help="frames to time after the warm-up (default 20)")
    b.add_argument("--warmup", type=int, default=2, help="frames before timing starts (default 2)")
    b.add_argument("--json", default=None, metavar="PATH", help="also write the results as JSON")
    b.add_argument("--sync", action="store_true",
                   help="also time each pass alone, submitted and waited for (per-pass wall time)")
    b.add_argument("--throughput", action="store_true",
                   help="frames per second and Python ms a frame in a steady loop without readback")
    b.add_argument("--orbit", type=float, default=0.0, metavar="DEG",
                   help="with --throughput: move the eye DEG degrees a frame about the camera's target "
                        "(a moving camera; default 0, still)")
    _add_frame_options(b)
    g = sub.add_parser("gallery", help="the camera presets at several hours, snow and night, on one contact sheet")
    g.add_argument("--out", required=True, help="directory to write: sheet.png, tiles/, index.html")
    g.add_argument("--width", type=int, default=320, help="each tile's width (default 320)")
    g.add_argument("--height", type=int, default=180, help="each tile's height (default 180)")
    g.add_argument("--jpeg", default=None, metavar="PATH", help="also write the sheet as a JPEG of at most 400 KB")
    from .sequence import command as sequence_command

    sequence_command.add_parser(sub, _add_frame_options)
    from .cli_help import decorate

    decorate(parser)
    return parser


# argparse dest -> Settings field, for the options a scene file can also set
_SETTING_OF = {"width": "width", "height": "height", "seed": "seed", "time": "time", "latitude": "latitude",
               "day": "day_of_year", "camera": "camera", "eye": "eye", "look_at": "look_at", "disable": "disable",
               "exposure": "exposure", "preset": "quality", "seconds": "seconds", "camera_from": "camera_from",
               "camera_velocity": "camera_velocity", "snow": "snow", "frozen_sea": "frozen_sea", "weapon": "weapon",
               "clutter": "clutter"}
_DEST_OF = {v: k for k, v in _SETTING_OF.items()}


def _given(args) -> set[str]:
    """The options written on the command line (not left at their defaults): the same words
    parsed again with every default suppressed."""
    parser = build_parser()
    for sub in parser._subparsers._group_actions[0].choices.values():
        for action in sub._actions:
            action.default = argparse.SUPPRESS
    return set(vars(parser.parse_args(args.argv)))


def _settings(args):
    from .api import Settings

    if (args.eye is None) != (args.look_at is None):
        raise UsageError("--eye and --look-at go together")
    from .graph.settings import check, parse_assignment, resolve

    params: dict = {}
    for text in args.set:
        pass_name, key, value = parse_assignment(text)
        params.setdefault(pass_name, {})[key] = value
    # effect switches are shorthands for their pass's parameter (an explicit --set wins)
    for pass_name, key, st in _shorthands():
        value = getattr(args, st.flag.replace("-", "_"), None)
        if value is not None:
            try:
                check(pass_name, key, st, value)
            except UsageError:   # name the option the user typed, not the --set it stands for
                raise UsageError(f"--{st.flag} {value:g}: must be within {st.describe()}") from None
            params.setdefault(pass_name, {}).setdefault(key, value)
    for option in ("hud", "timings"):
        if getattr(args, option, False):
            params.setdefault("ui", {}).setdefault(option, 1)
    values = {field: getattr(args, dest) for dest, field in _SETTING_OF.items()}
    values["weapon"] = args.weapon == "on"
    if args.scene:   # the file's values over the defaults, the options given here over the file's
        given = _given(args)
        s = Settings.from_scene(args.scene, params=params, assets=args.assets,
                                **{f: v for f, v in values.items() if _DEST_OF[f] in given})
    else:
        if args.assets is not None:
            raise UsageError("--assets goes with --scene")
        s = Settings(params=params, **values)
    s.validate()
    from .frame.frame import build_passes, pass_names

    resolve(build_passes(), s.params)
    from .scene.scene import PRESET_ABOUT

    cameras = list(PRESET_ABOUT) + [c[0] for c in (s.scene.cameras if s.scene else ()) if c[0] not in PRESET_ABOUT]
    if s.camera is not None and s.camera not in cameras:
        raise UsageError(f"unknown camera {s.camera!r} (presets: {', '.join(cameras)})")
    unknown = [n for n in s.disable if n not in pass_names()]
    if unknown:
        raise UsageError(f"--disable: unknown pass {unknown[0]!r} (passes: {', '.join(pass_names())})")
    return s


def _writable_file(path: str, option: str = "--out", suffix: str | None = ".png") -> Path:
    """Check before any work that `path` can be written (its folder is created if needed)."""
    p = Path(path)
    if suffix and p.suffix.lower() != suffix:
        raise UsageError(f"{option} {path}: the output must be a {suffix} file")
    if p.is_dir():
        raise UsageError(f"{option} {path}: is a directory")
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(f"{option} {path}: cannot create {p.parent}: {e.strerror}") from None
    _probe_write(p.parent, f"{path}", option)
    return p


def _probe_write(folder: Path, shown: str, option: str = "--out") -> None:
    """Write permission bits lie to root (and about /proc): create and remove a real file."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=".atoll-probe-", dir=folder)
        os.close(fd)
        os.unlink(tmp)
    except OSError as e:
        raise UsageError(f"{option} {shown}: not writable ({e.strerror})") from None


def _writable_dir(path: str) -> Path:
    from .io_safety import check_out_dir

    return check_out_dir(path)


def _progress(msg: str) -> None:
    print(f"atoll: {msg}", file=sys.stderr, flush=True)


def cmd_render(args) -> int:
    from .api import Renderer

    settings = _settings(args)
    out = _writable_file(args.out)
    t0 = time.perf_counter()
    from .progress import FirstFrameStatus

    with FirstFrameStatus() as status:   # a one-line status while the first frame is built (> 1 s)
        renderer = Renderer(args.adapter, progress=status)
        frame = renderer.render(settings)
    try:
        frame.save(out)
    except OSError as e:
        raise AtollError(f"--out {args.out}: {e.strerror or e}") from None
    tot = frame.totals()
    gpu = f", GPU {tot['gpu_ms']:.1f} ms" if tot["gpu_ms"] is not None else ""
    _progress(f"wrote {out} ({settings.width}x{settings.height}, {frame.adapter['device']}, "
              f"frame {frame.wall_ms:.0f} ms{gpu}, total {time.perf_counter() - t0:.1f} s)")
    return 0


def cmd_capture(args) -> int:
    from .api import Renderer, write_capture

    settings = _settings(args)
    out = _writable_dir(args.out)
    from .progress import FirstFrameStatus

    with FirstFrameStatus() as status:   # a one-line status while the first frame is built (> 1 s)
        renderer = Renderer(args.adapter, progress=status, keep_transients=True)   # every pass's scratch too
        if args.report:  # the report shows resources between their writers: snapshot them in this frame
            from .report import plan_snapshots

            plan_snapshots(renderer.prepare(settings))
        frame = renderer.render(settings)
        renderer.progress = None
    arrays: dict | None = {} if args.report and args.no_npy else None
    from .io_safety import atomic_dir

    try:   # everything into a temporary folder beside DIR, renamed into place when complete
        with atomic_dir(out) as tmp:
            files = write_capture(renderer, frame, tmp, npy=not args.no_npy, keep=arrays)
            size = sum(f.stat().st_size for f in files if f.is_file())
            if args.report:
                from .report import write_report

                page = out / write_report(tmp, renderer, settings, arrays=arrays).relative_to(tmp)
    except OSError as e:
        raise AtollError(f"--out {args.out}: {e.strerror or e}") from None
    resources = len({f.name.split(".")[0] for f in files if f.name != "frame.json"})
    _progress(f"wrote {len(files)} files to {out} (frame.json, {resources} resources"
              f"{', no .npy' if args.no_npy else ''}; {size / 1e6:.1f} MB)")
    if args.report:
        _progress(f"wrote {page}")
    return 0


def cmd_view(args) -> int:
    from . import viewer

    if not 0.25 <= args.scale <= 1.0:
        raise UsageError(f"--scale {args.scale}: must be within 0.25..1")
    if args.frames is not None and args.frames < 1:
        raise UsageError(f"--frames {args.frames}: must be at least 1")
    settings = _settings(args)
    stats = _writable_file(args.stats, "--stats", ".json") if args.stats else None
    v = viewer.run(settings, adapter=args.adapter, scale=args.scale, frames=args.frames,
                   screenshot_dir=args.screenshots)
    if stats:
        import json

        from .io_safety import atomic_output

        with atomic_output(stats) as tmp:
            tmp.write_text(json.dumps(v.summary(), indent=2))
    return 0


def _scale_text(scale, defaults: dict) -> str:
    """A Tex scale: a number, or a setting of its pass (name or (name, factor)) at its default."""
    if isinstance(scale, tuple):
        return f"{defaults[scale[0]] * scale[1]:g} ({scale[1]:g} {scale[0]})"
    return f"{defaults[scale]:g} ({scale})" if isinstance(scale, str) else f"{scale:g}"


def cmd_passes(args) -> int:
    from .frame.frame import build_passes
    from .graph import FrameGraph
    from .graph.settings import settings_of

    graph = FrameGraph(build_passes())
    for i, p in enumerate(graph.describe(), 1):
        print(f"{i:2d}. {p['name']:<10} {p['purpose']}")
        print(f"    reads:  {', '.join(p['reads']) or '-'}")
        print(f"    writes: {', '.join(p['writes'])}")
        for key, st in settings_of(graph.passes[i - 1]).items():   # the pass's typed settings
            presets = "; presets: " + ", ".join(f"{k} {v:g}" for k, v in st.presets.items()) if st.presets else ""
            print(f"    --set {p['name']}.{key}={st.default:g}  ({st.describe()}{presets}) {st.doc}".rstrip())
    print("\nresources:")
    defaults = {name: {k: v.default for k, v in settings_of(graph.owner[name]).items()} for name in graph.resources}
    for name, t in graph.resources.items():
        size = f"{t.fixed[0]}x{t.fixed[1]}" if t.fixed else (
            f"{t.scale:g} x screen" if isinstance(t.scale, (int, float)) else f"setting {t.scale} x screen")
        kind = " (scratch, pooled)" if name in graph.transient else ""
        print(f"  {name:<13} {t.format:<14} {size:<11} {t.about}{kind}")
    return 0


def cmd_bench(args) -> int:
    from . import bench

    settings = _settings(args)
    if not 1 <= args.frames <= 100000 or not 0 <= args.warmup <= 1000:
        raise UsageError("--frames must be 1..100000 and --warmup 0..1000")
    if args.orbit and not args.throughput:
        raise UsageError("--orbit needs --throughput")
    if not math.isfinite(args.orbit) or abs(args.orbit) > 180:
        raise UsageError("--orbit must be -180..180 degrees a frame")
    out = _writable_file(args.json, "--json", ".json") if args.json else None
    if args.throughput:
        result = bench.throughput(settings, frames=args.frames, warmup=args.warmup, adapter=args.adapter,
                                  orbit=args.orbit)
        print(bench.throughput_table(result))
    else:
        result = bench.run(settings, frames=args.frames, warmup=args.warmup, adapter=args.adapter, sync=args.sync)
        print(bench.table(result))
    if out:
        bench.write_json(result, out)
    return 0


def cmd_sequence(args) -> int:
    from .sequence import command as sequence_command

    return sequence_command.run(args, _settings(args), _writable_file)


def cmd_gallery(args) -> int:
    from . import gallery
    from .api import Settings

    Settings(width=args.width, height=args.height).validate()   # a bad size: one line, before any work
    jpeg = _writable_file(args.jpeg, "--jpeg", ".jpg") if args.jpeg else None
    sheet = gallery.run(_writable_dir(args.out), args.width, args.height, jpeg)
    _progress(f"wrote {sheet}, {Path(args.out) / 'index.html'}" + (f", {jpeg}" if jpeg else ""))
    return 0


COMMANDS = {"render": cmd_render, "capture": cmd_capture, "passes": cmd_passes, "bench": cmd_bench,
            "sequence": cmd_sequence, "gallery": cmd_gallery}
COMMANDS["view"] = cmd_view


def main(argv: list[str] | None = None) -> int:
    from .notes import print_notes_to_stderr

    print_notes_to_stderr()
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        args.argv = sys.argv[1:] if argv is None else list(argv)   # _given() reads them again
        if not args.command:
            parser.print_help()
            return 2
        from .io_safety import guarded_stdout, signals_as_errors

        with signals_as_errors(), guarded_stdout():
            return COMMANDS[args.command](args)
    except AtollError as e:
        print(f"atoll: error: {e}", file=sys.stderr)
        return e.exit_code
    except KeyboardInterrupt as e:   # SIGINT, SIGTERM, SIGHUP (io_safety): temporaries removed on the way
        import signal

        from .io_safety import signal_number

        n = signal_number(e)
        print(f"atoll: error: interrupted ({signal.Signals(n).name})", file=sys.stderr)
        return 128 + n
    except OSError as e:   # anything the commands did not name: still one line
        print(f"atoll: error: {e.strerror or e}" + (f": {e.filename}" if e.filename else ""), file=sys.stderr)
        return 1
    except MemoryError:
        print("atoll: error: out of memory (try a smaller --width/--height)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    raise SystemExit(main())

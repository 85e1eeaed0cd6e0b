"""Help texts for the `atoll` command: a description and examples per subcommand, the shared frame
options in titled groups, and "did you mean" for close misspellings of subcommands and options."""

from __future__ import annotations

import argparse
import difflib
import re
import textwrap

DESCRIPTIONS = {
    "render": "Render one frame of the island (or of a --scene file) to a PNG.",
    "capture": "Render one frame and write every resource of its frame graph: NAME.png (viewable), "
               "NAME.npy (raw values, unless --no-npy) and frame.json (passes, timings, parameters); "
               "--report adds index.html, the frame taken apart pass by pass.",
    "view": "Open a window on the live frame: a fly camera, the passes switched on and off, the time of "
            "day, quality and resolution scale, and an inspector for every resource of the frame.",
    "passes": "List the frame's passes in order: what each does, the resources it reads and writes, and "
              "its parameters (set them with --set PASS.KEY=VALUE); then every resource with its format "
              "and size.",
    "bench": "Time the frame pass by pass: medians and spreads of GPU ms (timestamp queries) and CPU "
             "encode ms over --frames N frames after --warmup, draw calls, triangles, peak memory.",
    "sequence": "Render a camera path (TOML [[keyframe]] tables) to numbered PNGs, optionally encoded to "
                "an mp4; resumable, frame-for-frame identical however it is split, and frame-parallel "
                "on Ray.",
    "gallery": "Render the four camera presets at dawn, noon, dusk, moonrise, night and in snow into one "
               "contact sheet (DIR/sheet.png), each tile as DIR/tiles/CAMERA-NAME.png and an index.html "
               "with the settings of every tile, with a progress bar; --jpeg also writes a small JPEG.",
}

EXAMPLES = {
    "render": """\
  atoll render --out out/beach.png --camera beach --time 17:30
  atoll render --scene examples/scene.toml --preset low --width 640 --height 360
  atoll render --eye 300,-200,40 --look-at 0,0,30 --set bloom.threshold=1.2 --disable sun_shafts""",
    "capture": """\
  atoll capture --out out/frame --camera sea
  atoll capture --report --no-npy --out out/frame --width 640 --height 360   # open out/frame/index.html""",
    "view": """\
  atoll view --camera beach
  atoll view --scene examples/scene.toml --scale 0.5 --preset low""",
    "passes": """\
  atoll passes
  atoll passes | grep -A3 bloom""",
    "bench": """\
  atoll bench --camera beach --width 1280 --height 720 --frames 10 --sync --json out/bench.json
  atoll bench --throughput --width 640 --height 360 --frames 30""",
    "gallery": """\
  atoll gallery --out out/gallery
  atoll gallery --out out/gallery --width 240 --height 135 --jpeg docs/gallery.jpg""",
    "sequence": """\
  atoll sequence --path examples/beach_path.toml --fps 24 --out out/beach --video out/beach.mp4
  atoll sequence --path examples/fly.toml --range 0:48 --out out/fly --ray --workers 2""",
}

USAGE = {
    "render": "atoll render [--out PNG] [frame options]",
    "capture": "atoll capture --out DIR [--report] [--no-npy] [frame options]",
    "view": "atoll view [--scale S] [--frames N] [--screenshots DIR] [--stats JSON] [frame options]",
    "passes": "atoll passes",
    "bench": "atoll bench [--frames N] [--warmup N] [--sync | --throughput] [--json PATH] [frame options]",
    "gallery": "atoll gallery --out DIR [--width W] [--height H] [--jpeg PATH]",
    "sequence": "atoll sequence --path FILE --out DIR [--range A:B] [--fps F] [--video MP4] [--ray [ADDRESS]] "
                "[frame options]",
}

MAIN_EPILOG = """\
examples:
  atoll render --out out/island.png            the island at 1280x720
  atoll capture --report --out out/frame       every buffer, and the frame pass by pass as HTML
  atoll passes                                 the frame's passes and their parameters
  atoll COMMAND --help                         each command's options and examples

frame options (render, capture, view, bench, sequence): size, scene, sun, camera, quality, passes
and camera effects, listed in groups under each command's --help."""

# (title, dests) of the shared frame options, in the order shown
GROUPS = (
    ("frame: size and scene", ("scene", "width", "height", "seed", "clutter", "adapter")),
    ("frame: sun and camera", ("time", "latitude", "day", "seconds", "camera", "eye", "look_at")),
    ("frame: quality and passes", ("preset", "disable", "set", "exposure")),
)


def group_frame_options(p: argparse.ArgumentParser, first: int) -> None:
    """Move the frame options added to `p` since action number `first` from its plain option list
    into titled groups (argparse prints groups in the order they were made: after the command's own
    options)."""
    actions = p._actions[first:]
    by_dest = {a.dest: a for a in actions}
    for title, dests in GROUPS:
        group = p.add_argument_group(title)
        for d in dests:
            a = by_dest.get(d)
            if a is None or a not in p._optionals._group_actions:
                continue
            p._optionals._group_actions.remove(a)
            group._group_actions.append(a)
    # the camera-effects group was made inside the frame options: keep it last
    fx = [g for g in p._action_groups if g.title and g.title.startswith("camera effects")]
    for g in fx:
        p._action_groups.remove(g)
        p._action_groups.append(g)


def decorate(parser: argparse.ArgumentParser) -> None:
    """Descriptions and examples on every subcommand; the main help's examples."""
    parser.epilog = MAIN_EPILOG
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        p.formatter_class = argparse.RawDescriptionHelpFormatter
        if name in DESCRIPTIONS:
            p.description = textwrap.fill(DESCRIPTIONS[name], 100)
        if name in USAGE:
            p.usage = USAGE[name]
        if name in EXAMPLES:
            p.epilog = "examples:\n" + EXAMPLES[name]


def _options(parser: argparse.ArgumentParser) -> list[str]:
    opts = list(parser._option_string_actions)
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            for p in a.choices.values():
                opts += list(p._option_string_actions)
    return sorted(set(o for o in opts if o.startswith("--")))


def did_you_mean(parser: argparse.ArgumentParser, message: str) -> str:
    """argparse's message with a suggestion for a misspelt subcommand or option, when one is close."""
    m = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
    if m:
        choices = re.findall(r"'([^']*)'", m.group(2)) or [c.strip() for c in m.group(2).split(",")]
        close = difflib.get_close_matches(m.group(1), choices, n=1, cutoff=0.6)
        if close:
            return f"{message}: did you mean {close[0]!r}?"
        return message
    m = re.search(r"unrecognized arguments: (.*)", message)
    if m:
        hints = []
        known = _options(parser)
        for word in m.group(1).split():
            if word.startswith("--"):
                close = difflib.get_close_matches(word.split("=", 1)[0], known, n=1, cutoff=0.7)
                if close:
                    hints.append(close[0])
        if hints:
            return f"{message}: did you mean {' '.join(hints)}?"
    return message

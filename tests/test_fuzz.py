"""Bad input, fuzzed: argument vectors, --set, Settings through the API and output paths either
pass validation or are refused with one UsageError line; never another exception. A handful of
subprocess cases check the whole promise (one `atoll: error:` line, no traceback, no file).

Validation-level fuzzing is in-process and cheap (150 examples each); ATOLL_FUZZ_EXAMPLES=N runs more.
"""

from __future__ import annotations

import math
import os

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from atoll import cli
from atoll.api import Settings
from atoll.errors import AtollError, UsageError
from atoll.frame.frame import build_passes
from atoll.graph.settings import parse_assignment, resolve
from fuzzing import TALLY, check_corrupted_copies, check_outcome, run_atoll, truncated_and_flipped

EXAMPLES = int(os.environ.get("ATOLL_FUZZ_EXAMPLES", "150"))
fuzz = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

weird_numbers = st.one_of(
    st.integers(-10**12, 10**12).map(str), st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["nan", "inf", "-inf", "1e400", "-0", "0x10", "1_000", "", " ", "½", "٣", "1e-400", "+5"]))
weird_text = st.one_of(st.text(max_size=30), st.sampled_from(["", "..", "/", "\u202e", "a" * 5000, "-", "--"]))
OPTIONS = ["--width", "--height", "--seed", "--time", "--latitude", "--day", "--camera", "--eye", "--look-at",
           "--disable", "--exposure", "--seconds", "--preset", "--set", "--camera-velocity", "--camera-from",
           "--dof", "--chroma-shift", "--radial-blur", "--wet-screen", "--snow", "--adapter", "--weapon"]
option_value = st.tuples(st.sampled_from(OPTIONS + ["--bogus", "-x", "--hud", "--frozen-sea"]),
                         st.one_of(weird_numbers, weird_text,
                                   st.lists(weird_numbers, min_size=0, max_size=4).map(",".join)))


def _validate_argv(argv: list[str]):
    """What the CLI does before it creates a device: parse, build Settings, validate them."""
    args = cli.build_parser().parse_args(argv)
    return cli._settings(args)


@fuzz
@given(st.lists(option_value, max_size=6))
def test_fuzzed_argument_vectors_validate_or_refuse(pairs):
    argv = ["render", "--out", "/tmp/robust-never-written.png"]
    for option, value in pairs:
        argv += [option, value]
    TALLY["argv (in-process)", "cases"] += 1
    try:
        s = _validate_argv(argv)
    except UsageError as e:
        assert str(e) and "\n" not in str(e)
        TALLY["argv (in-process)", "refused"] += 1
        return
    except SystemExit as e:  # argparse's --help/--version paths only
        assert e.code == 0
        return
    # accepted: everything is in range, so the renderer can take it
    assert 1 <= s.width <= 8192 and 1 <= s.height <= 8192
    for v in (s.eye, s.look_at, s.camera_from, s.camera_velocity):
        assert v is None or all(math.isfinite(x) for x in v)
    TALLY["argv (in-process)", "accepted"] += 1


set_text = st.one_of(
    st.builds(lambda p, k, v: f"{p}.{k}={v}", st.sampled_from([p.name for p in build_passes()] + ["nope", ""]),
              st.sampled_from(["taps", "amount", "density_scale", "quality", "grid_x", "smoke_count", "x", ""]),
              st.one_of(weird_numbers, st.integers(0, 20).map(str))),   # some in range, to be accepted
    weird_text)


@fuzz
@given(st.lists(set_text, min_size=1, max_size=2))
def test_fuzzed_set_assignments_validate_or_refuse(texts):
    TALLY["--set", "cases"] += 1
    try:
        params: dict = {}
        for t in texts:
            p, k, v = parse_assignment(t)
            params.setdefault(p, {})[k] = v
        out = resolve(build_passes(), params)
    except UsageError as e:
        assert "\n" not in str(e)
        TALLY["--set", "refused"] += 1
        return
    for values in out.values():
        assert all(math.isfinite(float(v)) and abs(float(v)) <= 1e6 for v in values.values())
    TALLY["--set", "accepted"] += 1


anything = st.one_of(st.none(), st.booleans(), st.integers(-10**20, 10**20), st.floats(), st.text(max_size=8),
                     st.tuples(st.floats(), st.floats(), st.floats()), st.lists(st.integers(), max_size=4),
                     st.dictionaries(st.text(max_size=6), st.floats(), max_size=2))
FIELDS = ["width", "height", "seed", "time", "latitude", "day_of_year", "camera", "eye", "look_at", "disable",
          "exposure", "seconds", "dt", "params", "quality", "camera_from", "camera_velocity", "snow"]


@fuzz
@given(st.dictionaries(st.sampled_from(FIELDS), anything, min_size=1, max_size=4))
def test_fuzzed_settings_through_the_api_validate_or_refuse(fields):
    TALLY["Settings (API)", "cases"] += 1
    s = Settings(**fields)
    try:
        s.validate()
        resolve(build_passes(), s.params)
    except UsageError as e:
        assert "\n" not in str(e)
        TALLY["Settings (API)", "refused"] += 1
        return
    TALLY["Settings (API)", "accepted"] += 1


@pytest.mark.parametrize("settings_kw,needle", [
    (dict(width=100000), "--width 100000"),
    (dict(width=0), "--width 0"),
    (dict(height=-3), "--height -3"),
    (dict(eye=(float("nan"), 0.0, 10.0), look_at=(0.0, 0.0, 0.0)), "--eye"),
    (dict(eye=(0.0, 0.0, 10.0), look_at=(0.0, float("inf"), 0.0)), "--look-at"),
    (dict(seconds=float("nan")), "--seconds"),
    (dict(dt=-1.0), "dt"),
    (dict(params={"vegetation": {"density_scale": 1e9}}), "vegetation.density_scale"),
    (dict(params={"ssao": {"taps": 1e6}}), "ssao.taps"),
    (dict(params={"sun_shadows": {"split_ratio": -1.0}}), "sun_shadows.split_ratio"),
    (dict(params={"weapon": {"far": float("nan")}}), "weapon.far"),
])
def test_absurd_settings_are_refused_before_anything_is_allocated(renderer, settings_kw, needle):
    """The renderer refuses them in validation: no texture is created (wgpu's live count holds)."""
    from atoll.memory import gpu_counts

    before = gpu_counts()["total"]["count"]
    with pytest.raises(UsageError, match=needle.replace(".", r"\.")):
        renderer.render(Settings(**{"width": 32, "height": 18, **settings_kw}))
    assert gpu_counts()["total"]["count"] == before


@fuzz
@given(st.text(min_size=1, max_size=40))
def test_fuzzed_output_paths_are_checked_or_refused(tmp_path_factory, name):
    root = tmp_path_factory.mktemp("paths")
    for check, arg in ((cli._writable_file, str(root / name)), (cli._writable_dir, str(root / name)),
                       (cli._writable_file, name if name.startswith("/") else str(root / "sub" / name))):
        TALLY["output paths", "cases"] += 1
        try:
            check(arg)
        except UsageError as e:
            assert "\n" not in str(e)
            TALLY["output paths", "refused"] += 1
            continue
        TALLY["output paths", "accepted"] += 1


# -- the whole promise, in subprocesses: a handful of cases ------------------------------------

SUBPROCESS_CASES = [
    ["render", "--width", "nan"],
    ["render", "--eye", "nan,0,10", "--look-at", "0,0,0"],
    ["render", "--set", "vegetation.density_scale=1e12"],
    ["render", "--set", "ssao.taps=inf"],
    ["render", "--seed", "-1"],
    ["render", "--time", "\u0661\u0662:\u0663\u0660x"],
    ["capture", "--out", "{file}"],
]


@pytest.mark.parametrize("argv", SUBPROCESS_CASES, ids=lambda a: " ".join(a)[:40])
def test_bad_command_lines_fail_cleanly(tmp_path, argv):
    taken = tmp_path / "taken"
    taken.write_text("a file, not a folder")
    out = tmp_path / "out" / "x.png"
    argv = [a.replace("{file}", str(taken)) for a in argv]
    r = run_atoll(argv + (["--out", str(out)] if argv[0] == "render" else []), cwd=tmp_path)
    assert check_outcome(r, out if argv[0] == "render" else None, "cli (subprocess)") == "refused"


def test_truncated_and_flipped_copies_are_deterministic_and_differ():
    data = bytes(range(256)) * 4
    a, b = truncated_and_flipped(data), truncated_and_flipped(data)
    assert a == b and len(a) == 8
    assert {len(d) for _, d in a[:5]} == {0, 1, len(data) // 3, len(data) // 2, len(data) - 1}
    for what, d in a[5:]:
        assert len(d) == len(data) and d != data, what


def test_corrupted_set_file_renders_or_fails_cleanly(tmp_path):
    """The corrupted-copy harness on today's one text input (a --set assignment read from a file):
    the lead points it at scene TOML, camera paths, heightmaps and glTF the same way."""
    valid = tmp_path / "valid" / "params.txt"
    valid.parent.mkdir()
    valid.write_text("ssao.amount=0.8")

    def to_argv(path, out):
        text = path.read_bytes().decode("utf-8", "replace").replace("\0", "")
        return ["render", "--width", "32", "--height", "18", "--set", text, "--out", str(out)]

    outcomes = check_corrupted_copies(valid, to_argv, tmp_path, "--set file (corrupted)", count=6)
    assert sum(outcomes.values()) == 6 and outcomes["refused"] >= 3


def test_zz_fuzz_summary(capsys):
    """Print how many inputs of each kind were fuzzed and how each ended (run with -s to see)."""
    with capsys.disabled():
        for (kind, outcome), n in sorted(TALLY.items()):
            print(f"\nfuzz: {kind}: {outcome} {n}", end="")
    assert all(outcome in ("cases", "accepted", "refused", "rendered") for _, outcome in TALLY)

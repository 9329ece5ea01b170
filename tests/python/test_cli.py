"""The command line, `python3 -m fenestra render SCENE ...`: what it writes, and its errors."""
import csv
import pathlib

import pytest

import fenestra as fx

if not fx.core_available():
    pytest.skip(f"fenestra core not built: {fx.core_import_error()}", allow_module_level=True)

from fenestra import cli  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
DAYLIT_ROOM = ROOT / "scenes/daylit_room/daylit_room.fenestra.json"


def test_render_writes_images_sensors_and_the_convergence_log(tmp_path, capsys):
    rc = cli.main(["render", str(DAYLIT_ROOM), "--emission", "adaptive", "--guiding",
                   "--passes", "4", "--rays-per-pass", "32768", "--out", str(tmp_path)])
    assert rc == 0
    for name in ("daylit_room.exr", "daylit_room.png", "daylit_room_false_colour.png"):
        assert (tmp_path / name).stat().st_size > 0, name
    with open(tmp_path / "daylit_room_sensors.csv") as f:
        sensors = list(csv.DictReader(f))
    assert len(sensors) == len(fx.load_scene(str(DAYLIT_ROOM)).sensors.points)
    assert all(float(r["illuminance_lux"]) > 0 for r in sensors)
    with open(tmp_path / "daylit_room_convergence.csv") as f:
        assert [int(r["pass"]) for r in csv.DictReader(f)] == [1, 2, 3, 4]
    out = capsys.readouterr().out
    assert "4 passes" in out and "cells guiding bounces" in out, out
    assert "2 glass triangles standing in for portals" in out, out


def test_portal_adaptive_reports_its_share_from_adaptive(tmp_path, capsys):
    rc = cli.main(["render", str(DAYLIT_ROOM), "--emission", "portal+adaptive", "--passes", "3",
                   "--rays-per-pass", "16384", "--out", str(tmp_path)])
    assert rc == 0
    out = capsys.readouterr().out
    assert "% of rays from adaptive" in out and "cells guiding" not in out, out
    assert "roulette learned in" in out, out


def test_the_default_emission_is_portal_adaptive(tmp_path, capsys):
    rc = cli.main(["render", str(DAYLIT_ROOM), "--passes", "2", "--rays-per-pass", "16384",
                   "--out", str(tmp_path)])
    assert rc == 0
    assert "% of rays from adaptive" in capsys.readouterr().out


def test_learned_roulette_can_be_turned_off(tmp_path, capsys):
    rc = cli.main(["render", str(DAYLIT_ROOM), "--no-learned-roulette", "--passes", "2",
                   "--rays-per-pass", "16384", "--out", str(tmp_path)])
    assert rc == 0
    assert "roulette learned" not in capsys.readouterr().out


def test_aiming_at_glass_can_be_turned_off(tmp_path, capsys):
    # `uniform` on the tagged room: the strategy that aims at the glass, tagged or not.
    rc = cli.main(["render", str(DAYLIT_ROOM), "--emission", "uniform", "--no-aim-at-glass",
                   "--passes", "2", "--rays-per-pass", "16384", "--out", str(tmp_path)])
    assert rc == 0
    assert "standing in" not in capsys.readouterr().out


def test_unreadable_scene_is_a_clear_error(tmp_path, capsys):
    rc = cli.main(["render", str(tmp_path / "missing.fenestra.json"), "--out", str(tmp_path)])
    assert rc == 2
    assert "fenestra: error:" in capsys.readouterr().err


@pytest.mark.parametrize("option, value", [("--rays-per-pass", "-5"), ("--seed", "-1"),
                                           ("--passes", "0"), ("--seconds", "0"),
                                           ("--seconds", "-1"), ("--exposure", "nan"),
                                           ("--exposure", "-2"), ("--threads", "-2"),
                                           ("--defensive", "2"), ("--seed", str(2**70)),
                                           ("--threads", str(3 * 10**9)),
                                           ("--passes", "1.5")])
def test_bad_numbers_are_refused_before_rendering(tmp_path, capsys, option, value):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exit_:
        cli.main(["render", str(DAYLIT_ROOM), option, value, "--out", str(out)])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {option}: must be" in err or f"argument {option}: not an integer" in err, err
    assert not out.exists()


def test_outputs_are_named_after_the_whole_scene_name(tmp_path):
    """office.v2 and office.v3 must not overwrite each other's images."""
    for version in ("v2", "v3"):
        for suffix in ("json", "bin"):
            (tmp_path / f"office.{version}.fenestra.{suffix}").write_bytes(
                DAYLIT_ROOM.with_suffix(f".{suffix}").read_bytes())
        # The scene file names its buffer: point it at the copy.
        scene_file = tmp_path / f"office.{version}.fenestra.json"
        scene_file.write_text(scene_file.read_text().replace(
            "daylit_room.fenestra.bin", f"office.{version}.fenestra.bin"))
        rc = cli.main(["render", str(scene_file), "--passes", "1", "--rays-per-pass", "4096",
                       "--out", str(tmp_path / "out")])
        assert rc == 0
    for version in ("v2", "v3"):
        for name in (".exr", ".png", "_false_colour.png", "_sensors.csv", "_convergence.csv"):
            assert (tmp_path / "out" / f"office.{version}{name}").exists(), (version, name)


def test_a_time_limit_shorter_than_a_pass_says_nothing_was_rendered(tmp_path, capsys):
    rc = cli.main(["render", str(DAYLIT_ROOM), "--emission", "uniform", "--seconds", "0.1",
                   "--rays-per-pass", str(1 << 25), "--out", str(tmp_path)])
    assert rc == 0
    assert "ran out before a pass of 33554432 rays finished" in capsys.readouterr().err

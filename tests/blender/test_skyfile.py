"""The sky table CSV format (fenestra.skyfile). Pure Python."""
import numpy as np
import pytest

from fenestra.skyfile import parse_sky_table, read_sky_table, write_sky_table


def test_round_trip(tmp_path):
    theta = np.array([0.0, 30.0, 60.0, 90.0])
    phi = np.array([0.0, 120.0, 240.0])
    values = np.arange(12, dtype=float).reshape(4, 3) * 100
    write_sky_table(tmp_path / "s.csv", theta, phi, values)
    t, p, v = read_sky_table(tmp_path / "s.csv")
    np.testing.assert_array_equal(t, theta)
    np.testing.assert_array_equal(p, phi)
    np.testing.assert_array_equal(v, values)


def test_any_order_comments_and_header():
    text = "# a sky\ntheta,phi,L\n90,180,1\n0,0,5\n\n90,0,2\n0,180,5\n"
    t, p, v = parse_sky_table(text)
    assert t.tolist() == [0, 90] and p.tolist() == [0, 180]
    assert v.tolist() == [[5, 5], [2, 1]]


@pytest.mark.parametrize("text, message", [
    ("0,0,1\n90,0,1\n0,0,2\n", "appears 2 times"),
    ("0,0,1\n90,0,1\n0,90,1\n", "not a full grid"),
    ("0,0\n", "expected 3 values"),
    ("0,0,1\n90,x,1\n", "line 2"),
    ("# nothing\n", "no samples"),
])
def test_errors(text, message):
    with pytest.raises(ValueError, match=message):
        parse_sky_table(text)


def test_table_sky_in_core():
    import fenestra as fx
    t, p, v = parse_sky_table("0,0,1000\n0,180,1000\n90,0,1000\n90,180,1000\n")
    sky = fx.Sky.table(t, p, v)
    assert abs(sky.horizontal_illuminance - np.pi * 1000) < 1e-6 * np.pi * 1000

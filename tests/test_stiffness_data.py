import numpy as np
import pytest

from activemount import StiffnessData, read_stiffness_data, write_stiffness_data
from activemount.errors import DataFileError

HEADER = "frequency_hz,amplitude_mm,stiffness_n_per_mm,loss_angle_deg"


def _rows(n=6, X=0.5, f0=1.0):
    return [f"{f0 + i:g},{X:g},{300 + 10 * i:g},{2 + i:g}" for i in range(n)]


def _write(tmp_path, lines, name="k.csv"):
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n")
    return p


def test_round_trip_reproduces_complex_stiffness(tmp_path):
    f = np.linspace(1, 50, 7)
    K = lambda f, X: (3e5 + 1e3 * f / X) * np.exp(1j * np.radians(5 + f))  # noqa: E731
    data = StiffnessData.from_model(K, f, [0.1, 1.0])
    path = write_stiffness_data(tmp_path / "k.csv", data, comment="two lines\nof provenance")
    back = read_stiffness_data(path)
    assert back.source == str(path) and back.amplitudes_mm.tolist() == [0.1, 1.0]
    # 10 significant digits: |K| and the loss angle each within 5e-10 relative, the angle's share in K 5e-10 x
    # phi (<= 0.96 rad): <= 1e-9 together; 2e-9 leaves room for the unit conversions' round-off
    np.testing.assert_allclose(back.stiffness, data.stiffness, rtol=2e-9)
    np.testing.assert_allclose(back.frequency_hz, data.frequency_hz, rtol=1e-9)  # 10 significant digits
    # units of the file: N/mm and degrees
    f1, K1 = back.at(1.0)
    assert abs(K1[0]) / 1e3 == pytest.approx(abs(K(f1[0], 1.0)) / 1e3, rel=1e-9)


def test_columns_any_order_comments_and_blank_lines(tmp_path):
    lines = ["# vendor: ACME", "amplitude_mm,loss_angle_deg,frequency_hz,stiffness_n_per_mm", ""]
    lines += [f"0.5,{10 + i},{5 * (i + 1)},{400 + i}" for i in range(6)]
    data = read_stiffness_data(_write(tmp_path, lines))
    f, K = data.at(0.5)
    np.testing.assert_allclose(f, [5, 10, 15, 20, 25, 30])
    np.testing.assert_allclose(np.abs(K), 1e3 * np.arange(400, 406))
    np.testing.assert_allclose(np.degrees(np.angle(K)), np.arange(10, 16))


def test_sorted_by_amplitude_then_frequency(tmp_path):
    lines = [HEADER] + _rows(6, X=1.0)[::-1] + _rows(6, X=0.1)
    data = read_stiffness_data(_write(tmp_path, lines))
    assert data.amplitude_mm.tolist() == [0.1] * 6 + [1.0] * 6
    assert np.all(np.diff(data.at(1.0)[0]) > 0)


@pytest.mark.parametrize("lines, match", [
    (["frequency_hz,amplitude_mm,stiffness_n_per_mm"] + [r.rsplit(",", 1)[0] for r in _rows()],
     r"k\.csv: line 1, column 'loss_angle_deg': missing column"),
    ([HEADER + ",temperature_c"] + [r + ",20" for r in _rows()],
     r"k\.csv: line 1, column 'temperature_c': unknown column"),
    ([HEADER] + _rows()[:3] + ["4,0.5,abc,5"] + _rows()[4:],
     r"k\.csv: line 5, column 'stiffness_n_per_mm': 'abc' is not a decimal number"),
    ([HEADER] + _rows()[:2] + ["3,0.5,nan,5"] + _rows()[3:],
     r"k\.csv: line 4, column 'stiffness_n_per_mm': 'nan' is not a finite"),
    ([HEADER, "-1,0.5,300,2"] + _rows()[1:], r"k\.csv: line 2, column 'frequency_hz': -1 .*non-negative"),
    ([HEADER] + _rows()[:5] + ["6,-0.5,350,7"], r"k\.csv: line 7, column 'amplitude_mm': -0.5 .*positive"),
    ([HEADER] + _rows()[:5] + ["6,0,350,7"], r"k\.csv: line 7, column 'amplitude_mm': 0 .*positive"),
    ([HEADER] + _rows()[:5] + ["6,0.5,-350,7"], r"k\.csv: line 7, column 'stiffness_n_per_mm': -350 .*positive"),
    ([HEADER] + _rows()[:5] + ["6,0.5,350,270"], r"k\.csv: line 7, column 'loss_angle_deg': 270 .*\(-180, 180\]"),
    ([HEADER] + _rows(4),
     r"k\.csv: line 5, column 'amplitude_mm': amplitude 0.5 mm has 4 frequencies, fewer than the 6"),
    ([HEADER] + _rows(6) + ["3,0.5,999,9"],
     r"k\.csv: line 8, column 'frequency_hz': frequency 3 Hz at amplitude 0.5 mm repeats line 4"),
    ([HEADER] + _rows()[:2] + ["3,0.5,300"] + _rows()[3:], r"k\.csv: line 4: expected 4 cells like the header, got 3"),
    ([HEADER], r"k\.csv: 0 data row\(s\) after the header"),
    (["# only a comment"], r"k\.csv: empty file"),
], ids=["missing-column", "unknown-column", "non-numeric", "nan", "negative-frequency", "negative-amplitude",
        "zero-amplitude", "negative-stiffness", "loss-angle-range", "too-few-points", "duplicate-frequency",
        "short-row", "no-rows", "empty"])
def test_bad_file_names_file_line_and_column(tmp_path, lines, match):
    with pytest.raises(DataFileError, match=match):
        read_stiffness_data(_write(tmp_path, lines))


def test_same_frequency_at_two_amplitudes_is_fine(tmp_path):
    data = read_stiffness_data(_write(tmp_path, [HEADER] + _rows(6, X=0.1) + _rows(6, X=1.0)))
    assert len(data) == 12


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(DataFileError, match=r"nope\.csv: no such file"):
        read_stiffness_data(tmp_path / "nope.csv")
    with pytest.raises(DataFileError, match="is a folder"):
        read_stiffness_data(tmp_path)


def test_from_model_noise_has_the_stated_statistics():
    # |K| multiplied by exp(sigma n1), angle shifted by sigma n2 rad: check both standard deviations
    sigma, f = 0.01, np.linspace(1, 100, 4000)
    clean = lambda f, X: 1e5 * (1 + 0.01j * f)  # noqa: E731
    data = StiffnessData.from_model(clean, f, [1.0], noise=sigma, seed=3)
    ratio = data.stiffness / clean(data.frequency_hz, 1.0)
    assert np.std(np.log(np.abs(ratio))) == pytest.approx(sigma, rel=0.05)
    assert np.std(np.angle(ratio)) == pytest.approx(sigma, rel=0.05)
    assert abs(np.mean(np.angle(ratio))) < 4 * sigma / np.sqrt(f.size)


def test_at_unknown_amplitude_lists_measured_ones():
    data = StiffnessData(np.arange(1.0, 7.0), np.full(6, 0.5), np.full(6, 3e5 + 0j))
    with pytest.raises(DataFileError, match=r"no points at amplitude 2 mm; measured amplitudes: 0.5 mm"):
        data.at(2.0)

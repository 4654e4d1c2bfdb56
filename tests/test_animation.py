"""
The run folder's animations: frame count, size bound, and what the first and last frames show.

Pixels are checked at places computed here from the kinematics core (bench centres at the
frame's time, mapped with the view the writer reports), not from the drawing code.
"""

import numpy as np
from PIL import Image
import pytest

LIMIT_S = 412.473838   # the coil-in limit (benches 0 and 8), kept exactly as the project has it


def frame_rgb(path, index):
    image = Image.open(path)
    image.seek(index)
    return np.asarray(image.convert('RGB'))


def colour_at(rgb, view, points):
    pixels = np.rint(view.to_pixels(points)).astype(int)
    inside = (pixels >= 0).all(axis=1) & (pixels < view.size_px).all(axis=1)
    return [tuple(rgb[y, x]) for x, y in pixels[inside]]


@pytest.fixture(scope='module')
def coil(tmp_path_factory):
    from dragon_report.animation import write_animation
    from dragon_kinematics.scenarios import coil_in
    scenario = coil_in()
    # Five frozen t = 0 frames first, as a recorded playback starts: drawn once.
    times = np.r_[np.zeros(5), np.linspace(0.0, LIMIT_S, 296)]
    positions = scenario.state(times).positions.transpose(1, 0, 2)
    touching = [()] * (times.size - 1) + [(0, 8)]
    messages = []
    info = write_animation(tmp_path_factory.mktemp('anim') / 'coil_in.gif', times, positions,
                           scenario.geometry, touching=touching, max_frames=60, size_px=400,
                           progress=messages.append)
    return scenario, times, positions, info, messages


def test_frames_are_subsampled_and_the_file_is_bounded(coil):
    _, _, _, info, messages = coil
    assert info.frames == 60 and Image.open(info.path).n_frames == 60
    assert 0 < info.size_bytes == info.path.stat().st_size <= 10 * 1024 * 1024
    assert any('frame 60 of 60' in m for m in messages), messages   # progress while encoding


def test_first_frame_shows_blue_benches_along_the_spiral_and_no_red(coil):
    from dragon_report.animation import COLOURS
    scenario, times, positions, info, _ = coil
    rgb = frame_rgb(info.path, 0)
    centres = 0.5 * (positions[0][1:-2] + positions[0][2:-1])   # body benches 1 .. 221
    seen = colour_at(rgb, info.view, centres)
    assert len(seen) > 150
    assert sum(c == COLOURS['body'] for c in seen) >= 0.9 * len(seen)
    assert not (rgb == COLOURS['touching']).all(axis=2).any()
    head = colour_at(rgb, info.view, [0.5 * (positions[0][0] + positions[0][1])])
    assert head == [COLOURS['head']]


def test_last_frame_shows_the_touching_pair_in_red(coil):
    from dragon_report.animation import COLOURS
    _, _, positions, info, _ = coil
    rgb = frame_rgb(info.path, info.frames - 1)
    last = positions[-1]
    for bench in (0, 8):
        centre = 0.5 * (last[bench] + last[bench + 1])
        assert colour_at(rgb, info.view, [centre]) == [COLOURS['touching']], bench
    others = 0.5 * (last[20:40] + last[21:41])
    assert all(c == COLOURS['body'] for c in colour_at(rgb, info.view, others))


def test_bad_input_is_refused(tmp_path):
    from dragon_report.animation import write_animation
    from dragon_kinematics.bench import BenchGeometry
    with pytest.raises(ValueError, match='positions'):
        write_animation(tmp_path / 'x.gif', [0.0], np.zeros((1, 3, 2)), BenchGeometry(),
                        progress=None)
    bad = np.zeros((2, 224, 2))
    bad[1, 5, 0] = np.nan
    with pytest.raises(ValueError, match='NaN'):
        write_animation(tmp_path / 'x.gif', [0.0, 1.0], bad, BenchGeometry(), progress=None)
    assert not (tmp_path / 'x.gif').exists()

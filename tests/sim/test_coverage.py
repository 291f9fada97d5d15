import numpy as np

from tfs_cli.sim.tasks.coverage import PathCoverage


def sweep(coverage: PathCoverage, s_values, valid) -> float:
    for s, ok in zip(s_values, valid, strict=True):
        coverage.update(s, ok)
    return coverage.score


def test_full_pass_scores_one():
    assert sweep(PathCoverage(0.1, 40), np.linspace(0, 0.1, 60), [True] * 60) == 1.0


def test_half_pass_scores_half():
    score = sweep(PathCoverage(0.1, 40), np.linspace(0, 0.05 - 1e-9, 60), [True] * 60)
    assert score == 0.5


def test_off_band_segments_do_not_count():
    s = np.linspace(0, 0.1, 100)
    valid = (s < 0.03) | (s > 0.07)              # force out of band over the middle 40%
    score = sweep(PathCoverage(0.1, 50), s, list(valid))
    assert abs(score - 0.6) <= 0.04


def test_lost_contact_is_not_bridged():
    coverage = PathCoverage(0.1, 10)
    sweep(coverage, [0.0, 0.025, None, 0.075, 0.1], [True, True, True, True, True])
    assert not coverage.covered[3:7].any() and coverage.covered[:3].all() and coverage.covered[7:].all()
    np.testing.assert_allclose(coverage.missing(), [0.035, 0.045, 0.055, 0.065])


def test_fast_valid_sweep_covers_every_bin_between_frames():
    assert sweep(PathCoverage(0.1, 40), [0.0, 0.1], [True, True]) == 1.0

"""
The circles' broad phase (numpy grid or all pairs) against a brute force over every pair.

``circle_pairs`` must return exactly the pairs whose circle gap is at most the reach, whatever
the dimension (2, or 3 where _swept_pairs lifts steps apart), the spread of the points, the
number of larger circles (queried on their own) and the path taken (all pairs up to
ALL_CIRCLES_MAX circles, else the grid).  The q2 path must not import scipy.
"""

import subprocess
import sys

from dragon_collision.broad_phase import ALL_CIRCLES_MAX, candidate_pairs, circle_pairs
import numpy as np
import pytest


def brute_pairs(points, radius, reach):
    """Every pair i < j in (i, j) order: the full distance matrix."""
    distance = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=-1)
    gap = distance - radius[:, None] - radius[None, :]
    first, second = np.nonzero(np.triu(gap <= reach, 1))
    return list(zip(first.tolist(), second.tolist()))


@pytest.mark.parametrize('seed', range(12))
def test_circle_pairs_are_the_brute_force_pairs(seed):
    rng = np.random.default_rng(seed)
    dim = 2 + seed % 2
    many_big = seed % 4 == 1     # a tenth of the circles larger: the grid's own big pass
    if seed % 3 == 0:
        n = int(rng.integers(2, 200))
    else:
        n = int(rng.integers(ALL_CIRCLES_MAX + 1, 1200) if not many_big else 2000)
    points = rng.uniform(-1.0, 1.0, (n, dim)) * rng.uniform(1.0, 20.0)
    if dim == 3:
        points[:, 2] = rng.integers(0, 4, n) * 50.0   # steps lifted apart, as _swept_pairs
    radius = rng.uniform(0.2, 0.6, n)
    big = rng.choice(n, n // 10 if many_big else 2, replace=False)
    radius[big] *= rng.uniform(1.2, 3.0, len(big))
    reach = float(rng.choice([0.0, 0.05, 0.7]))
    common = float(np.quantile(radius, 0.9 if many_big else 0.5))
    first, second = circle_pairs(points, radius, common, reach)
    assert list(zip(first.tolist(), second.tolist())) == brute_pairs(points, radius, reach)


def test_pairs_on_the_reach_are_kept():
    # Gaps exactly 0 and exactly the reach 0.5 (binary-exact lengths) are candidates.
    centres = np.array([[0.0, 0.0], [1.0, 0.0], [2.5, 0.0]])
    first, second = candidate_pairs(centres, np.full(3, 0.5), reach=0.5, skip_adjacent=False)
    assert list(zip(first, second)) == [(0, 1), (1, 2)]


def test_contact_search_path_imports_no_scipy():
    code = ('import sys\n'
            'from dragon_collision.contact_search import coil_in_limit\n'
            'from dragon_kinematics.scenarios import coil_in\n'
            'from dragon_collision.broad_phase import candidate_pairs\n'
            'import numpy as np\n'
            'candidate_pairs(np.random.rand(900, 2) * 30, np.full(900, 0.3), 0.1)\n'
            'print(sorted(m for m in sys.modules if m.split(".")[0] == "scipy"))\n')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == '[]'

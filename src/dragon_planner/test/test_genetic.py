"""The generic genetic algorithm on closed-form test functions with known minima."""

import threading
import time

from dragon_kinematics.interrupt import checkpoint, Interrupted, StopToken
from dragon_planner.genetic import GAConfig, minimize
import numpy as np
import pytest

# Liveness bound of the waits below: they end on an event long before it.
LIVENESS_S = 60.0


def shifted_quadratic(x):
    """Minimum 0 at (0.3, -1.2)."""
    return float((x[0] - 0.3) ** 2 + 2.0 * (x[1] + 1.2) ** 2)


def boundary_problem(x):
    """
    Length-like objective with a penalty, minimum on the constraint boundary.

    Minimise x0 subject to x0 >= 2 + 0.5 * sin(3 * x1) (an x1-dependent feasibility
    boundary, like the entry radius whose collision limit depends on the radius ratio);
    the optimum is x0 = 1.5 at sin(3 x1) = -1, i.e. x1 = -pi / 6 in [-1, 1].
    """
    limit = 2.0 + 0.5 * np.sin(3.0 * x[1])
    return float(x[0] + 1e3 * max(0.0, limit - x[0]))


def test_converges_on_a_smooth_bowl():
    result = minimize(shifted_quadratic, [-2, -2], [2, 2],
                      GAConfig(population=30, generations=80, patience=15), seed=1)
    assert np.allclose(result.best, [0.3, -1.2], atol=2e-3)
    assert result.best_fitness < 1e-5
    assert result.best_fitness == pytest.approx(shifted_quadratic(result.best), abs=0.0)


def test_settles_on_a_constraint_boundary():
    config = GAConfig(population=30, generations=120, patience=30, mutation_decay=0.93)
    result = minimize(boundary_problem, [0.0, -1.0], [4.0, 1.0], config, seed=3)
    assert result.best[0] == pytest.approx(1.5, abs=2e-3)
    assert result.best[1] == pytest.approx(-np.pi / 6, abs=0.05)


def test_elitism_makes_best_history_non_increasing_and_callback_sees_it():
    seen = []
    result = minimize(shifted_quadratic, [-2, -2], [2, 2], GAConfig(generations=25), seed=0,
                      on_generation=lambda g, best, fit: seen.append((g, best, fit)))
    history = np.array(result.best_history)
    assert np.all(np.diff(history) <= 0.0)
    assert [g for g, _, _ in seen] == list(range(result.generations))
    assert [f for _, _, f in seen] == list(result.best_history)
    assert len(result.mean_history) == result.generations
    assert all(m >= b for m, b in zip(result.mean_history, result.best_history))


def test_seeded_runs_are_reproducible():
    a = minimize(shifted_quadratic, [-2, -2], [2, 2], seed=7)
    b = minimize(shifted_quadratic, [-2, -2], [2, 2], seed=np.random.default_rng(7))
    c = minimize(shifted_quadratic, [-2, -2], [2, 2], seed=8)
    assert np.array_equal(a.best, b.best) and a.best_history == b.best_history
    assert not np.array_equal(a.best, c.best)


def test_evaluation_count_skips_elites():
    config = GAConfig(population=10, generations=5, elite=3, patience=100)
    result = minimize(shifted_quadratic, [-2, -2], [2, 2], config, seed=0)
    assert result.generations == 5
    assert result.evaluations == 10 + 4 * (10 - 3)


def test_should_stop_ends_the_search_inside_a_generation_with_the_best_so_far():
    values = []

    def fitness(x):
        values.append(shifted_quadratic(x))
        return values[-1]

    # 24 designs in generation 0, then the stop fires after the 6th child of generation 1.
    result = minimize(fitness, [-2, -2], [2, 2], GAConfig(generations=50), seed=0,
                      should_stop=lambda: len(values) >= 30)
    assert result.stopped and not result.converged
    assert result.evaluations == len(values) == 30
    assert result.generations == 2 and len(result.best_history) == 2
    assert result.best_fitness == min(values) == result.best_history[-1]
    assert shifted_quadratic(result.best) == result.best_fitness


def test_a_stop_from_another_thread_ends_a_fitness_at_its_checkpoint():
    """The stop check reaches inside a fitness evaluation (judged by the exception)."""
    started = threading.Event()
    token = StopToken()
    seen = []

    def slow_fitness(x):
        started.set()
        while True:            # ends only through the checkpoint
            checkpoint()
            time.sleep(0.001)

    def stop_later():
        started.wait(LIVENESS_S)
        token.request('cancelled')
    threading.Thread(target=stop_later, daemon=True).start()
    with pytest.raises(Interrupted) as caught:
        minimize(slow_fitness, [0.0], [1.0], GAConfig.for_population(2, 3),
                 should_stop=token, on_generation=lambda *a: seen.append(a))
    assert caught.value.reason == 'cancelled' and seen == []


def test_population_two_runs_with_a_tournament_it_can_fill():
    config = GAConfig.for_population(2, 20, patience=100)
    assert config.tournament_size == 2 and config.elite == 1
    result = minimize(shifted_quadratic, [-2, -2], [2, 2], config, seed=0)
    assert result.generations == 20 and result.evaluations == 2 + 19 * 1
    assert result.best_fitness == min(result.best_history)


def test_convergence_flag():
    flat = minimize(lambda x: 1.0, [0.0], [1.0], GAConfig(generations=50, patience=4), seed=0)
    assert flat.converged and flat.generations == 5 and not flat.stopped


def test_stays_inside_the_box_and_accepts_initial_designs():
    inside = []

    def record(x):
        inside.append(x.copy())
        return float(np.sum(x))

    result = minimize(record, [1.0, -1.0], [2.0, -0.5], GAConfig(generations=10), seed=0,
                      initial=[[1.0, -1.0]])
    points = np.array(inside)
    assert np.all(points >= [1.0, -1.0]) and np.all(points <= [2.0, -0.5])
    assert np.array_equal(points[0], [1.0, -1.0])
    assert np.array_equal(result.best, [1.0, -1.0])
    degenerate = minimize(lambda x: float(x[0]), [2.0], [2.0], GAConfig(generations=3), seed=0)
    assert degenerate.best[0] == 2.0


@pytest.mark.parametrize('config', [
    GAConfig(population=1), GAConfig(generations=0), GAConfig(elite=24),
    GAConfig(tournament_size=0), GAConfig(crossover_rate=1.5), GAConfig(mutation_rate=-0.1),
    GAConfig(mutation_scale=float('nan')), GAConfig(mutation_decay=0.0),
    GAConfig(patience=0), GAConfig(population=2.5),
])
def test_bad_config_raises(config):
    with pytest.raises(ValueError):
        minimize(shifted_quadratic, [-1, -1], [1, 1], config)


def test_bad_bounds_and_fitness_raise():
    with pytest.raises(ValueError, match='inverted'):
        minimize(shifted_quadratic, [1, 1], [0, 2])
    with pytest.raises(ValueError, match='finite'):
        minimize(shifted_quadratic, [0, -np.inf], [1, 1])
    with pytest.raises(ValueError, match='shape'):
        minimize(shifted_quadratic, [0, 0], [1, 1, 1])
    with pytest.raises(ValueError, match='fitness returned'):
        minimize(lambda x: float('nan'), [0.0], [1.0])

"""
A small real-coded genetic algorithm that minimises a fitness over a box.

Generation loop: evaluate, keep the ``elite`` best unchanged (elitism, never re-evaluated),
fill the rest by tournament selection, blend crossover (BLX-alpha, per gene) with probability
``crossover_rate`` and Gaussian mutation (per gene with probability ``mutation_rate``, sigma =
``mutation_scale`` x box width, shrinking by ``mutation_decay`` each generation so the search
can settle on a constraint boundary), reflected back into the box.  Stop at the generation
cap, when the best fitness improved by less than ``tolerance`` over ``patience`` generations
(converged), or when ``should_stop()`` returns True (e.g. a cancelled ROS action): it is
polled between generations and, as a stop check of ``dragon_kinematics.interrupt``, before
each evaluation and inside them, so a stop ends the search within one checkpoint interval of
the fitness, with the best design evaluated so far.  All randomness comes from one
``numpy.random.Generator`` seeded by ``seed``, so a run is reproducible.  A tournament needs
no more entrants than the population holds: ``GAConfig.for_population`` takes
min(3, population).
"""

from dataclasses import dataclass
import math
from typing import Callable, Optional

from dragon_kinematics.interrupt import checkpoint, Interrupted, stop_when
import numpy as np

__all__ = ['GAConfig', 'minimize']


@dataclass(frozen=True)
class GAConfig:
    """
    Genetic-algorithm settings (counts, probabilities in [0, 1], scales as box fractions).

    A tournament cannot hold more entrants than the population, nor the elite all of it:

    >>> config = GAConfig.for_population(2, generations=5)
    >>> config.tournament_size, config.elite, config.population, config.generations
    (2, 1, 2, 5)
    >>> GAConfig(population=1).validate()
    Traceback (most recent call last):
        ...
    ValueError: population must be at least 2, got 1

    Parameters
    ----------
    population, generations : int
        Individuals per generation (>= 2) and the generation cap (>= 1).
    elite : int
        Best individuals carried over unchanged, in [0, population).
    tournament_size : int
        Entrants of a selection tournament, in [1, population].
    crossover_rate, blend_alpha : float
        Probability (in [0, 1]) of a blend crossover, and its alpha (>= 0).
    mutation_rate, mutation_scale, mutation_decay : float
        Per-gene probability (in [0, 1]) of a Gaussian mutation, its sigma as a fraction of the
        box width, and the factor (in (0, 1]) sigma shrinks by each generation.
    patience : int
        Generations (>= 1) the best fitness may improve by less than ``tolerance`` before
        the search counts as converged.
    tolerance : float
        That least improvement (>= 0).

    """

    population: int = 24
    generations: int = 40
    elite: int = 2
    tournament_size: int = 3
    crossover_rate: float = 0.9
    blend_alpha: float = 0.3
    mutation_rate: float = 0.3
    mutation_scale: float = 0.1
    mutation_decay: float = 0.9
    patience: int = 10
    tolerance: float = 1e-9

    @classmethod
    def for_population(cls, population, generations, **settings):
        """Return settings for a population size: tournament of min(3, population), elite <= 2."""
        if isinstance(population, (int, np.integer)) and not isinstance(population, bool):
            settings.setdefault('tournament_size', int(min(3, max(population, 1))))
            settings.setdefault('elite', int(min(2, max(population - 1, 0))))
        return cls(population=population, generations=generations, **settings)

    def validate(self):
        """Raise ValueError for settings the algorithm cannot run with."""
        for name in ('population', 'generations', 'elite', 'tournament_size', 'patience'):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
                raise ValueError(f'{name} must be an integer, got {value!r}')
        if self.population < 2:
            raise ValueError(f'population must be at least 2, got {self.population}')
        if self.generations < 1:
            raise ValueError(f'generations must be at least 1, got {self.generations}')
        if not 0 <= self.elite < self.population:
            raise ValueError(f'elite must be in [0, population), got {self.elite}')
        if not 1 <= self.tournament_size <= self.population:
            raise ValueError(f'tournament_size must be in [1, population], '
                             f'got {self.tournament_size}')
        if self.patience < 1:
            raise ValueError(f'patience must be at least 1, got {self.patience}')
        for name in ('crossover_rate', 'mutation_rate'):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 <= value <= 1.0):
                raise ValueError(f'{name} must be in [0, 1], got {value!r}')
        for name in ('blend_alpha', 'mutation_scale', 'tolerance'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'{name} must be finite and non-negative, got {value!r}')
        if not (math.isfinite(self.mutation_decay) and 0.0 < self.mutation_decay <= 1.0):
            raise ValueError(f'mutation_decay must be in (0, 1], got {self.mutation_decay!r}')


@dataclass(frozen=True)
class GAResult:
    """
    Outcome of ``minimize``.

    ``best`` (D,) and ``best_fitness`` of the best individual ever seen; ``best_history`` and
    ``mean_history`` one entry per generation run; ``evaluations`` fitness calls;
    ``converged`` (stagnation criterion met) and ``stopped`` (``should_stop`` said so).
    """

    best: np.ndarray
    best_fitness: float
    best_history: tuple
    mean_history: tuple
    generations: int
    evaluations: int
    converged: bool
    stopped: bool


def _box(lower, upper):
    lower = np.atleast_1d(np.asarray(lower, dtype=float))
    upper = np.atleast_1d(np.asarray(upper, dtype=float))
    if lower.ndim != 1 or lower.shape != upper.shape:
        raise ValueError(f'bounds must be 1-D of equal shape, got {lower.shape}, {upper.shape}')
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper))):
        raise ValueError('bounds must be finite')
    if np.any(upper < lower):
        raise ValueError(f'inverted bounds: lower={lower} upper={upper}')
    return lower, upper


def _reflect(x, lower, upper):
    """Fold values back into [lower, upper] (mirror at the walls, keeps the spread)."""
    width = upper - lower
    safe = np.where(width > 0.0, width, 1.0)
    y = np.mod(x - lower, 2.0 * safe)
    y = np.where(y > safe, 2.0 * safe - y, y)
    return np.where(width > 0.0, lower + y, lower)


def _evaluate(fitness, rows, values):
    """
    Append fitness(row) of each row to ``values`` (list), a checkpoint after each.

    After, not before: a stop requested meanwhile leaves at least one design evaluated (a
    fitness that has checkpoints of its own is stopped inside it all the same).
    """
    for row in rows:
        value = float(fitness(row.copy()))
        if not math.isfinite(value):
            raise ValueError(f'fitness returned {value!r} at {row}')
        values.append(value)
        checkpoint()


class _Search:
    """The state of one run of ``minimize``: population, fitness, best, histories."""

    def __init__(self, fitness, config):
        self.fitness, self.config = fitness, config
        self.pop = self.fit = self.best = None
        self.best_fit = math.inf
        self.best_history, self.mean_history = [], []
        self.generation = self.evaluations = 0
        self.batch, self.values = None, []

    def evaluate(self, rows):
        self.batch, self.values = rows, []
        _evaluate(self.fitness, rows, self.values)
        self.evaluations += len(rows)
        return np.array(self.values)

    def keep_best(self, pop, fit):
        i = int(np.argmin(fit))
        if fit[i] < self.best_fit:
            self.best, self.best_fit = pop[i].copy(), float(fit[i])

    def cut_short(self, elite, elite_fit):
        """Fold the designs of an interrupted batch into the best; return False if none."""
        done = len(self.values)
        self.evaluations += done
        pop = np.vstack([elite, self.batch[:done]])
        fit = np.concatenate([elite_fit, self.values])
        if len(fit) == 0:
            return False
        self.keep_best(pop, fit)
        self.best_history.append(self.best_fit)
        self.mean_history.append(float(np.mean(fit)))
        self.generation += 1
        return True


def minimize(fitness: Callable[[np.ndarray], float], lower, upper,
             config: GAConfig = GAConfig(), seed=0,
             on_generation: Optional[Callable[[int, np.ndarray, float], None]] = None,
             should_stop: Optional[Callable[[], bool]] = None,
             initial: Optional[np.ndarray] = None) -> GAResult:
    """
    Minimise ``fitness`` (D,) -> float over the box ``[lower, upper]`` (D,).

    Parameters
    ----------
    fitness : callable
        ``fitness(x) -> float`` of a design x, shape (D,); finite (a finite penalty for
        infeasible designs).
    lower, upper : array_like, shape (D,)
        The box.
    config : GAConfig
        The settings.
    seed : int or numpy.random.Generator
        All the randomness: a run is reproducible.
    on_generation : callable, optional
        ``on_generation(generation, best, best_fitness)``, called after each generation
        (counted from 0).
    should_stop : callable, optional
        A stop check (``dragon_kinematics.interrupt``): polled before each generation, after
        each fitness evaluation and at every checkpoint inside one; True ends the search with
        the best design evaluated so far (``stopped``; a generation cut short counts as one).
    initial : array_like, shape (M, D), optional
        Individuals placed first in the first population (e.g. a known design).

    Returns
    -------
    GAResult
        The best individual ever seen (D,) and its fitness, the best and mean fitness of each
        generation, the generations run, the fitness calls, converged (stagnation) and stopped.

    Raises
    ------
    ValueError
        Bad settings or box, ``initial`` of another width, a non-finite fitness.
    Interrupted
        ``should_stop`` fired inside the very first evaluation.

    """
    config.validate()
    lower, upper = _box(lower, upper)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    pop = lower + rng.random((config.population, lower.size)) * (upper - lower)
    if initial is not None:
        initial = np.atleast_2d(np.asarray(initial, dtype=float))
        if initial.shape[1] != lower.size:
            raise ValueError(f'initial must have {lower.size} columns, got {initial.shape}')
        m = min(len(initial), config.population)
        pop[:m] = np.clip(initial[:m], lower, upper)
    search = _Search(fitness, config)
    elite = np.empty((0, lower.size))
    elite_fit = np.empty(0)
    with stop_when(should_stop, 'should_stop') as scope:
        try:
            converged = _generations(search, pop, lower, upper, rng, on_generation,
                                     should_stop)
            stopped = converged is None
        except Interrupted as error:
            if scope is None or error.scope is not scope:
                raise
            if search.fit is not None:      # children cut short: the elites are known
                order = np.argsort(search.fit, kind='stable')[:config.elite]
                elite, elite_fit = search.pop[order], search.fit[order]
            if not search.cut_short(elite, elite_fit):
                raise
            converged, stopped = False, True
    return GAResult(best=search.best, best_fitness=search.best_fit,
                    best_history=tuple(search.best_history),
                    mean_history=tuple(search.mean_history), generations=search.generation,
                    evaluations=search.evaluations, converged=bool(converged),
                    stopped=stopped)


def _generations(search, pop, lower, upper, rng, on_generation, should_stop):
    """
    Run the generation loop of ``minimize`` on ``search``.

    Returns True (converged), False (generation cap) or None (``should_stop`` between
    generations).
    """
    config = search.config
    n, dim = config.population, lower.size
    fit = search.evaluate(pop)
    search.pop, search.fit = pop, fit
    search.keep_best(pop, fit)
    sigma = config.mutation_scale * (upper - lower)
    stagnant = 0
    while True:
        search.best_history.append(search.best_fit)
        search.mean_history.append(float(np.mean(fit)))
        if on_generation is not None:
            on_generation(search.generation, search.best.copy(), search.best_fit)
        search.generation += 1
        if search.generation >= config.generations:
            return False
        if stagnant >= config.patience:
            return True
        if should_stop is not None and should_stop():
            return None
        order = np.argsort(fit, kind='stable')
        elite = pop[order[:config.elite]]
        elite_fit = fit[order[:config.elite]]
        n_children = n - config.elite
        # Tournament: the fittest of tournament_size random entrants, two parents per child.
        entrants = rng.integers(0, n, size=(2 * n_children, config.tournament_size))
        winners = entrants[np.arange(2 * n_children), np.argmin(fit[entrants], axis=1)]
        mothers, fathers = pop[winners[:n_children]], pop[winners[n_children:]]
        # BLX-alpha: a child gene uniform on the parents' span widened by alpha each side.
        lo = np.minimum(mothers, fathers)
        span = np.abs(mothers - fathers)
        blend = lo - config.blend_alpha * span + rng.random((n_children, dim)) * (
            (1.0 + 2.0 * config.blend_alpha) * span)
        cross = rng.random(n_children) < config.crossover_rate
        children = np.where(cross[:, None], blend, mothers)
        mutate = rng.random((n_children, dim)) < config.mutation_rate
        children = children + mutate * rng.normal(0.0, 1.0, (n_children, dim)) * sigma
        children = _reflect(children, lower, upper)
        child_fit = search.evaluate(children)
        pop = np.vstack([elite, children])
        fit = np.concatenate([elite_fit, child_fit])
        search.pop, search.fit = pop, fit
        sigma = sigma * config.mutation_decay
        i = int(np.argmin(fit))
        if fit[i] < search.best_fit - config.tolerance:
            stagnant = 0
        else:
            stagnant += 1
        search.keep_best(pop, fit)

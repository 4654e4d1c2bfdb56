"""
The contest answers from the pure cores (kinematics, collision, planner): no rclpy, no files.

``compute_answers(config)`` runs every step for a ``ReportConfig`` (``report_config``) and
returns an ``Answers``; each step is also a function of its own (``coil_in_limit_answer``,
``pitch_answer``, ``turnaround_answer``, ``max_head_speed_answer``) that ``dragon_answer``
calls for one question.  The cores are imported inside the functions, so a caller pays only
for the question it asks.  Units: m, s, m/s.

A step that fails (a core raising) does not stop ``compute_answers``: its answer is None and
the reason is listed in ``Answers.failures``.
"""

from dataclasses import dataclass, field, replace
import time
import traceback
from typing import Callable, Optional

from dragon_kinematics import contest
import numpy as np

from .report_config import ReportConfig

#: Handles of the paper's sample tables: head, body benches 1, 51, 101, 151, 201, tail rear.
SAMPLE_HANDLES = (0, 1, 51, 101, 151, 201, 223)


@dataclass(frozen=True)
class ContactAnswer:
    """Coil-in limit: time (s), touching benches a < b; the chain (m, m/s) at that time."""

    time: float
    bench_a: int
    bench_b: int
    positions: np.ndarray
    speeds: np.ndarray
    state: object = field(repr=False)


@dataclass(frozen=True)
class PitchAnswer:
    """
    Minimal pitch per method: line_search.SearchResult (answer m, histories, counts).

    The first entry is the headline answer ('illinois', the root finder, when it ran);
    real_evaluations: coil-in checks of the threshold searches' shared cache; end_only: the
    same search with feasibility checked only when the head reaches the circle.
    """

    results: dict
    real_evaluations: int
    turnaround_radius: float
    end_only: object = None

    @property
    def best(self):
        """Return the headline result (of the first method that ran)."""
        return next(iter(self.results.values()))


@dataclass(frozen=True)
class TurnaroundAnswer:
    """S-curve for the turnaround pitch: lengths per radius ratio (m) and the GA plan."""

    pitch: float
    radius: float
    curve: object
    lengths_by_ratio: dict
    ga: Optional[dict]


@dataclass
class Answers:
    """Everything the report computed; None where a step failed (reason in ``failures``)."""

    config: ReportConfig
    coil_in_state: object = None
    turnaround_state: object = None
    contact: Optional[ContactAnswer] = None
    pitch: Optional[PitchAnswer] = None
    turnaround: Optional[TurnaroundAnswer] = None
    max_head_speed: object = None     # dragon_planner.head_speed.HeadSpeedResult
    paper: object = None
    failures: dict = field(default_factory=dict)
    seconds: dict = field(default_factory=dict)


def progress_printer(progress):
    """Return say(message): ``progress('[report  t s] message')``, or nothing if None."""
    started = time.monotonic()

    def say(message):
        if progress is not None:
            progress('[report %6.1f s] %s' % (time.monotonic() - started, message))
    return say


def _step(answers, name, say, fn):
    """Run one step; record its time and, if it raises, its reason (never propagate)."""
    say('%s ...' % name)
    started = time.monotonic()
    try:
        value = fn()
    except Exception as error:  # noqa: B902 - the report goes on without this answer
        answers.failures[name] = '%s: %s' % (type(error).__name__, error)
        say('%s FAILED: %s' % (name, answers.failures[name]))
        tail = traceback.format_exc().strip().splitlines()[-3:]
        answers.failures[name] += ' (' + ' | '.join(s.strip() for s in tail[:-1]) + ')'
        value = None
    answers.seconds[name] = time.monotonic() - started
    say('%s done in %.1f s' % (name, answers.seconds[name]))
    return value


# --- the answers -------------------------------------------------------------------------


def coil_in_tables_answer(config):
    """Coil-in ChainState (positions m, speeds m/s) at ``config.coil_in_times`` (problem 1)."""
    return config.dragon.coil_in().state(np.asarray(config.coil_in_times, dtype=float))


def turnaround_tables_answer(config):
    """Turnaround ChainState at ``config.turnaround_times`` (problem 4's table)."""
    return config.dragon.turnaround(shape=config.shape).state(
        np.asarray(config.turnaround_times, dtype=float))


def coil_in_limit_answer(config):
    """Earliest contact while coiling in (problem 2), with the full state at that time."""
    from dragon_collision.contact_search import coil_in_limit
    event = coil_in_limit(pitch=config.coil_in_pitch, head_speed=config.head_speed,
                          geometry=config.geometry, theta0=config.dragon.start_angle)
    state = event.state
    return ContactAnswer(time=float(event.time), bench_a=int(event.bench_a),
                         bench_b=int(event.bench_b), positions=state.positions[:, 0, :],
                         speeds=state.speeds[:, 0], state=state)


def _pitch_predicates(config):
    """Whole-path and end-only feasibility of a pitch (m), from dragon_planner.pitch_margin."""
    from dragon_planner.pitch_margin import final_clearance, pitch_feasibility

    theta0 = config.dragon.start_angle

    def whole_path(p):
        return pitch_feasibility(p, config.turnaround_radius, config.geometry,
                                 theta0=theta0).feasible

    def end_only(p):
        return final_clearance(p, config.turnaround_radius, config.geometry, theta0) > 0.0
    return whole_path, end_only


def min_pitch_answer(config):
    """Minimal pitch (problem 3) by the planner's default search: ``PitchSearchResult``."""
    from dragon_planner.pitch_search import search_pitch
    lo, hi = config.pitch_bracket
    return search_pitch(lo, hi, config.pitch_tolerance, config.turnaround_radius,
                        geometry=config.geometry, theta0=config.dragon.start_angle)


def _as_search_result(result):
    from dragon_planner.line_search import SearchResult
    return SearchResult(method=result.method, answer=result.pitch, lower=result.lower,
                        upper=result.upper, iterations=result.iterations,
                        evaluations=result.evaluations, lower_history=result.lower_history,
                        upper_history=result.upper_history)


def pitch_answer(config, predicate=None, end_only=None):
    """
    Minimal pitch by each method of ``config.pitch_methods``.

    'illinois' is ``min_pitch_answer`` (it needs the real signed margin, so it runs only when
    ``predicate`` is not given); the threshold searches share one monotone cache of
    ``predicate`` (pitch m -> bool; default the planner's whole-path coil-in check).
    ``end_only`` (default: the planner's check at the circle only, when ``predicate`` is not
    given) is searched once more with the first threshold method, to show what an end-only
    check gives.
    """
    from dragon_planner.line_search import MonotoneCache, threshold_search
    results = {}
    if predicate is None:
        predicate, end_only = _pitch_predicates(config)
        if 'illinois' in config.pitch_methods:
            results['illinois'] = _as_search_result(min_pitch_answer(config))
    cache = MonotoneCache(predicate)
    lo, hi = config.pitch_bracket
    threshold_methods = [m for m in config.pitch_methods if m != 'illinois']
    for method in threshold_methods:
        results[method] = threshold_search(cache, lo, hi, config.pitch_tolerance, method,
                                           check_bracket=(method == threshold_methods[0]))
    end = None
    if end_only is not None and threshold_methods:
        try:
            end = threshold_search(MonotoneCache(end_only), lo, hi, config.pitch_tolerance,
                                   threshold_methods[0], check_bracket=True)
        except ValueError:  # the end-only check does not bracket: nothing to show
            end = None
    return PitchAnswer(results=results, real_evaluations=cache.real,
                       turnaround_radius=config.turnaround_radius, end_only=end)


def _ga_plan(config):
    """Run the planner's search (dragon_planner.turnaround_search); its answer as plain data."""
    from dragon_planner.turnaround_search import plan_turnaround
    plan = plan_turnaround(pitch=config.turnaround_pitch,
                           turnaround_radius=config.turnaround_radius,
                           radius_ratios=config.shape.radius_ratios,
                           sweep_weights=config.shape.sweep_weights,
                           population=config.ga_population, generations=config.ga_generations,
                           seed=config.ga_seed, geometry=config.geometry)
    out = {'source': 'pure core', 'total_length': float(plan.total_length),
           'collision_free': bool(plan.collision_free)}
    for name in ('entry_radius', 'radius_ratio'):
        if hasattr(plan, name):
            out[name] = float(getattr(plan, name))
    for i, arc in enumerate(getattr(plan, 'arcs', ())):
        out['R%d' % (i + 1)] = float(arc.radius)
    out['best_history'] = tuple(float(v) for v in plan.best_fitness)
    mean = getattr(plan, 'mean_fitness', None)
    if mean is None:
        mean = getattr(getattr(plan, 'ga', None), 'mean_history', None)
    out['mean_history'] = tuple(float(v) for v in mean) if mean is not None else None
    return out


def turnaround_answer(config, say=None, run_ga=True):
    """Return the turnaround's arcs (problem 4), two-arc lengths by ratio, (``run_ga``) a plan."""
    from dragon_kinematics.turnaround_shape import turnaround_curve, TurnaroundShape
    lengths = {}
    for ratio in config.radius_ratios:
        curve = turnaround_curve(config.turnaround_pitch,
                                 TurnaroundShape(config.turnaround_radius, (ratio,)))
        lengths[float(ratio)] = curve.total_length
    curve = turnaround_curve(config.turnaround_pitch, config.shape)
    ga, ga_error = None, None
    try:
        ga = _ga_plan(config) if run_ga else None
    except Exception as error:  # noqa: B902 - the closed-form answer stands without the GA
        ga_error = '%s: %s' % (type(error).__name__, error)
        if say:
            say('turnaround GA unavailable: %s' % ga_error)
    answer = TurnaroundAnswer(pitch=config.turnaround_pitch, radius=config.turnaround_radius,
                              curve=curve, lengths_by_ratio=lengths, ga=ga)
    return answer, ga_error


def max_head_speed_answer(config):
    """Largest head speed with every handle <= speed_limit over the turnaround (problem 5)."""
    from dragon_planner.head_speed import max_head_speed
    t0, t1 = config.turnaround_times[0], config.turnaround_times[-1]
    return max_head_speed(pitch=config.turnaround_pitch,
                          turnaround_radius=config.turnaround_radius,
                          speed_limit=config.speed_limit,
                          t_start=min(t0, contest.TURNAROUND_WINDOW_S[0]),
                          t_end=max(t1, contest.TURNAROUND_WINDOW_S[1]),
                          shape=config.shape, geometry=config.geometry)


def compute_answers(config=None, progress: Optional[Callable[[str], None]] = print,
                    pitch_predicate=None, skip=(), contact=None) -> Answers:
    """
    Run every step of the report; ``skip``: step names not to run (their answer stays None).

    ``contact``: a ``ContactAnswer`` already computed for ``config`` (not recomputed).

    Steps: 'coil_in_tables', 'turnaround_tables', 'coil_in_limit', 'min_pitch', 'turnaround',
    'turnaround_ga' (skipped: the closed-form S-curve without the GA; see ``with_ga``),
    'max_head_speed', 'paper_comparison'. ``progress`` receives one line per step start / end
    (None = silent).
    """
    config = (config or ReportConfig()).validate()
    say = progress_printer(progress)
    answers = Answers(config=config)

    def run(name, fn):
        if name in skip:
            answers.failures[name] = 'skipped'
            return None
        return _step(answers, name, say, fn)

    answers.coil_in_state = run('coil_in_tables', lambda: coil_in_tables_answer(config))
    answers.turnaround_state = run('turnaround_tables',
                                   lambda: turnaround_tables_answer(config))
    answers.contact = contact or run('coil_in_limit', lambda: coil_in_limit_answer(config))
    answers.pitch = run('min_pitch', lambda: pitch_answer(config, pitch_predicate))
    result = run('turnaround', lambda: turnaround_answer(
        config, say, run_ga='turnaround_ga' not in skip))
    if result is not None:
        answers.turnaround, ga_error = result
        if ga_error:
            answers.failures['turnaround_ga'] = ga_error
    answers.max_head_speed = run('max_head_speed', lambda: max_head_speed_answer(config))
    if config.dragon.is_contest():   # the paper's numbers are for the contest's dragon only
        answers.paper = run('paper_comparison', lambda: paper_answer(answers))
    return answers


def paper_answer(answers):
    """Put the source paper's numbers beside ours (``paper_comparison``), reusing ``answers``."""
    from .paper_comparison import compute
    c, p = answers.contact, answers.pitch
    best = p.best.answer if p is not None else None
    end = p.end_only.answer if p is not None and p.end_only is not None else None
    return compute(contact=None if c is None else (c.time, c.bench_a, c.bench_b), pitch=best,
                   end_only=end, full=answers.config.paper_variants,
                   geometry=answers.config.geometry)


def with_ga(answers, ga):
    """
    Put a GA plan computed elsewhere (the planner service) into ``answers`` (in place).

    ga: dict with total_length (m), collision_free, best_history (m per generation) and
    optionally entry_radius (m), radius_ratio, R1, R2 (m), source; returns ``answers``.
    """
    if answers.turnaround is not None:
        answers.turnaround = replace(answers.turnaround, ga=dict(ga))
        answers.failures.pop('turnaround_ga', None)
    return answers


__all__ = ['Answers', 'ContactAnswer', 'PitchAnswer', 'SAMPLE_HANDLES', 'TurnaroundAnswer',
           'coil_in_limit_answer', 'coil_in_tables_answer', 'compute_answers',
           'max_head_speed_answer', 'min_pitch_answer', 'paper_answer', 'pitch_answer',
           'progress_printer', 'turnaround_answer', 'turnaround_tables_answer', 'with_ga']

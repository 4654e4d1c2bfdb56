"""
The main job's requests to the planner's services and what it keeps of the answers.

Plain conversions, no node: the requests for a report configuration, the fields of an answer that
summary.md shows, and the GA answer in the shape of the report's GA section.
"""

import math

from dragon_kinematics import contest

SERVICES = ('coil_in_limit', 'search_pitch', 'plan_turnaround', 'max_head_speed',
            'first_contact', 'path_head_speed')


def planner_requests(config, path):
    """
    Return the planner requests for ``config`` (the pure cores' settings) and ``path``.

    ``path``: the job's path of its own (``parade.parade_path``) for first_contact and
    path_head_speed. plan_turnaround asks for the arcs of ``config.shape`` (every arc and sweep,
    whatever their number); max_head_speed's turnaround is the planner's dragon's shape, the
    same dragon the job's parameters give every node.
    """
    from dragon_msgs.srv import CoilInLimit, FirstContact, MaxHeadSpeed, PathHeadSpeed
    from dragon_msgs.srv import PlanTurnaround, SearchPitch
    coil = CoilInLimit.Request(pitch=config.coil_in_pitch, head_speed=config.head_speed)
    pitch = SearchPitch.Request(pitch_min=config.pitch_bracket[0],
                                pitch_max=config.pitch_bracket[1],
                                tolerance=config.pitch_tolerance,
                                turnaround_radius=config.turnaround_radius,
                                method=config.pitch_methods[0])
    shape = config.shape   # the dragon's own (Dragon.shape()) unless the config names one
    plan = PlanTurnaround.Request(pitch=config.turnaround_pitch,
                                  turnaround_radius=shape.entry_radius,
                                  radius_ratios=list(shape.radius_ratios),
                                  sweep_weights=list(shape.sweep_weights),
                                  population=config.ga_population,
                                  generations=config.ga_generations, seed=config.ga_seed)
    t_start, t_end = contest.TURNAROUND_WINDOW_S
    speed = MaxHeadSpeed.Request(pitch=config.turnaround_pitch,
                                 turnaround_radius=config.turnaround_radius,
                                 speed_limit=config.speed_limit, t_start=t_start, t_end=t_end)
    return [('coil_in_limit', CoilInLimit, coil), ('search_pitch', SearchPitch, pitch),
            ('plan_turnaround', PlanTurnaround, plan), ('max_head_speed', MaxHeadSpeed, speed),
            ('first_contact', FirstContact, FirstContact.Request(
                path=path, head_speed=config.head_speed)),
            ('path_head_speed', PathHeadSpeed, PathHeadSpeed.Request(
                path=path, speed_limit=config.speed_limit))]


def summarize_answer(name, answer):
    """Return the fields of a planner answer worth showing in summary.md (plain values)."""
    if answer is None:
        return {'error': 'no answer within the timeout'}
    out = {'success': bool(answer.success)}
    if answer.message:
        out['message'] = answer.message[:200]
    if name == 'coil_in_limit':
        out.update(time=answer.time, bench_a=answer.bench_a, bench_b=answer.bench_b)
    elif name == 'search_pitch':
        out.update(pitch=answer.pitch, iterations=answer.iterations,
                   evaluations=answer.evaluations)
    elif name == 'plan_turnaround':
        out.update(total_length=answer.total_length, collision_free=answer.collision_free,
                   radii=', '.join('%.6f' % a.radius for a in answer.arcs),
                   generations=len(answer.best_fitness))
    elif name == 'max_head_speed':
        out.update(head_speed=answer.head_speed, handle_index=answer.handle_index,
                   time=answer.time)
    elif name == 'first_contact':
        out.update(contact=answer.contact, time=answer.time, bench_a=answer.bench_a,
                   bench_b=answer.bench_b)
    elif name == 'path_head_speed':
        out.update(head_speed=answer.head_speed, handle_index=answer.handle_index,
                   head_s=answer.head_s)
    return out


def ga_from_plan(answer):
    """
    Return the planner's PlanTurnaround answer as the report's GA dict (``answers.with_ga``).

    The entry radius is |start of arc 1| (the head leaves the coil-in spiral there);
    radius_ratio is R1 / R2 (as ``TurnaroundDesign.radius_ratio``), R1 .. Rn every arc's radius.
    """
    ga = {'source': 'planner service', 'total_length': float(answer.total_length),
          'collision_free': bool(answer.collision_free),
          'best_history': tuple(float(v) for v in answer.best_fitness), 'mean_history': None}
    if len(answer.arcs) >= 2:
        a1, a2 = answer.arcs[0], answer.arcs[1]
        ga['entry_radius'] = math.hypot(a1.center.x + a1.radius * math.cos(a1.start_angle),
                                        a1.center.y + a1.radius * math.sin(a1.start_angle))
        ga['radius_ratio'] = a1.radius / a2.radius
        ga.update(('R%d' % (i + 1), float(arc.radius)) for i, arc in enumerate(answer.arcs))
    return ga

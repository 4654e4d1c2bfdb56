"""
The planning cores' answers written into ``dragon_msgs`` responses and messages (no rclpy here).

Each ``fill_*`` function writes one core result into the fields of its service response (or
action result) and returns it; ``plan_message`` builds the ``~/plan`` TurnaroundPlan message.
Lengths m, speeds m/s, times s, angles rad.
"""

from dragon_collision.contact_search import NoContact
from dragon_kinematics.turnaround_shape import turnaround_curve
from dragon_msgs.msg import ArcSegment, TurnaroundPlan
from dragon_ros.state_messages import state_to_msg

from .pitch_margin import coil_in_duration
from .turnaround_verdict import check_design

__all__ = ['arc_msgs', 'dragon_plan_message', 'fill_coil_in_limit', 'fill_first_contact',
           'fill_max_head_speed', 'fill_path_head_speed', 'fill_plan', 'fill_search_pitch',
           'plan_message']


def arc_msgs(arcs):
    """Convert core ``Arc`` objects to ArcSegment messages."""
    out = []
    for arc in arcs:
        msg = ArcSegment()
        msg.center.x, msg.center.y = float(arc.center[0]), float(arc.center[1])
        msg.radius = float(arc.radius)
        msg.start_angle = float(arc.start_angle)
        msg.sweep_angle = float(arc.sweep_angle)
        msg.length = float(arc.length)
        out.append(msg)
    return out


def fill_search_pitch(result, response, method, turnaround_radius=None):
    """
    Write a ``search_pitch`` result (found with ``method``) into a SearchPitch response.

    ``turnaround_radius`` (m): the request's circle; when the head starts inside it at the
    answer there is no coil-in, and the message says so.
    """
    response.pitch = float(result.pitch)
    response.iterations = int(result.iterations)
    response.evaluations = int(result.evaluations)
    response.history_lower = [float(v) for v in result.lower_history]
    response.history_upper = [float(v) for v in result.upper_history]
    response.message = 'minimal pitch %.6f m (%s, %d evaluations)' % (
        result.pitch, method, result.evaluations)
    if turnaround_radius is not None and coil_in_duration(result.pitch,
                                                          turnaround_radius) == 0.0:
        response.message += (
            '; the head starts inside the turnaround_radius %g m circle (16 x pitch = %g m): '
            'there is nothing to coil in, only the starting configuration is checked'
            % (turnaround_radius, 16.0 * result.pitch))
    return response


def fill_plan(result, target, turnaround_radius):
    """
    Write a ``plan_turnaround`` result into a PlanTurnaround response or GA action result.

    ``turnaround_radius`` (m): the circle of the request (named in the message).
    """
    target.arcs = arc_msgs(result.arcs)
    target.total_length = float(result.total_length)
    target.collision_free = bool(result.collision_free)
    target.best_fitness = [float(v) for v in result.best_fitness]
    target.message = (
        '%s %.6f m (entry radius %.6f m, %s), %s; the tangent S-curve entering at the %.3g m '
        'circle is %.6f m: %s%s%s' % (
            'S-curve' if len(result.arcs) == 2 else '%d arcs' % len(result.arcs),
            result.total_length, result.entry_radius, _ratios(result.shape),
            'collision free' if result.collision_free else 'COLLIDES',
            turnaround_radius, result.reference_length,
            'a later entry shortens it' if result.can_shorten else 'not shortened',
            '; stopped early after %d generations' % result.generations
            if result.stopped else '', _plan_notes(result)))
    return target


def _ratios(shape):
    """Describe a shape's radii: 'ratio 2' for two arcs, 'radii 2 : 3 : 1' for more."""
    if shape.n_arcs == 2:
        return 'ratio %.6f' % shape.radius_ratios[0]
    return 'radii %s' % ' : '.join('%g' % k for k in shape.radii)


def _plan_notes(result):
    """Describe the design's provenance: the requested ratio kept (optimal) or why not."""
    notes = []
    if result.seed_optimal:
        notes.append('the requested radius_ratio is kept: with the entry radius fixed every '
                     'two-arc S-curve has this length (closed form, ratio-free), so this '
                     'feasible design is optimal (no GA needed)')
    if result.ratio_note:
        notes.append(result.ratio_note)
    if not result.verified:
        notes.append('checked over the fitness window only (%g .. %g s): the whole-motion '
                     'check was stopped' % result.checked_window)
    return ''.join('; ' + note for note in notes)


def plan_message(pitch, turnaround_radius, shape, arcs, total_length, collision_free,
                 frame_id, stamp):
    """
    Build the TurnaroundPlan message of a turnaround.

    pitch, turnaround_radius, total_length (m); shape: its ``TurnaroundShape``; arcs: the core
    ``Arc`` objects; stamp: builtin_interfaces/Time.
    """
    plan = TurnaroundPlan()
    plan.header.stamp = stamp
    plan.header.frame_id = frame_id
    plan.pitch = float(pitch)
    plan.turnaround_radius = float(turnaround_radius)
    plan.radius_ratio = float(shape.radii[0] / shape.radii[1])
    plan.entry_radius = float(shape.entry_radius)
    plan.radius_ratios = [float(k) for k in shape.radius_ratios]
    plan.sweep_weights = [float(w) for w in shape.sweep_weights]
    plan.arcs = arc_msgs(arcs)
    plan.total_length = float(total_length)
    plan.collision_free = bool(collision_free)
    return plan


def dragon_plan_message(dragon, frame_id, stamp, designs=None):
    """
    Build the TurnaroundPlan of the dragon's S-curve: tangent where it meets the circle.

    ``dragon`` is the graph's ``Dragon`` (its turnaround pitch and shape); collision_free is
    the whole motion's verdict (``check_design``), kept in ``designs`` (a ``DesignCache``: the
    default plan_turnaround request asks for the same design). Raises ValueError when that
    turnaround cannot be evaluated.
    """
    shape = dragon.shape()
    _, collision_free, _ = check_design(dragon.turnaround_pitch, shape, dragon.geometry,
                                        designs)
    curve = turnaround_curve(dragon.turnaround_pitch, shape)
    return plan_message(dragon.turnaround_pitch, dragon.turnaround_radius, shape, curve.arcs,
                        curve.total_length, collision_free, frame_id, stamp)


def fill_coil_in_limit(result, response, frame_id, stamp):
    """
    Write a ``coil_in_limit`` answer into a CoilInLimit response (state at the contact).

    ``result``: a CoilInLimitResult, or the NoContact it raised (contact false, the reason).
    """
    response.contact = not isinstance(result, NoContact)
    if not response.contact:
        response.time, response.bench_a, response.bench_b = 0.0, 0, 0
        response.message = str(result)
        return response
    response.time = float(result.time)
    response.bench_a, response.bench_b = int(result.bench_a), int(result.bench_b)
    response.state = state_to_msg(result.state, 0, frame_id, stamp)
    response.message = 'first contact at t = %.6f s between benches %d and %d' % (
        result.time, result.bench_a, result.bench_b)
    return response


def fill_max_head_speed(result, response):
    """Write a ``max_head_speed`` result into a MaxHeadSpeed response."""
    response.head_speed = float(result.head_speed)
    response.handle_index = int(result.handle_index)
    response.time = float(result.time)
    response.message = ('max head speed %.6f m/s (handle %d reaches the limit at t = %.6f s)'
                        % (result.head_speed, result.handle_index, result.time))
    return response


def fill_first_contact(event, response, duration):
    """Write a ``first_contact_on_route`` answer (ContactEvent or None) into FirstContact."""
    response.contact = event is not None
    if event is None:
        response.time, response.bench_a, response.bench_b = 0.0, 0, 0
        response.message = ('no contact while the head goes from the start to the end of the '
                            'path (%.6f s)' % duration)
        return response
    response.time = float(event.time)
    response.bench_a, response.bench_b = int(event.bench_a), int(event.bench_b)
    response.message = 'first contact at t = %.6f s between benches %d and %d' % (
        event.time, event.bench_a, event.bench_b)
    return response


def fill_path_head_speed(result, response, speed_limit):
    """Write a ``max_head_speed_on_route`` result into a PathHeadSpeed response."""
    response.head_speed = float(result.head_speed)
    response.handle_index = int(result.handle_index)
    response.head_s = float(result.head_s)
    response.message = ('max head speed %.6f m/s: handle %d reaches %g m/s when the head is '
                        '%.6f m along the path' % (result.head_speed, result.handle_index,
                                                   speed_limit, result.head_s))
    return response

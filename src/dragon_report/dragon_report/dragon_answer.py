"""
dragon_answer: one contest question per process, from the pure cores, without a ROS graph.

Usage: ``dragon_answer {q1,q2,q3,q4,q5,all} [...] [--out DIR] [--overwrite] [--params FILE]
[-p NAME:=VALUE] [--radius-ratios R1,R2,... [--sweep-weights W1,W2,...]]``.  Each question
prints its answer for the dragon the parameters describe (the contest's without any;
``--params`` is a ROS 2 parameters file such as the graph reads, ``-p`` one dragon key, both
read by ``dragon_params``) and writes its contest files into DIR (default: the current folder):

  q1  coil-in table 224 handles x 301 s      result1.xlsx, result1_位置.csv, result1_速度.csv
  q2  coil-in limit (first contact)          result2.xlsx, result2.csv
  q3  minimal pitch (Illinois root finder)   (no contest file)
  q4  turnaround S-curve and its table       result4.xlsx, result4_位置.csv, result4_速度.csv
  q5  maximum head speed                     (no contest file)

``--radius-ratios`` gives the turnaround another shape for q4 and q5: n arcs whose radii are
these ratios to the last arc's (``dragon_kinematics.turnaround_shape.TurnaroundShape``; the
dragon's own shape, ``Dragon.shape()``, by default), ``--sweep-weights`` their signed sweeps.

The answers are ``dragon_report.answers``' functions, the ones the main job's report calls;
each question imports only the cores it needs (inside its function), so ``q1`` never loads the
collision or planner packages.  Existing contest files are not overwritten without
``--overwrite``: the run stops before computing anything, names them and exits with 1, as it
does when DIR cannot be made (a file, a read-only place).  A bad argument prints the usage and
exits with 2.  Units: m, s, m/s.
"""

import argparse
from pathlib import Path
import sys
import time

from .contest_files import FILES as STEP_FILES
from .dragon_params import add_dragon_options, dragon_of_args

QUESTIONS = ('q1', 'q2', 'q3', 'q4', 'q5')

#: Files each question writes (relative to --out).
FILES = {'q1': STEP_FILES['coil_in_tables'], 'q2': STEP_FILES['coil_in_limit'], 'q3': (),
         'q4': STEP_FILES['turnaround_tables'], 'q5': ()}


def answer_q1(config, out):
    """Coil-in table (problem 1) into result1: return the lines to print."""
    from .answers import coil_in_tables_answer
    from .contest_files import write_coil_in_tables
    state = coil_in_tables_answer(config)
    write_coil_in_tables(out, state)
    x, y = state.positions[0, -1]
    return ['q1: coil-in table %d handles x %d times; head at t = %g s: (%.6f, %.6f) m, '
            'tail rear speed %.6f m/s' % (state.positions.shape[0], state.positions.shape[1],
                                          state.times[-1], x, y, state.speeds[-1, -1])]


def answer_q2(config, out):
    """Coil-in limit (problem 2) into result2: return the lines to print."""
    from .answers import coil_in_limit_answer
    from .contest_files import write_contact_table
    contact = coil_in_limit_answer(config)
    write_contact_table(out, contact)
    return ['q2: coil-in limit %.6f s: benches %d and %d touch (0 = head); head at '
            '(%.6f, %.6f) m' % (contact.time, contact.bench_a, contact.bench_b,
                                contact.positions[0, 0], contact.positions[0, 1])]


def answer_q3(config, out):
    """Minimal pitch (problem 3): return the lines to print."""
    from .answers import min_pitch_answer
    result = min_pitch_answer(config)
    return ['q3: minimal pitch %.6f m (%s, %d certified evaluations; contact-free at %.9f m, '
            'contact at %.9f m)' % (result.pitch, result.method, result.evaluations,
                                    result.upper, result.lower)]


def answer_q4(config, out):
    """Turnaround S-curve and table (problem 4) into result4: return the lines to print."""
    from .answers import turnaround_answer, turnaround_tables_answer
    from .contest_files import write_turnaround_tables
    turn, _ = turnaround_answer(config, run_ga=False)
    write_turnaround_tables(out, turnaround_tables_answer(config))
    curve = turn.curve
    radii = ', '.join('R%d = %.6f m' % (i + 1, arc.radius) for i, arc in enumerate(curve.arcs))
    if len(curve.arcs) == 2:
        return ['q4: S-curve length %.6f m (%s); changing R1 / R2 does not shorten it'
                % (curve.total_length, radii)]
    return ['q4: turnaround of %d arcs, length %.6f m (%s)' % (len(curve.arcs),
                                                               curve.total_length, radii)]


def answer_q5(config, out):
    """Maximum head speed (problem 5): return the lines to print."""
    from .answers import max_head_speed_answer
    h = max_head_speed_answer(config)
    return ['q5: maximum head speed %.6f m/s (handle %d reaches %g m/s at t = %.6f s)'
            % (h.head_speed, h.handle_index, config.speed_limit, h.time)]


ANSWERS = {'q1': answer_q1, 'q2': answer_q2, 'q3': answer_q3, 'q4': answer_q4,
           'q5': answer_q5}


def parse(argv):
    """Parse the command line (argparse exits with 2 and the usage on a bad argument)."""
    parser = argparse.ArgumentParser(
        prog='dragon_answer', description='Answer contest questions from the pure cores.')
    parser.add_argument('questions', nargs='+', choices=QUESTIONS + ('all',),
                        metavar='{q1,q2,q3,q4,q5,all}', help='question(s) to answer')
    parser.add_argument('--out', default='.', help='folder of the contest files (default .)')
    parser.add_argument('--overwrite', action='store_true',
                        help='replace existing contest files')
    add_dragon_options(
        parser, 'a ROS 2 parameters file describing the dragon (repeatable)')
    parser.add_argument('--radius-ratios', metavar='R1,R2,...', type=_numbers,
                        help="the turnaround's shape for q4 and q5: n arcs' radii relative to "
                        "the last's (R_i / R_n, i < n); default: the dragon's own shape")
    parser.add_argument('--sweep-weights', metavar='W1,W2,...', type=_numbers,
                        help='their signed sweeps relative to one another (negative: '
                        'clockwise; n values summing to 0); default: the first n - 1 share a '
                        'clockwise turn, the last turns back')
    args = parser.parse_args(argv)
    args.dragon = dragon_of_args(parser, args)
    args.shape = _shape_of_args(parser, args)
    wanted = QUESTIONS if 'all' in args.questions else tuple(
        dict.fromkeys(args.questions))   # in the order given, once each
    return args, wanted


def _numbers(text):
    """Parse '2,3.5' into (2.0, 3.5) (argparse reports a ValueError as a usage error)."""
    try:
        return tuple(float(v) for v in text.split(','))
    except ValueError:
        raise argparse.ArgumentTypeError('not a comma-separated list of numbers: %r'
                                         % text) from None


def _shape_of_args(parser, args):
    """Return the TurnaroundShape the options ask for, or None for the dragon's own."""
    if args.radius_ratios is None:
        if args.sweep_weights is not None:
            parser.error('--sweep-weights needs --radius-ratios')
        return None
    from dragon_kinematics.inputs import RADIUS_RATIO
    from dragon_kinematics.turnaround_shape import TurnaroundShape
    try:
        for i, ratio in enumerate(args.radius_ratios):
            RADIUS_RATIO.check(ratio, '--radius-ratios[%d]' % i)
        return TurnaroundShape(args.dragon.turnaround_radius, args.radius_ratios,
                               args.sweep_weights or ())
    except ValueError as error:
        parser.error(str(error))


def main(argv=None):
    """Run the questions; return the exit code (0 answered, 1 refused or failed)."""
    args, wanted = parse(sys.argv[1:] if argv is None else argv)
    out = Path(args.out)
    existing = [out / name for q in wanted for name in FILES[q] if (out / name).exists()]
    if existing and not args.overwrite:
        print('dragon_answer: not overwriting %s (pass --overwrite to replace them)'
              % ', '.join(str(p) for p in existing), file=sys.stderr)
        return 1
    if any(FILES[q] for q in wanted):
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            print('dragon_answer: cannot write the contest files into %s: %s'
                  % (out, error.strerror or error), file=sys.stderr)
            return 1
    from .report_config import ReportConfig
    config = ReportConfig(dragon=args.dragon, turnaround_shape=args.shape).validate()
    if not args.dragon.is_contest():
        from .dragon_text import differences_text
        print("dragon: not the contest's: %s" % differences_text(args.dragon))
    failed = False
    for q in wanted:
        started = time.monotonic()
        try:
            lines = ANSWERS[q](config, out)
        except Exception as error:  # noqa: B902 - one failed question must not lose the others
            print('%s FAILED: %s: %s' % (q, type(error).__name__, error), file=sys.stderr)
            failed = True
            continue
        for line in lines:
            print(line)
        written = [str(out / name) for name in FILES[q]]
        print('    %.2f s%s' % (time.monotonic() - started,
                                '; wrote ' + ', '.join(written) if written else ''))
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())

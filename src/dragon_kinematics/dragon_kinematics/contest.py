"""
The numbers of the contest (problem A of the 2024 CUMCM, the Bench Dragon), in one place.

Units SI, named in each name's suffix (``_M`` m, ``_M_S`` m/s, ``_S`` s, ``_RAD`` rad). Design
notes: docs/kinematics.md#contest. Head handles 3.41 - 2 x 0.275 m apart; ring 16 at start:

>>> round(HEAD_BENCH_LENGTH_M - 2 * HANDLE_OFFSET_M, 12), COIL_IN_THETA0_RAD / (2 * math.pi)
(2.86, 16.0)
"""

import math

__all__ = [
    'HEAD_BENCH_LENGTH_M', 'BODY_BENCH_LENGTH_M', 'BENCH_WIDTH_M', 'HANDLE_OFFSET_M',
    'N_BENCHES', 'N_HANDLES', 'HEAD_SPEED_M_S', 'COIL_IN_PITCH_M', 'COIL_IN_THETA0_RAD',
    'COIL_IN_WINDOW_S', 'TURNAROUND_PITCH_M', 'TURNAROUND_RADIUS_M', 'RADIUS_RATIO',
    'TURNAROUND_WINDOW_S', 'SPEED_LIMIT_M_S',
]

# The benches: one head bench, 221 body benches and a tail bench, all the same width; each bench
# has two handle holes whose centres lie HANDLE_OFFSET_M from its ends.
HEAD_BENCH_LENGTH_M = 3.41
BODY_BENCH_LENGTH_M = 2.20      # body and tail benches
BENCH_WIDTH_M = 0.30
HANDLE_OFFSET_M = 0.275
N_BENCHES = 223
N_HANDLES = N_BENCHES + 1       # handle k is the front handle of bench k; the last the tail's rear

# The head front handle moves at this constant speed along the path (problems 1-4).
HEAD_SPEED_M_S = 1.0

# Problems 1-3: coil-in on the Archimedean spiral r = pitch / (2 pi) * theta, the head front
# handle on ring 16 (theta = 32 pi) at t = 0, moving inward; problem 1 tabulates t in [0, 300] s.
COIL_IN_PITCH_M = 0.55
COIL_IN_THETA0_RAD = 32 * math.pi
COIL_IN_WINDOW_S = (0.0, 300.0)

# Problems 3-5: the turnaround S-curve of two tangent arcs (R1 = RADIUS_RATIO * R2) inside the
# circle of radius TURNAROUND_RADIUS_M (diameter 9 m) on a spiral of TURNAROUND_PITCH_M; t = 0
# when the head enters the first arc, problem 4 tabulates t in [-100, 100] s.
TURNAROUND_PITCH_M = 1.7
TURNAROUND_RADIUS_M = 4.5
RADIUS_RATIO = 2.0
TURNAROUND_WINDOW_S = (-100.0, 100.0)

# Problem 5: no handle may move faster than this on the turnaround motion.
SPEED_LIMIT_M_S = 2.0

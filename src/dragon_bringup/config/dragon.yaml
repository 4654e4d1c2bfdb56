# Bench Dragon: the one shared parameters file of the graph (installed as
# share/dragon_bringup/config/dragon.yaml; dragon_bringup passes it to every node with
# --params-file, then the user's own --params FILEs and its options, which override it).
# Nodes run under the namespace /dragon, hence the wildcard keys: '/**' matches every node,
# '/**/kinematics' the node named kinematics in any namespace.
# The '/**' section comes LAST on purpose: rcl applies sections in the order their keys first
# appear and puts '-p name:=value' into '/**', so with '/**' last a '-p' beats every key here.

/**/kinematics:
  ros__parameters:
    # Scenario to play: 'coil_in' (problem 1: pitch 0.55 m, head at theta = 32 pi at t = 0) or
    # 'turnaround' (problem 4: coil in, S-curve of two arcs, coil out).
    scenario: coil_in
    # Publishing rate of handle_poses and dragon_state (Hz).
    publish_rate_hz: 10.0
    # Scenario seconds per second of the node clock (1.0 = real time, 0 = frozen).
    time_scale: 1.0
    # Playback window (s); t_start = t_end = 0 selects the scenario's default window
    # (coil_in 0 .. 300 s, turnaround -100 .. 100 s).
    t_start: 0.0
    t_end: 0.0
    # Start again at t_start after t_end (otherwise the last frame stays).
    loop: false
    # Frame of every published pose (the dragon's ground plane, origin at the spiral centre, m).
    frame_id: dragon

/**/planner:
  ros__parameters:
    # Time bound of one planning request (s); a request that overruns answers success: false.
    request_timeout_s: 60.0
    # Default GA population size and generation cap of the turnaround optimiser (a request's
    # population 0 / generations 0), in [2, 1000] and [1, 100000] like the requests' fields.
    ga_population: 12
    ga_generations: 12
    # Frame of the published plan.
    frame_id: dragon

/**/recorder:
  ros__parameters:
    # Topics to record, relative to the recorder's namespace (so /dragon/handle_poses ...).
    # An entry is 'name' for a topic of the graph (type and QoS known), or 'name:pkg/msg/Type'
    # with an optional ':transient_local' suffix for any other topic (quote such entries:
    # -p "topics:=['chatter:std_msgs/msg/String']").
    topics: [handle_poses, dragon_state, contacts, contact_events, planner/plan, path,
      kinematics/route]
    # Storage plugin: 'mcap' (default) or 'sqlite3'.
    storage: mcap
    # Replace an existing bag at bag_path (only a directory that is a bag); false: refuse, exit 2.
    overwrite: false
    # Seconds between flushes of the written data to disk (0 = only at close): bounds what a
    # kill -9 can lose.
    flush_period_s: 1.0

/**:
  ros__parameters:
    # The dragon description: every node reads these keys (read-only), and so do dragon_answer
    # and dragon_main_job (--params FILE); a value out of its range stops the node with the
    # reason. The values are the contest's; see docs/dragon.md for every key's range.
    # Length of the head bench (m).
    head_length: 3.41
    # Length of each body bench and of the tail bench (m).
    body_length: 2.20
    # Width of every bench (m).
    width: 0.30
    # Distance from a bench end to the centre of its handle hole (m): handle spacing is
    # 3.41 - 2 * 0.275 = 2.86 m on the head bench, 2.20 - 2 * 0.275 = 1.65 m on the others.
    hole_offset: 0.275
    # Number of benches: 1 head + 221 body + 1 tail = 223 (224 handles).
    n_benches: 223
    # Spiral pitch of the coil-in (problems 1 and 2) and of the turnaround (problems 4, 5) (m).
    coil_in_pitch: 0.55
    turnaround_pitch: 1.7
    # Speed of the head's front handle along its path (m/s).
    head_speed: 1.0
    # Polar angle of the head's front handle on the coil-in spiral at t = 0 (rad): 32 pi,
    # ring 16.
    start_angle: 100.53096491487338
    # Radius of the turnaround circle (m; diameter 9 m) and R1 / R2 of the S-curve's arcs.
    turnaround_radius: 4.5
    radius_ratio: 2.0
    # Largest speed allowed for any handle (m/s, problem 5).
    speed_limit: 2.0

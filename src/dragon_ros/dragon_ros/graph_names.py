"""
The graph's names in one registry: every topic, service and action, its type, its QoS, who uses it.

Names are relative to the graph's namespace (``/dragon``): ``handle_poses`` is
``/dragon/handle_poses``, the planner's node-owned ``~/plan`` is ``planner/plan``. The nodes take
their publishers' QoS from here (``qos_overrides.publisher_profile``), the recorder its known
topics and default list, the viewer what it relays, the main job what it records, the start
script where a ``qos_overrides.*`` parameter goes, and the tests check the README and the shared
dragon.yaml against it. ``NAMESPACE`` and ``NODE_NAMES`` are the graph's namespace and its nodes
(in the start script's start order; their executables are ``dragon_bringup.processes.NODES``).
Pure data, no rclpy.

>>> topic('handle_poses').msgtype, topic('handle_poses').publisher
('geometry_msgs/msg/PoseArray', 'kinematics')
>>> [t.name for t in TOPICS if t.name in RECORDED][:4]
['handle_poses', 'dragon_state', 'contacts', 'contact_events']
"""

from dataclasses import dataclass

__all__ = ['ACTIONS', 'Action', 'CLIENT', 'EVENT_SUFFIX', 'FRAME_ID', 'NAMESPACE', 'NODE_NAMES',
           'RECORDED', 'SERVICE_QUEUE', 'SERVICES', 'Service', 'TOPICS', 'Topic', 'event_topics',
           'service', 'topic']

NAMESPACE = '/dragon'
#: The graph's nodes, in the start script's start order (the recorder only with --record, the
#: viewer only with --view).
NODE_NAMES = ('kinematics', 'collision', 'planner', 'recorder', 'viewer')
#: The publisher of a topic that comes from outside the graph (a client's stack).
CLIENT = '(your stack)'
#: Requests a service (and an action's goal, cancel and result services) keeps queued while it
#: works, and answers its clients keep: rclpy's default keeps 10 and drops the rest unanswered;
#: 30 clients calling at once (docs/reliability.md) fit with room to spare.
SERVICE_QUEUE = 100
#: The frame of every pose the graph publishes and every path it takes (the kinematics node's
#: ``frame_id``): the dragon's ground plane, x and y in metres, z up.
FRAME_ID = 'dragon'


@dataclass(frozen=True)
class Topic:
    """
    One topic: ``publisher`` node, ``subscribers`` (nodes of the graph), publisher QoS.

    ``depth`` keep-last depth; ``transient_local``: late joiners get the last ``depth``
    messages; every topic of the graph is RELIABLE.
    """

    name: str
    msgtype: str
    publisher: str
    subscribers: tuple
    depth: int
    transient_local: bool
    description: str
    #: Whether ``qos_overrides.<topic>.<side>.durability`` is taken (besides history, depth
    #: and reliability): the path, so that a stack's volatile publisher can be met.
    durability_overridable: bool = False


@dataclass(frozen=True)
class Service:
    """One service: its name (``<node>/<service>``), type and the node that serves it."""

    name: str
    srvtype: str
    server: str

    @property
    def event_topic(self):
        """Return the topic of its calls with introspection on (``<name>/_service_event``)."""
        return self.name + EVENT_SUFFIX

    @property
    def event_type(self):
        """Return the type of its calls' events, ``pkg/srv/Srv_Event``."""
        return self.srvtype + '_Event'


@dataclass(frozen=True)
class Action:
    """One action: its name (``<node>/<action>``), type and the node that serves it."""

    name: str
    actiontype: str
    server: str


EVENT_SUFFIX = '/_service_event'

# Poses and states: every frame matters (the collision node, the recorder), and a restarted
# node's first frames must still reach a recorder that matches late: transient local, 500 frames
# (2.5 s at 200 Hz). Contacts the same, for the same recorder. The plan: the latest, for late
# joiners. Markers: the newest only, for a viewer. A path: the latest, also to a kinematics node
# that starts after the client published it. Routes played: the last 10 for a late recorder (a
# route is up to 8 MB, and a writer keeps its whole history).
TOPICS = (
    Topic('handle_poses', 'geometry_msgs/msg/PoseArray', 'kinematics',
          ('collision', 'recorder', 'viewer'), 500, True,
          '224 handle centres; orientation = yaw of the bench that starts at the handle'),
    Topic('dragon_state', 'dragon_msgs/msg/DragonState', 'kinematics',
          ('collision', 'recorder', 'viewer'), 500, True,
          'the same with velocities, speeds, path segments and the scenario time'),
    Topic('contacts', 'dragon_msgs/msg/ContactArray', 'collision', ('recorder', 'viewer'), 500,
          True, 'one per checked frame: every touching pair and the least clearance'),
    Topic('contact_events', 'dragon_msgs/msg/ContactEvent', 'collision', ('recorder',), 500,
          True, 'a touching pair began or ended, between two checked frames'),
    Topic('planner/plan', 'dragon_msgs/msg/TurnaroundPlan', 'planner', ('recorder', 'viewer'),
          1, True, 'the latest turnaround plan'),
    Topic('kinematics/markers', 'visualization_msgs/msg/MarkerArray', 'kinematics', ('viewer',),
          1, False, 'one box per bench at its true size, <= 10 Hz, only while subscribed'),
    Topic('kinematics/route', 'nav_msgs/msg/Path', 'kinematics', ('recorder',), 10, True,
          'each path it plays (from path or set_path), stamped when its playback started'),
    Topic('path', 'nav_msgs/msg/Path', CLIENT, ('kinematics', 'recorder'), 1, True,
          "a path of your own for the dragon to follow (poses' x, y; kinematics plays it)",
          durability_overridable=True),
)

SERVICES = (
    Service('kinematics/get_state', 'dragon_msgs/srv/GetState', 'kinematics'),
    Service('kinematics/get_state_table', 'dragon_msgs/srv/GetStateTable', 'kinematics'),
    Service('kinematics/set_path', 'dragon_msgs/srv/SetPath', 'kinematics'),
    Service('planner/search_pitch', 'dragon_msgs/srv/SearchPitch', 'planner'),
    Service('planner/plan_turnaround', 'dragon_msgs/srv/PlanTurnaround', 'planner'),
    Service('planner/coil_in_limit', 'dragon_msgs/srv/CoilInLimit', 'planner'),
    Service('planner/max_head_speed', 'dragon_msgs/srv/MaxHeadSpeed', 'planner'),
    Service('planner/first_contact', 'dragon_msgs/srv/FirstContact', 'planner'),
    Service('planner/path_head_speed', 'dragon_msgs/srv/PathHeadSpeed', 'planner'),
)

ACTIONS = (
    Action('planner/plan_turnaround_action', 'dragon_msgs/action/OptimizeTurnaround', 'planner'),
)

#: What the recorder records by default (its ``topics`` parameter).
RECORDED = ('handle_poses', 'dragon_state', 'contacts', 'contact_events', 'planner/plan', 'path',
            'kinematics/route')


def _entry(kind, name, entries):
    """Return the entry of ``entries`` named ``name`` (or by its last component); KeyError."""
    for entry in entries:
        if name in (entry.name, entry.name.rsplit('/', 1)[-1]):
            return entry
    raise KeyError("no %s '%s' in the graph (one of %s)"
                   % (kind, name, ', '.join(e.name for e in entries)))


def topic(name):
    """Return the Topic of ``name`` (relative, or by its last component); KeyError if none."""
    return _entry('topic', name, TOPICS)


def service(name):
    """Return the Service of ``name`` (relative, or by its last component); KeyError if none."""
    return _entry('service', name, SERVICES)


def event_topics(server=None):
    """Return the ``_service_event`` topics of every service (of ``server`` only, if given)."""
    return tuple(s.event_topic for s in SERVICES if server in (None, s.server))

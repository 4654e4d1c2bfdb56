"""
One "host" of the multi-host test: what a ROS process on this host sees of the /dragon graph.

Run as a script (``python multi_host_probe.py --seconds S [--call]``) inside a network namespace
through the project's process helper. It counts the handle_poses and contacts it receives,
notes which pose stamps it saw, calls ``/dragon/planner/coil_in_limit`` once with ``--call`` as
soon as the service shows up, and prints ONE JSON line on stdout (prefixed ``PROBE ``): the
/dragon nodes it saw, the counts, how many contacts carry the stamp of a pose seen here, and the
service answer. Once it has everything asked for (``--want-nodes`` seen, ``--want-contacts``
contacts and, with ``--want-answer``, the answer) it watches ``--linger`` seconds more and
stops; it stops after ``--seconds`` in any case (a liveness bound, not a measurement).
"""

import argparse
import json
import os
import sys
import time

from dragon_bringup.processes import NAMESPACE


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument('--seconds', type=float, required=True)
    parser.add_argument('--call', action='store_true')
    parser.add_argument('--want-answer', action='store_true', help='wait for the --call answer')
    parser.add_argument('--want-contacts', type=int, default=20)
    parser.add_argument('--want-nodes', default='', help='comma-separated /dragon node names')
    parser.add_argument('--linger', type=float, default=0.0)
    args = parser.parse_args(argv)

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from dragon_msgs.msg import ContactArray
    from dragon_msgs.srv import CoilInLimit
    from geometry_msgs.msg import PoseArray

    context = rclpy.Context()
    rclpy.init(args=[], context=context, domain_id=int(os.environ['ROS_DOMAIN_ID']))
    node = rclpy.create_node('probe_%d' % os.getpid(), namespace=NAMESPACE, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    qos = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
    seen = {'poses': 0, 'contacts': 0, 'contacts_of_our_poses': 0}
    stamps = set()

    def on_poses(msg):
        seen['poses'] += 1
        stamps.add((msg.header.stamp.sec, msg.header.stamp.nanosec))

    def on_contacts(msg):
        seen['contacts'] += 1
        if (msg.header.stamp.sec, msg.header.stamp.nanosec) in stamps:
            seen['contacts_of_our_poses'] += 1

    node.create_subscription(PoseArray, 'handle_poses', on_poses, qos)
    node.create_subscription(ContactArray, 'contacts', on_contacts, qos)
    client = node.create_client(CoilInLimit, 'planner/coil_in_limit')
    future, answer, nodes = None, None, set()
    wanted = {name for name in args.want_nodes.split(',') if name}
    lingering = False
    deadline = time.monotonic() + args.seconds
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
        nodes |= {name for name, ns in node.get_node_names_and_namespaces()
                  if ns == NAMESPACE and not name.startswith('probe_')}
        if args.call and future is None and client.service_is_ready():
            future = client.call_async(CoilInLimit.Request())
        if future is not None and future.done() and answer is None:
            result = future.result()
            answer = {'success': result.success, 'time': result.time,
                      'bench_a': result.bench_a, 'bench_b': result.bench_b}
        done = (seen['contacts_of_our_poses'] >= args.want_contacts and wanted <= nodes
                and (not args.want_answer or answer is not None))
        if done and not lingering:
            lingering = True
            deadline = min(deadline, time.monotonic() + args.linger)
    print('PROBE ' + json.dumps(dict(seen, nodes=sorted(nodes), answer=answer)), flush=True)
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    return 0


if __name__ == '__main__':
    sys.exit(main())

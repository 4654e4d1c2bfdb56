"""
A server whose answers get lost: what rmw_fastrtps does to a brand-new client's first answer.

``python lossy_server.py NAMESPACE DROP...`` serves ``NAMESPACE/planner/coil_in_limit``
(dragon_msgs/CoilInLimit) until SIGINT. Request n (counted from 1, whichever client sent it)
is served, and its answer is sent unless n is one of DROP: then it is never sent, as when the
server has not yet matched the client's response reader. An answer carries ``time = n``, so the
client sees which copy was answered. Each request is printed (``request n: answered`` or
``dropped``).
"""

import sys

from dragon_msgs.srv import CoilInLimit
import rclpy
from rclpy.executors import ExternalShutdownException


def main(namespace, drop):
    rclpy.init()
    node = rclpy.create_node('lossy_planner', namespace=namespace)
    count = [0]

    def serve(request, response):
        count[0] += 1
        response.success, response.time = True, float(count[0])
        response.message = 'request %d' % count[0]
        return response
    service = node.create_service(CoilInLimit, 'planner/coil_in_limit', serve)
    send = service.send_response

    def send_or_drop(response, header):
        lost = count[0] in drop
        print('request %d: %s' % (count[0], 'dropped' if lost else 'answered'), flush=True)
        if not lost:
            send(response, header)
    service.send_response = send_or_drop
    print('serving', flush=True)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main(sys.argv[1], {int(n) for n in sys.argv[2:]})

"""
ROS_DOMAIN_ID read before rclpy starts: a domain DDS cannot use is refused with the reason.

rcl refuses a ROS_DOMAIN_ID that does not start with a digit, but reads '7x' as domain 7, a
negative one as its "default domain" (0), both silently, and takes one above 232 although DDS
has no ports for it (the DDSI-RTPS port mapping gives domain d the ports 7400 + 250 d +
offsets, above 65535 beyond d = 232). Fast DDS then ends the process from inside node
creation, exit code 1, with one log line and no word from the program. Every process of the
project that joins the graph (each node, the start script, the main job) asks ``problem``
first. The limit of 232 is the DDS one: it holds for the default rmw (Fast DDS) and the other
DDS rmws, not for an rmw named in RMW_IMPLEMENTATION that is not DDS (rmw_zenoh_cpp maps
domains otherwise). Pure: no rclpy.

>>> [problem(env) is None for env in ({'ROS_DOMAIN_ID': '7'}, {}, {'ROS_DOMAIN_ID': ' '})]
[True, True, True]
>>> print(problem({'ROS_DOMAIN_ID': '300'})[:57])
ROS_DOMAIN_ID=300: DDS has no ports for a domain above 232
"""

import os

__all__ = ['problem', 'MAX_DOMAIN_ID']

VARIABLE = 'ROS_DOMAIN_ID'
#: The rmw implementations that speak DDS (RMW_IMPLEMENTATION unset: Fast DDS, Jazzy's default).
DDS_RMWS = ('rmw_fastrtps_cpp', 'rmw_fastrtps_dynamic_cpp', 'rmw_cyclonedds_cpp',
            'rmw_connextdds', 'rmw_gurumdds_cpp')
#: The largest domain whose DDS ports fit in 16 bits (7400 + 250 x 232 + 10 + 2 x 62 = 65534).
MAX_DOMAIN_ID = 232
_HINT = "use 0..%d (0..101 keeps clear of Linux's ephemeral ports)" % MAX_DOMAIN_ID


def problem(environ=None):
    """
    Return why ``environ``'s ROS_DOMAIN_ID cannot be used, or None when it can (or is unset).

    Parameters
    ----------
    environ : mapping, optional
        The environment (default ``os.environ``); empty or blank counts as unset, as in rcl.

    Returns
    -------
    str or None
        One line naming the value, the rule and the values to use.

    Examples
    --------
    >>> print(problem({'ROS_DOMAIN_ID': '-1'})[:45])
    ROS_DOMAIN_ID=-1 is negative (rcl would take

    """
    environ = os.environ if environ is None else environ
    value = environ.get(VARIABLE, '')
    if not value.strip():
        return None
    try:
        domain = int(value.strip(), 10)
    except ValueError:
        return '%s=%r is not an integer: %s' % (VARIABLE, value, _HINT)
    if domain < 0:
        return ('%s=%s is negative (rcl would take it for the default domain, 0): %s'
                % (VARIABLE, value.strip(), _HINT))
    rmw = environ.get('RMW_IMPLEMENTATION', '').strip()
    if domain > MAX_DOMAIN_ID and (not rmw or rmw in DDS_RMWS):
        return ('%s=%d: DDS has no ports for a domain above %d (7400 + 250 x domain + offsets '
                'must stay below 65536); %s' % (VARIABLE, domain, MAX_DOMAIN_ID, _HINT))
    return None

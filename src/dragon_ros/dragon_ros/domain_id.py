"""
ROS_DOMAIN_ID read before rclpy starts: a domain DDS cannot use is refused with the reason.

rcl reads ROS_DOMAIN_ID with C's ``strtoul(value, &end, 0)``: base 0, so '010' is octal (domain
8), '0x10' hexadecimal (16), and it stops at the first character it cannot take ('1_0' is domain
1, '7x' domain 7), skips leading spaces, takes a '-' (''-1'' wraps to its "default domain", 0),
and refuses only a value in which it finds no number at all (' '). Python's ``int()``, the
shell, a YAML file or a person read several of those otherwise ('010' is 10 there). So a value
is taken only when it is plain decimal digits without a leading zero (or '0'): everyone reads
it alike. Anything else is refused, naming the value and what rcl would read (``rcl_reads``,
held to rcl itself in tests/test_domain_id.py).

rcl also takes a domain above 232 although DDS has no ports for it (the DDSI-RTPS port mapping
gives domain d the ports 7400 + 250 d + offsets, above 65535 beyond d = 232); Fast DDS then
ends the process from inside node creation, exit code 1, with one log line and no word from
the program. Every process of the project that joins the graph (each node, the start script,
the main job) asks ``problem`` first. The limit of 232 is the DDS one: it holds for the default
rmw (Fast DDS) and the other DDS rmws, not for an rmw named in RMW_IMPLEMENTATION that is not
DDS (rmw_zenoh_cpp maps domains otherwise). Pure: no rclpy.

>>> [problem(env) is None for env in ({'ROS_DOMAIN_ID': '7'}, {}, {'ROS_DOMAIN_ID': ''})]
[True, True, True]
>>> print(problem({'ROS_DOMAIN_ID': '300'})[:58])
ROS_DOMAIN_ID=300: DDS has no ports for a domain above 232
>>> rcl_reads('010'), rcl_reads('0213'), rcl_reads('1_0'), rcl_reads(' ')
(8, 139, 1, None)
"""

import os
import re
import string

__all__ = ['MAX_DOMAIN_ID', 'domain', 'problem', 'rcl_reads']

VARIABLE = 'ROS_DOMAIN_ID'
#: The rmw implementations that speak DDS (RMW_IMPLEMENTATION unset: Fast DDS, Jazzy's default).
DDS_RMWS = ('rmw_fastrtps_cpp', 'rmw_fastrtps_dynamic_cpp', 'rmw_cyclonedds_cpp',
            'rmw_connextdds', 'rmw_gurumdds_cpp')
#: The largest domain whose DDS ports fit in 16 bits (7400 + 250 x 232 + 10 + 2 x 62 = 65534).
MAX_DOMAIN_ID = 232
_HINT = "use 0..%d (0..101 keeps clear of Linux's ephemeral ports)" % MAX_DOMAIN_ID
_PLAIN = re.compile(r'0|[1-9][0-9]*')
_C_SPACE = ' \t\n\v\f\r'   # isspace() in the C locale
_ULONG_MAX = 2 ** 64 - 1   # also rcl's RCL_DEFAULT_DOMAIN_ID (SIZE_MAX): rmw's domain 0


def rcl_reads(value):
    """
    Return the domain rcl reads from the text ``value`` (``strtoul`` base 0), None if it refuses.

    rcl refuses a value where ``strtoul`` finds no number, reads 0 with more text behind it, or
    overflows; ``ULONG_MAX`` (what '-1' wraps to) is its default domain, 0.

    Examples
    --------
    >>> rcl_reads('0x10'), rcl_reads('-1'), rcl_reads('7x'), rcl_reads('0 ')
    (16, 0, 7, None)

    """
    text = value.lstrip(_C_SPACE)
    sign = text[:1] if text[:1] in ('+', '-') else ''
    text = text[len(sign):]
    if text[:2].lower() == '0x' and text[2:3] and text[2] in string.hexdigits:
        base, digits, text = 16, string.hexdigits, text[2:]
    elif text[:1] == '0':
        base, digits = 8, string.octdigits
    else:
        base, digits = 10, string.digits
    used = 0
    while used < len(text) and text[used] in digits:
        used += 1
    if not used:
        return None if value else 0   # no number: strtoul's end is the whole value
    number = int(text[:used], base)
    if number > _ULONG_MAX:
        return None   # ERANGE: "ROS_DOMAIN_ID is out of range"
    if sign == '-':
        number = -number % 2 ** 64
    if number == 0 and text[used:]:
        return None   # "ROS_DOMAIN_ID is not an integral number"
    return 0 if number == _ULONG_MAX else number


def _not_plain(value):
    """Why ``value`` (not plain digits) is refused, and what rcl would make of it."""
    read = rcl_reads(value)
    stripped = value.strip(_C_SPACE)
    if stripped.startswith('-') and stripped[1:].isdigit():
        why = 'is negative'
    elif value != stripped and _PLAIN.fullmatch(stripped):
        why = 'has spaces around the number'
    elif stripped[:2].lower() == '0x':
        why = 'is hexadecimal'
    elif len(stripped) > 1 and stripped.isdigit():
        why = 'has a leading zero, which rcl reads as octal'
    else:
        why = 'is not an integer'
    if read is None:
        reads = 'rcl refuses it'
    elif read == 0 and stripped.startswith('-'):
        reads = 'rcl would take it for the default domain, 0'
    else:
        reads = 'rcl would read domain %d' % read
    return '%s=%r %s (%s): write the domain as plain decimal digits; %s' % (
        VARIABLE, value, why, reads, _HINT)


def problem(environ=None):
    """
    Return why ``environ``'s ROS_DOMAIN_ID cannot be used, or None when it can (or is unset).

    Parameters
    ----------
    environ : mapping, optional
        The environment (default ``os.environ``); an empty value counts as unset, as in rcl.

    Returns
    -------
    str or None
        One line naming the value, the rule and the values to use.

    Examples
    --------
    >>> print(problem({'ROS_DOMAIN_ID': '-1'})[:35])
    ROS_DOMAIN_ID='-1' is negative (rcl
    >>> print(problem({'ROS_DOMAIN_ID': '010'})[:69])
    ROS_DOMAIN_ID='010' has a leading zero, which rcl reads as octal (rcl

    """
    environ = os.environ if environ is None else environ
    value = environ.get(VARIABLE, '')
    if value == '':
        return None
    if not _PLAIN.fullmatch(value):
        return _not_plain(value)
    number = int(value)
    rmw = environ.get('RMW_IMPLEMENTATION', '').strip()
    if number > MAX_DOMAIN_ID and (not rmw or rmw in DDS_RMWS):
        return ('%s=%d: DDS has no ports for a domain above %d (7400 + 250 x domain + offsets '
                'must stay below 65536); %s' % (VARIABLE, number, MAX_DOMAIN_ID, _HINT))
    return None


def domain(environ=None):
    """
    Return the domain of ``environ``'s ROS_DOMAIN_ID (0 when unset); ValueError if ``problem``.

    >>> domain({}), domain({'ROS_DOMAIN_ID': '42'})
    (0, 42)
    """
    environ = os.environ if environ is None else environ
    unusable = problem(environ)
    if unusable:
        raise ValueError(unusable)
    return int(environ.get(VARIABLE, '') or 0)

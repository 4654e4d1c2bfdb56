"""dragon_ros.domain_id against the DDSI-RTPS port mapping, computed here."""

from dragon_ros.domain_id import MAX_DOMAIN_ID, problem
import pytest

# DDSI-RTPS 2.2, 9.6.1.1: PB 7400, DG 250, PG 2, offsets d0 0, d1 10, d2 1, d3 11.
PB, DG, PG, D0, D1, D2, D3 = 7400, 250, 2, 0, 10, 1, 11


def _highest_port(domain, participant=0):
    return max(PB + DG * domain + D0, PB + DG * domain + D2,
               PB + DG * domain + D1 + PG * participant,
               PB + DG * domain + D3 + PG * participant)


def test_domain_id_limit():
    largest = max(d for d in range(1000) if _highest_port(d) <= 65535)
    assert largest == MAX_DOMAIN_ID == 232
    assert problem({'ROS_DOMAIN_ID': str(largest)}) is None
    assert 'above 232' in problem({'ROS_DOMAIN_ID': str(largest + 1)})


@pytest.mark.parametrize('value', ['', '0', '42', '232'])
def test_usable_or_unset(value):
    assert problem({'ROS_DOMAIN_ID': value}) is None


# What rcl reads (strtoul base 0), seen with rclpy's Context.get_domain_id() here; None: rcl
# refuses it. Only plain decimal digits are read alike by rcl and everyone else.
RCL_READS = {'010': 8, '0213': 139, '1_0': 1, '7x': 7, '0x10': 16, '-1': 0, ' 7': 7, '7 ': 7,
             '+7': 7, '00': 0, '007': 7, ' ': None, '0 ': None, 'abc': None}


@pytest.mark.parametrize('value, why', [
    ('-1', 'negative'), ('abc', 'not an integer'), ('1.5', 'not an integer'),
    ('0x10', 'hexadecimal'), ('010', 'leading zero'), ('0213', 'leading zero'),
    ('1_0', 'not an integer'), (' 7 ', 'spaces'), ('  ', 'not an integer'),
    ('+7', 'not an integer')])
def test_refused_with_the_reason_and_what_rcl_reads(value, why):
    text = problem({'ROS_DOMAIN_ID': value})
    assert why in text and 'use 0..232' in text and repr(value) in text, text
    read = RCL_READS.get(value)
    if value in RCL_READS and read is None:
        assert 'rcl refuses it' in text, text
    elif value == '-1':
        assert 'the default domain, 0' in text, text
    elif value in RCL_READS:
        assert 'rcl would read domain %d' % read in text, text


def test_rcl_reads_as_strtoul_base_0():
    from dragon_ros.domain_id import rcl_reads
    for value, read in RCL_READS.items():
        assert rcl_reads(value) == read, value


def test_the_port_limit_is_the_dds_rmws_only():
    assert 'above 232' in problem({'ROS_DOMAIN_ID': '300',
                                   'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'})
    assert problem({'ROS_DOMAIN_ID': '300', 'RMW_IMPLEMENTATION': 'rmw_zenoh_cpp'}) is None
    assert 'negative' in problem({'ROS_DOMAIN_ID': '-1', 'RMW_IMPLEMENTATION': 'rmw_zenoh_cpp'})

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


@pytest.mark.parametrize('value', ['', '  ', '0', '42', ' 7 '])
def test_usable_or_unset(value):
    assert problem({'ROS_DOMAIN_ID': value}) is None


@pytest.mark.parametrize('value, why', [('-1', 'negative'), ('abc', 'not an integer'),
                                        ('1.5', 'not an integer'), ('0x10', 'not an integer')])
def test_refused_with_the_reason(value, why):
    assert why in problem({'ROS_DOMAIN_ID': value}) and 'use 0..232' in problem(
        {'ROS_DOMAIN_ID': value})


def test_the_port_limit_is_the_dds_rmws_only():
    assert 'above 232' in problem({'ROS_DOMAIN_ID': '300',
                                   'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'})
    assert problem({'ROS_DOMAIN_ID': '300', 'RMW_IMPLEMENTATION': 'rmw_zenoh_cpp'}) is None
    assert 'negative' in problem({'ROS_DOMAIN_ID': '-1', 'RMW_IMPLEMENTATION': 'rmw_zenoh_cpp'})

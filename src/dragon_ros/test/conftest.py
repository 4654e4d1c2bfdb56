"""The dragon_ros tests' own rclpy context: one per test, on this run's ROS_DOMAIN_ID."""

import os

import pytest


@pytest.fixture
def context():
    """Give an initialised rclpy.Context, shut down after the test."""
    import rclpy
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(os.environ.get('ROS_DOMAIN_ID', '0')))
    yield context
    rclpy.try_shutdown(context=context)

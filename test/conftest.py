"""Test-session set-up: DDS isolation for every in-process or subprocess ROS node.

A random ROS_DOMAIN_ID (1-100) per session and localhost-only discovery, set before anything
imports rclpy, so concurrent test runs on one machine never see each other's topics."""
import os
import random
import sys

os.environ['ROS_DOMAIN_ID'] = str(random.SystemRandom().randint(1, 100))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.pop('ROS_STATIC_PEERS', None)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

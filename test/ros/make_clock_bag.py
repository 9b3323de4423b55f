#!/usr/bin/env python3
"""make_clock_bag.py OUT.bag [--seconds S]: a bag that only times a clock. `rosbag play --loop --clock` of it
gives /clock, which jumps back to its start at every loop (the fault campaign's sim time). One std_msgs/Empty
every 10 ms from t = 1000 s (never bag time 0)."""
import argparse

import rosbag
import rospy
from std_msgs.msg import Empty


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("out")
    parser.add_argument("--seconds", type=float, default=4.0)
    args = parser.parse_args()
    with rosbag.Bag(args.out + ".tmp", "w") as bag:
        for i in range(int(args.seconds * 100) + 1):
            bag.write("/fault_campaign/clock_marks", Empty(), rospy.Time(1000) + rospy.Duration(i * 0.01))
    import os
    os.replace(args.out + ".tmp", args.out)


if __name__ == "__main__":
    main()

#!/bin/sh
# The robot's computer of a two-machine set-up (README "Two machines"): the sim bridge (on the
# real robot: its drivers) and the F/T compensator, next to the sensor.
#
#   PEER=<pc address> INTERFACE=<nic facing the pc> launch/robot_host.sh [launch options]
#
# PEER set: unicast discovery to that host only (ROS_STATIC_PEERS, no multicast); unset:
# multicast on the subnet (ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET). INTERFACE: which network
# interface Cyclone DDS uses, where the machine has several. Start launch/pc_host.sh on the
# other machine with the same scenario and ROS_DOMAIN_ID; each side ends when the task does.
set -e
if [ -n "$PEER" ]; then
    export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_STATIC_PEERS="$PEER"
else
    export ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET
fi
if [ -n "$INTERFACE" ]; then
    nic="<General><Interfaces><NetworkInterface name=\"$INTERFACE\"/></Interfaces></General>"
    config="<CycloneDDS><Domain>$nic</Domain></CycloneDDS>"
    export CYCLONEDDS_URI="$config${CYCLONEDDS_URI:+,$CYCLONEDDS_URI}"  # the user's after ours
fi
exec prehensile-push launch --backend dds --only robot --scenario "${SCENARIO:-p1_to_minus45}" "$@"

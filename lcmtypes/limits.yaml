# Largest accepted value of every variable-length field of the message set, checked on receipt
# before anything is decoded (lcmtypes/check.hpp; the checkers are generated from the .lcm files
# by lcmtypes/gen_checks.py). A message beyond these is a decode error, not a message.
#
#  - array counts (the member named in the brackets): the largest count; a count also has to
#    fit in the bytes actually received.
#  - strings: the largest encoded length in bytes, the terminating NUL included.
#
# Every count member and every string of every type needs an entry here: the build stops and
# names the missing one. Producers must stay within these (the constants are in
# <glint/encoded_checks.hpp> as glint::lcmtypes::limits::<type>_<field>).
#
# Only this restricted YAML is read: "type:" lines, then indented "field: integer" lines.

agent_state_t:
  num_ranges: 4096      # ranges taken part in per 10 Hz broadcast (the simulator draws 250 Hz in all)
  num_tags: 16          # UWB antennas on one aircraft
blob_observation_t:
  num_blobs: 4096       # blobs per camera frame
formation_t:
  num_agents: 1024      # scenarios hold at most 1000 aircraft
truth_t:
  num_agents: 1024
relative_poses_t:
  num_poses: 1024       # one per neighbour
image_t:
  size_bytes: 16777216  # 4096 x 4096 mono8
status_t:
  process: 256
  detail: 4096
  num_channels: 64      # channels one process publishes (a table beyond is cut, the rest summed in none)
  channel: 64
dataset_info_t:
  format: 64
  source: 4096
  odometry: 256
  height: 256
  note: 4096
pose_summary_t:
  num_poses: 64         # neighbours a summary carries (they take turns beyond)

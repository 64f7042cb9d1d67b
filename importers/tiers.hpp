// TIERS cooperative UWB localisation recordings (TIERS/uwb-cooperative-mrs-localization, decoded
// to CSV): ground robots (TurtleBots) with DWM1001 UWB nodes, their wheel odometry and OptiTrack
// truth. SRC is the folder holding uwb_ranges.csv, odom.csv and mocap.csv (or its parent with
// shortbag_csv/). Times are the sensors' own stamps (t_stamp), not the bag's.
//
// Robots, UWB nodes and odometry topics (as inferred from the data; only turtlebot1 and
// turtlebot3 move): id 1 turtlebot1 n_7 /cali/turtle01/odom, 3 turtlebot3 n_3, 4 turtlebot4
// n_4, 5 turtlebot5 n_5. Other nodes (fixed anchors) and topics are counted, not used.
// Odometry: the dataset's own (body velocity turned by the odometry's yaw into its frame L_i).
// Heights are not measured (ground robots): sent as 0, and the evaluation reports no vertical error.
#pragma once

#include <string>

#include "importers/dataset.hpp"

namespace glint::importers {

// Throws ImportError ("file:line: problem") on anything it cannot trust.
Dataset importTiers(const std::string& src_dir);

}  // namespace glint::importers
